"""Figures of optimal moves: the move through the simulator with every limit drawn and marked where it binds.

:func:`plot_move` draws one move (:class:`~pipeclamp.optimize.result.OptimalMove`) on the panels
of :func:`pipeclamp.plots.plot_runs`, simulated on a grid ``refine`` times finer than the
solution's: the force limits on the force panel, the speed limits on the velocity panel, the
acceleration limit (both ways) and, for a move posed over time, the jerk and its limit on panels
of their own. Each limit is a dashed line; the samples where the move is within
:data:`~pipeclamp.optimize.checks.ACTIVE_TOLERANCE` of it (relative) are marked.
:func:`plot_sequence` draws the clamping sequence's moves on one time axis.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..plots import DPI, plot_runs
from .checks import ACTIVE_TOLERANCE

#: The jerk limit's column.
JERK = "jerk"
#: Which simulated column each limit bounds.
LIMIT_COLUMNS = {"force_max": "force", "force_min": "force", "speed_max": "sdot", "speed_min": "sdot",
                 "accel_max": "sddot", "jerk_max": JERK}


def _limits(move) -> list[tuple[str, str, float]]:
    """(name, column, value) of every limit of ``move``, the two-sided ones both ways."""
    lim = move.limits
    out = [(name, LIMIT_COLUMNS[name], getattr(lim, name)) for name in ("force_max", "force_min", "speed_max", "speed_min")]
    if lim.accel_max is not None:
        out += [("accel_max", "sddot", lim.accel_max), ("accel_max", "sddot", -lim.accel_max)]
    if move.jerk_max is not None:
        out += [("jerk_max", JERK, move.jerk_max), ("jerk_max", JERK, -move.jerk_max)]
    return out


def limit_lines(move) -> dict:
    """Every limit of ``move`` as {column: [(value, name), ...]} (SI), for :func:`~pipeclamp.plots.plot_runs`."""
    out: dict = {}
    for name, col, value in _limits(move):
        out.setdefault(col, []).append((value, name))
    return out


def binding_points(move, columns: dict) -> dict:
    """Where each limit binds on the simulated ``columns``: {column: [(name, t, value), ...]} with the
    samples within :data:`ACTIVE_TOLERANCE` (relative) of the limit or beyond it."""
    out: dict = {}
    t = columns["t"]
    for name, col, value in _limits(move):
        if col not in columns:
            continue
        y = columns[col]
        edge = value * (1 - ACTIVE_TOLERANCE)
        hit = y >= edge if value > 0 else y <= edge
        out.setdefault(col, []).append((name, t[hit], y[hit]))
    return out


def _jerk_column(move, t: np.ndarray) -> np.ndarray:
    """The move's jerk (m/s^3, constant in each interval) at the sample times ``t``."""
    k = np.clip(np.searchsorted(move.t, t, side="right") - 1, 0, len(move.jerk) - 1)
    return np.asarray(move.jerk)[k]


def move_run(move, refine: int = 10):
    """The move through the simulator on a grid ``refine`` times finer, with its jerk as a column
    where it has one."""
    if len(move.t) < 2:
        raise InputError(f"plot: the move of hand '{move.hand}' is {move.status}: it has no motion to draw")
    run = move.simulate(refine)
    if move.jerk is not None:
        run = dataclasses.replace(run, extra={**run.extra, JERK: _jerk_column(move, run.t)})
    return run


#: The objectives in words.
OBJECTIVE_WORDS = {"time": "minimum-time", "energy": "least-energy", "jerk": "least-jerk", "mix": "mixed-objective"}
#: The methods in words.
METHOD_WORDS = {"reachability": "compiled planner", "ipopt": "IPOPT"}


def _title(move) -> str:
    what = OBJECTIVE_WORDS.get(move.objective, move.objective)
    how = METHOD_WORDS.get(move.method, move.method)
    return f"{what} move ({how}, {move.status}), {move.duration:.4g} s"


def plot_move(move, path=None, dpi: int = DPI, refine: int = 10):
    """The figure of an optimal ``move``: every limit as a line, marked where it binds; written to
    ``path`` (.png, .pdf, .svg) and the path returned, or, without a path, the Figure."""
    run = move_run(move, refine)
    return plot_runs([run], path, limits=limit_lines(move), binding=binding_points(move, run.columns()), dpi=dpi,
                     title=_title(move))


def plot_sequence(seq, path=None, dpi: int = DPI, refine: int = 10):
    """The clamping sequence's moves on one time axis (each from its start); written to ``path`` or
    the Figure returned."""
    runs = []
    for move, start in zip(seq.moves, seq.starts):
        run = move_run(move, refine)
        runs.append(dataclasses.replace(run, t=run.t + start))
    return plot_runs(runs, path, dpi=dpi, title=f"clamping sequence, cycle time {seq.cycle_time:.4g} s")
