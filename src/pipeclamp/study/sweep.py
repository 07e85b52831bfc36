"""A design sweep from its arguments: checked, bounded, run, summarized (``pipeclamp sweep``).

:func:`plan` turns the arguments into a :class:`~.engine.Study` and its constraints, checking
everything before any work starts (field names and ranges, metric names, pipe sizes, the profile,
the constraint syntax) and bounding the work (:data:`MAX_WORK` point evaluations); :func:`sweep`
runs it (:mod:`.engine`) and adds the ``feasible`` column.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from .. import pipes as _pipes
from ..design import Design, reference_design_text
from ..errors import InputError, shown
from .constraints import Constraint
from .engine import Study, run
from .fields import hand_fields
from .metrics import DEFAULT, INTERVALS, METRICS, PROFILES, Options, metric_columns
from .space import make_space

#: The most point evaluations (stroke grid, profile samples, contact grids, natural frequency, planner
#: nodes) a sweep may make: about ten minutes of both cores.
MAX_WORK = 10_000_000_000
#: Most stroke-grid points per design.
MAX_POINTS = 10_000
#: Most pipe sizes.
MAX_PIPES = 16
_PIPE_METRIC = re.compile(r"\A(clamp_force)(?:_N)?\[([^\]]+)\]\Z")


@dataclass
class Plan:
    """A checked sweep: the :class:`Study`, its constraints, the columns' units, the work estimate."""

    study: Study
    constraints: list[Constraint]
    units: dict = field(default_factory=dict)
    work: int = 0
    #: the columns of fields (varied or computed per row), the others are metrics'
    field_columns: tuple = ()


def design_text(design: Design | None, path=None) -> tuple[str, str]:
    """(TOML text, source name) of the design a sweep studies: its file's text as read, else its
    :meth:`~pipeclamp.design.Design.to_toml`."""
    if path is not None:
        from pathlib import Path

        return Path(path).read_text(encoding="utf-8"), str(path)
    if design is None:
        return reference_design_text(), "<reference design>"
    if design.source == "<reference design>":
        return reference_design_text(), design.source
    return design.to_toml(), design.source


def plan(design: Design, hand: str, vary=(), sample: str = "grid", count: int | None = None, seed: int = 0,
         metrics=(), constraints=(), pipes=(), profile: str | None = None, dt: float = 1e-3, ramp: float = 0.05,
         moment: float = 0.0, points: int = 101, text: str | None = None, source: str | None = None,
         intervals: int = INTERVALS) -> Plan:
    """Check the arguments of a sweep of hand ``hand`` of ``design`` (see :func:`sweep`); InputError
    (one line) for anything out of range."""
    h = design.hand(hand)
    fields = hand_fields(design, hand)
    space = make_space(vary, fields, sample, count, seed)
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= MAX_POINTS:
        raise InputError(f"--points: must be an integer from 2 to {MAX_POINTS}, got {points!r}")
    pipe_list = _parse_pipes(pipes)
    wanted = []
    for m in metrics or ():
        if m not in METRICS:
            raise InputError(f"--metric: {shown(m)} is not a metric; metrics: {', '.join(METRICS)}")
        if m not in wanted:
            wanted.append(m)
    if not wanted:
        wanted = list(DEFAULT) + (["peak_force"] if profile else []) + (["clamp_force", "reach"] if pipe_list else [])
    cons_texts = list(constraints or ())
    # constraints may name metrics not asked for: they are computed too
    for text_ in cons_texts:
        for word in re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", text_):
            base = _metric_of_name(word)
            if base and base not in wanted:
                wanted.append(base)
    if "assembles" in wanted:
        wanted.remove("assembles")
    if "peak_force" in wanted and profile is None:
        profile = "table1-smooth"
    if profile is not None and profile not in PROFILES:
        raise InputError(f"--profile: must be one of {', '.join(PROFILES)}, got {shown(profile)}")
    if "peak_force" in wanted:
        if h.table1 is None:
            raise InputError(f"--metric peak_force: hand '{hand}' has no table1 motion in the design for --profile")
        from ..simulate import make_profile

        base_profile = make_profile(h, profile, dt, ramp)  # InputError for dt, ramp out of range
    if not (isinstance(moment, (int, float)) and math.isfinite(moment)):
        raise InputError(f"--moment: must be a finite number in N*m, got {moment!r}")
    if {"clamp_force", "reach"} & set(wanted) and h.claw is None:
        raise InputError(f"--metric clamp_force/reach: hand '{hand}' has no claw: no contact features")
    if pipe_list and not {"clamp_force", "reach"} & set(wanted):
        raise InputError("--pipes: only with --metric clamp_force (or reach)")
    if "clamp_force" in wanted and not pipe_list:
        raise InputError("--metric clamp_force: give the pipe sizes, --pipes 5in,3-1/2in")
    if "min_time" in wanted:
        from .metrics import check_min_time

        check_min_time(design, hand, intervals)
    opts = Options(tuple(wanted), points, profile, float(dt), float(ramp), float(moment), tuple(pipe_list), intervals)
    if text is None:
        text, source = design_text(design)
    study = Study(text, source or design.source, hand, space, opts)
    units = {a.field.column: a.field.unit for a in space.axes}
    for name in ("p1_start", "p2_start", "pipe_center.0", "pipe_center.1"):
        if name in fields:
            units[fields[name].column] = fields[name].unit
    field_columns = tuple(units)
    for m in ["assembles", *wanted]:
        units.update(dict(metric_columns(m, pipe_list)))
    resolve = _resolver(units, wanted, pipe_list)
    cons = [Constraint(t, resolve) for t in cons_texts]
    per_row = points + 45
    if "peak_force" in wanted:
        per_row += len(base_profile.t)
    if {"clamp_force", "reach"} & set(wanted):
        per_row += 401 + 160 + 40 * len(pipe_list)
    if "natural_frequency" in wanted:
        per_row += 521
    if "min_time" in wanted:
        per_row += 4 * intervals
    work = space.rows * per_row
    if work > MAX_WORK:
        raise InputError(f"the sweep would make {work:.3g} point evaluations ({space.rows:,} designs x {per_row:,}), more "
                         f"than the {MAX_WORK:.0e} a sweep may; use fewer designs, --points, a larger --dt or fewer metrics")
    return Plan(study, cons, units, work, field_columns)


def _metric_of_name(word: str) -> str | None:
    if word in METRICS:
        return word
    for m, (unit, _) in METRICS.items():
        cols = [c for c, _ in metric_columns(m)]
        if word in cols:
            return m
    if _PIPE_METRIC.match(word):
        return "clamp_force"
    return None


def _parse_pipes(pipes) -> list:
    if isinstance(pipes, str):
        pipes = [p for p in pipes.split(",")]
    out = []
    for p in pipes or ():
        p = p.strip() if isinstance(p, str) else p
        if p == "all":
            out += list(_pipes.CATALOGUE)
            continue
        try:
            out.append(_pipes.get(p))
        except InputError as exc:
            raise InputError(f"--pipes: {exc}") from None
    names = []
    for p in out:
        if p.name not in names:
            names.append(p.name)
    if len(names) > MAX_PIPES:
        raise InputError(f"--pipes: {len(names)} sizes, more than the {MAX_PIPES} a sweep may take")
    return [next(p for p in out if p.name == n) for n in names]


def _resolver(units, wanted, pipe_list):
    def resolve(name: str) -> str:
        m = _PIPE_METRIC.match(name)
        if m:
            try:
                pipe = _pipes.get(m.group(2))
            except InputError:
                raise InputError(f"--constraint: {shown(m.group(2))} is not a pipe size") from None
            col = f"clamp_force_N[{pipe.name}]"
            if col not in units:
                raise InputError(f"--constraint: {name} needs the pipe {pipe.name} in --pipes")
            return col
        if name in METRICS and name not in ("assembles", "reach"):
            return metric_columns(name, pipe_list)[0][0]
        if name in units and name not in ("reason", "assembles"):
            return name
        raise InputError(f"--constraint: {shown(name)} is not a metric of this sweep; metrics: "
                         + ", ".join(sorted(set(list(k for k in METRICS if k not in ("assembles", "reach")))
                                            | {c for c in units if c not in ("reason", "assembles")})))

    return resolve


def sweep(p: Plan, scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
          progress=None) -> dict[str, np.ndarray]:
    """Run a planned sweep; the columns, with ``feasible`` when it has constraints."""
    cols = run(p.study, scheduler, workers, chunk, progress)
    if p.constraints:
        feasible = np.asarray(cols["assembles"], dtype=bool).copy()
        for c in p.constraints:
            feasible &= c.holds(cols)
        notes = cols.pop("notes")
        cols["feasible"] = feasible
        cols["notes"] = notes
    return cols


def metadata(p: Plan, arguments: list[str] | None = None) -> dict:
    """What reproduces a sweep: the design file, the hand, the arguments, the samples, the units, versions."""
    import numpy
    import scipy

    from .. import __version__

    s, o = p.study.space, p.study.options
    return {
        "kind": "pipeclamp sweep",
        "pipeclamp": __version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "design_source": p.study.source,
        "design_text": p.study.text,
        "hand": p.study.hand,
        "arguments": list(arguments or []),
        "sample": s.sample,
        "count": s.count,
        "seed": s.seed,
        "rows": s.rows,
        "vary": [a.text() for a in s.axes],
        "metrics": list(o.metrics),
        "constraints": [c.text for c in p.constraints],
        "pipes": [q.name for q in o.pipes],
        "profile": o.profile,
        "dt": o.dt,
        "ramp": o.ramp,
        "moment": o.moment,
        "points": o.points,
        "intervals": o.intervals,
        "units": p.units,
    }
