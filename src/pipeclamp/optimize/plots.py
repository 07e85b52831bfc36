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
from ..plots import DPI, Panel, Trace, plot_runs
from .checks import ACTIVE_TOLERANCE

#: The jerk limit's column.
JERK = "jerk"
#: Which simulated column each limit bounds.
LIMIT_COLUMNS = {"force_max": "force", "force_min": "force", "speed_max": "sdot", "speed_min": "sdot",
                 "accel_max": "sddot", "accel_min": "sddot", "jerk_max": JERK, "jerk_min": JERK}


def _limits(move) -> list[tuple[str, str, float]]:
    """(name, column, value) of every limit of ``move`` that can bind, the two-sided ones both ways
    (the lower side named ``accel_min``, ``jerk_min``). The hydraulic model's force is bounded by the
    valve and the pressures (:func:`drive_panels`), not by force limits: none are drawn for it."""
    lim = move.limits
    names = ("speed_max", "speed_min") if move.model == "hydraulic" else ("force_max", "force_min", "speed_max", "speed_min")
    out = [(name, LIMIT_COLUMNS[name], getattr(lim, name)) for name in names if getattr(lim, name) is not None]
    if lim.accel_max is not None:
        out += [("accel_max", "sddot", lim.accel_max), ("accel_min", "sddot", -lim.accel_max)]
    if move.jerk_max is not None:
        out += [("jerk_max", JERK, move.jerk_max), ("jerk_min", JERK, -move.jerk_max)]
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


#: The panels of the drive's own bounds (the hydraulic model), at the move's nodes.
DRIVE_PANELS = (
    Panel("valve", "valve opening (steady flow)", "valve opening u", "-", (Trace("u", "valve opening u"),)),
    Panel("spool_rate", "valve opening rate (the spool's speed)", "opening rate du/dt", "1/s",
          (Trace("spool_rate", "du/dt"),)),
    Panel("pressure", "chamber pressures (steady flow)", "chamber pressure", "MPa",
          (Trace("p_bore", "bore"), Trace("p_annulus", "annulus"))),
)


def drive_panels(move):
    """The hydraulic move's own bounds as panels: (panels, columns, limits, binding) for
    :func:`~pipeclamp.plots.plot_runs`' ``extra``: the valve opening with its full opening, the
    opening's rate (between the middles of neighbouring intervals, as the problem bounds it) with the
    spool's rate limit, the chamber pressures with ``pressure_max`` and the supply pressure."""
    from ..drive.plant import Plant
    from .hydraulic import Envelope, opening

    d = move.drive
    t = np.asarray(move.t, dtype=float)
    u = np.asarray(d["u"], dtype=float)
    p_bore, p_annulus = np.asarray(d["p_bore"], dtype=float), np.asarray(d["p_annulus"], dtype=float)
    sg = 1.0 if move.s[-1] >= move.s[0] else -1.0
    plant = Plant(move._hand_obj)
    env = Envelope(plant, sg, float(d["pressure_max"]))
    # the opening in the middle of each interval (its mean there) and its steps, as hydraulic._checked takes them
    h = np.diff(t)
    s_mid = 0.5 * (move.s[1:] + move.s[:-1])
    b_mid = np.sqrt(0.5 * (move.sdot[1:] ** 2 + move.sdot[:-1] ** 2))
    from .move import moment_values

    m_mid = moment_values(move._hand_obj, move._moment, s_mid)
    g_mid = sg * np.asarray(plant.feedforward(s_mid, sg * b_mid, move.sddot[:-1], m_mid)["force"], dtype=float)
    u_mid = opening(g_mid, b_mid, *env.valve)
    steps = np.concatenate([[u_mid[0]], np.diff(u_mid), [-u_mid[-1] if move.sdot[-1] == 0 else 0.0]])
    between = np.concatenate([[h[0] / 2], (h[1:] + h[:-1]) / 2, [h[-1] / 2]])
    rate = sg * steps / between
    tol = ACTIVE_TOLERANCE
    cols = {"t": t, "u": u, "spool_rate": rate, "p_bore": p_bore, "p_annulus": p_annulus}
    full = sg * 1.0
    limits = {"u": [(full, "valve_max" if sg > 0 else "valve_min")],
              "spool_rate": [(env.spool_rate, "spool_rate_max"), (-env.spool_rate, "spool_rate_min")],
              "p_bore": [(env.p_max, "pressure_max"), (env.p_s, "supply")]}
    open_ = np.abs(u) >= 1 - tol
    fast = np.abs(rate) >= env.spool_rate * (1 - tol)
    high = np.maximum(p_bore, p_annulus)
    top = high >= env.p_max * (1 - tol)
    binding = {"u": [("valve_max" if sg > 0 else "valve_min", t[open_], u[open_])],
               "spool_rate": [("spool_rate_max", t[fast & (rate > 0)], rate[fast & (rate > 0)]),
                              ("spool_rate_min", t[fast & (rate < 0)], rate[fast & (rate < 0)])],
               "p_bore": [("pressure_max", t[top], high[top])]}
    return DRIVE_PANELS, cols, limits, binding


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
    limits, binding = limit_lines(move), binding_points(move, run.columns())
    extra, facts = None, None
    if move.model == "hydraulic" and move.drive is not None:
        panels, cols, more, marks = drive_panels(move)
        limits, binding, extra = {**limits, **more}, {**binding, **marks}, (panels, cols)
        facts = {"model": "hydraulic model (valve and chambers in steady flow)"}
    return plot_runs([run], path, limits=limits, binding=binding, dpi=dpi, title=_title(move), facts=facts,
                     extra=extra, clip=False)


def plot_sequence(seq, path=None, dpi: int = DPI, refine: int = 10):
    """The clamping sequence's moves on one time axis (each from its start); written to ``path`` or
    the Figure returned."""
    runs = []
    for move, start in zip(seq.moves, seq.starts):
        run = move_run(move, refine)
        runs.append(dataclasses.replace(run, t=run.t + start))
    return plot_runs(runs, path, dpi=dpi, clip=False, title=f"clamping sequence, cycle time {seq.cycle_time:.4g} s")
