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
from .expression import split_metric
from .engine import Study, run
from .fields import hand_fields
from .metrics import CLAMP_METRICS, DEFAULT, INTERVALS, METRICS, PROFILES, Options, metric_columns
from .space import make_space

#: The most point evaluations (stroke grid, profile samples, contact grids, natural frequency, planner
#: nodes) a sweep may make: about ten minutes of both cores.
MAX_WORK = 10_000_000_000
#: Most stroke-grid points per design.
MAX_POINTS = 10_000
#: Most pipe sizes.
MAX_PIPES = 16
_PIPE_METRIC = re.compile(r"\A(clamp_force(?:_seated)?)(?:_N)?\[([^\]]+)\]\Z")


@dataclass
class Plan:
    """A checked sweep: the :class:`Study`, its constraints, the columns' units, the work estimate."""

    study: Study
    constraints: list[Constraint]
    units: dict = field(default_factory=dict)
    work: int = 0
    #: the columns of fields (varied or computed per row), the others are metrics'
    field_columns: tuple = ()
    #: synthesize's sense of an objective of your own: +1 minimized, -1 maximized
    sense: int | None = None


def design_text(design: Design | None, path=None) -> tuple[str, str]:
    """(TOML text, source name) of the design a sweep studies: its file's text as read, else its
    :meth:`~pipeclamp.design.Design.to_toml`."""
    if path is not None:
        from ..design.parse import read_design_file

        return read_design_file(path), str(path)
    if design is None:
        return reference_design_text(), "<reference design>"
    if design.source == "<reference design>":
        return reference_design_text(), design.source
    return design.to_toml(), design.source


def plan(design: Design, hand: str, vary=(), sample: str = "grid", count: int | None = None, seed: int = 0,
         metrics=(), constraints=(), pipes=(), profile: str | None = None, dt: float = 1e-3, ramp: float = 0.05,
         moment: float = 0.0, points: int = 101, text: str | None = None, source: str | None = None,
         intervals: int = INTERVALS, limits=None) -> Plan:
    """Check the arguments of a sweep of hand ``hand`` of ``design`` (see :func:`sweep`); InputError
    (one line) for anything out of range."""
    h = design.hand(hand)
    fields = hand_fields(design, hand)
    space = make_space(vary, fields, sample, count, seed)
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= MAX_POINTS:
        raise InputError(f"--points: must be an integer from 2 to {MAX_POINTS}, got {points!r}")
    pipe_list = _parse_pipes(pipes)
    wanted, custom = [], []
    for m in metrics or ():
        own = split_metric(m)
        if own is not None:
            custom.append(_own_metric(*own, custom, h, fields))
            continue
        if m not in METRICS:
            raise InputError(f"--metric: {shown(m)} is not a metric; metrics: {', '.join(METRICS)}, or NAME=EXPR of "
                             "your own")
        if m not in wanted:
            wanted.append(m)
    if not wanted and not custom:
        wanted = list(DEFAULT) + (["peak_force"] if profile else []) + (["clamp_force", "reach"] if pipe_list else [])
    for e in custom:  # what the expressions read is computed too
        wanted += [m for m in sorted(e.metrics) if m not in wanted]
        for name in e.pipes + e.seated_pipes:
            if name not in [q.name for q in pipe_list]:
                pipe_list.append(_pipes.get(name))
        if e.pipes and "clamp_force" not in wanted:
            wanted.append("clamp_force")
        if e.seated_pipes and "clamp_force_seated" not in wanted:
            wanted.append("clamp_force_seated")
        if "force" in e.quantities and profile is None:
            profile = "table1-smooth"
    if len(pipe_list) > MAX_PIPES:
        raise InputError(f"--pipes: {len(pipe_list)} sizes, more than the {MAX_PIPES} a sweep may take")
    cons_texts = list(constraints or ())
    asked_by = {}  # a metric only a constraint reads: its errors name the constraint
    # constraints may name metrics not asked for: they are computed too
    for text_ in cons_texts:
        for word in re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", text_):
            base = _metric_of_name(word)
            if base and base not in wanted:
                wanted.append(base)
                asked_by.setdefault(base, f"--constraint {shown(text_)} reads {base}:")
    if "assembles" in wanted:
        wanted.remove("assembles")
    if "peak_force" in wanted and profile is None:
        profile = "table1-smooth"
    if profile is not None and profile not in PROFILES:
        raise InputError(f"--profile: must be one of {', '.join(PROFILES)}, got {shown(profile)}")
    if "peak_force" in wanted or any("force" in e.quantities for e in custom):
        if h.table1 is None:
            raise InputError(f"--metric peak_force: hand '{hand}' has no table1 motion in the design for --profile")
        from ..simulate import make_profile

        base_profile = make_profile(h, profile, dt, ramp)  # InputError for dt, ramp out of range
    if not (isinstance(moment, (int, float)) and math.isfinite(moment)):
        raise InputError(f"--moment: must be a finite number in N*m, got {moment!r}")
    if {*CLAMP_METRICS, "reach"} & set(wanted) and h.claw is None:
        raise InputError(f"--metric clamp_force/clamp_force_seated/reach: hand '{hand}' has no claw: no contact features")
    if pipe_list and not {*CLAMP_METRICS, "reach"} & set(wanted):
        raise InputError("--pipes: only with --metric clamp_force or clamp_force_seated (or reach)")
    for m in CLAMP_METRICS:
        if m in wanted and not pipe_list:
            raise InputError(f"{asked_by.get(m, f'--metric {m}:')} give the pipe sizes, --pipes 5in,3-1/2in")
    if "clamp_force_seated" in wanted and h.claw.kind != "v_block":
        raise InputError(f"{asked_by.get('clamp_force_seated', '--metric clamp_force_seated:')} hand '{hand}' has a {h.claw.kind} claw, which has no seat for a "
                         "pipe free along the symmetry line (it needs a v_block claw)")
    if "min_time" in wanted:
        from .metrics import check_min_time

        check_min_time(design, hand, intervals)
    limit_pairs = _limits(limits, wanted)
    if "min_time" in wanted and moment and "moment" not in dict(limit_pairs):  # the move's moment: the profile's
        limit_pairs += (("moment", float(moment)),)
    opts = Options(tuple(wanted), points, profile, float(dt), float(ramp), float(moment), tuple(pipe_list), intervals,
                   tuple((e.name, e.text) for e in custom), limit_pairs)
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
    for e in custom:
        if e.column in units:
            raise InputError(f"--metric {e.name}: its column {e.column} is already a column of this sweep; choose "
                             "another name")
        units[e.column] = "" if e.unit == "1" else e.unit
    resolve = _resolver(units, wanted, pipe_list, {e.name: e.column for e in custom})
    cons = [Constraint(t, resolve, units) for t in cons_texts]
    per_row = points + 45
    if "peak_force" in wanted or any("force" in e.quantities for e in custom):
        per_row += len(base_profile.t)
    for e in custom:  # each quantity over the grid (and at each at(...) point), in CasADi's evaluator
        per_row += 10 * len(e.quantities) * (points + len(base_profile.t) if "force" in e.quantities else points)
    if {*CLAMP_METRICS, "reach"} & set(wanted):
        per_row += 401 + 160 + 40 * len(pipe_list)
    if "clamp_force_seated" in wanted:
        per_row += (401 + 40) * len(pipe_list)
    if "natural_frequency" in wanted:
        per_row += 521
    if "min_time" in wanted:
        per_row += 4 * intervals
    work = space.rows * per_row
    if work > MAX_WORK:
        raise InputError(f"the sweep would make {work:.3g} point evaluations ({space.rows:,} designs x {per_row:,}), more "
                         f"than the {MAX_WORK:.0e} a sweep may; use fewer designs, --points, a larger --dt or fewer metrics")
    return Plan(study, cons, units, work, field_columns)


def _own_metric(name, text, custom, hand, fields):
    """The parsed metric of your own ``name`` (InputError for a clash or a quantity the hand lacks)."""
    from .metrics import parse_custom

    if name in METRICS or name in fields or any(e.name == name for e in custom) or name in (
            "row", "reason", "feasible", "notes"):
        raise InputError(f"--metric {name}: the name is taken (a metric, a field or a column); choose another")
    e = parse_custom(name, text)
    if "mechanical_advantage" in e.quantities and hand.claw is None:
        raise InputError(f"--metric {name}: mechanical_advantage needs a claw; hand '{hand.name}' has none")
    if "omega_h" in e.quantities and hand.hydraulics is None:
        raise InputError(f"--metric {name}: omega_h needs the hand's hydraulics; hand '{hand.name}' has none")
    return e


def _limits(limits, wanted) -> tuple:
    """The min_time limits given, as (name, value) pairs of :data:`.metrics.LIMITS`, checked."""
    from .metrics import LIMITS

    pairs = []
    for name, value in dict(limits or {}).items():
        if value is None:
            continue
        if name not in LIMITS:
            raise InputError(f"limits: {shown(name)} is not a limit of min_time; limits: {', '.join(LIMITS)}")
        option = "--" + name.replace("_", "-")
        if "min_time" not in wanted:
            raise InputError(f"{option}: only with --metric min_time")
        unit = LIMITS[name][0]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
            raise InputError(f"{option}: must be a number in {unit}, got {value!r}")
        value = float(value)
        if name == "moment":
            if not math.isfinite(value) or abs(value) > 1e7:
                raise InputError(f"{option}: must be a finite moment within +-1e7 {unit}, got {value:g}")
        elif name in ("force_min", "speed_min"):
            if not -1e12 < value < 0:
                raise InputError(f"{option}: must be negative (retracting) and above -1e12 {unit}, got {value:g}")
        elif name == "accel_max":
            if not value > 0:
                raise InputError(f"{option}: must be > 0 {unit} (inf for none), got {value:g}")
        elif not 0 < value < 1e12:
            raise InputError(f"{option}: must be > 0 and below 1e12 {unit}, got {value:g}")
        pairs.append((name, value))
    return tuple(pairs)


def _parsed(name, text):
    from .metrics import parse_custom

    return parse_custom(name, text)


def _metric_of_name(word: str) -> str | None:
    if word in METRICS:
        return word
    for m, (unit, _) in METRICS.items():
        cols = [c for c, _ in metric_columns(m)]
        if word in cols:
            return m
    m = _PIPE_METRIC.match(word)
    if m:
        return m.group(1)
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


def _resolver(units, wanted, pipe_list, own=None):
    own = own or {}

    def resolve(name: str) -> str:
        if name in own:
            return own[name]
        m = _PIPE_METRIC.match(name)
        if m:
            try:
                pipe = _pipes.get(m.group(2))
            except InputError:
                raise InputError(f"--constraint: {shown(m.group(2))} is not a pipe size") from None
            col = f"{m.group(1)}_N[{pipe.name}]"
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


#: Most threads of the local scheduler, and most tasks of one sweep.
MAX_WORKERS = 256
MAX_TASKS = 500


def check_run_options(p: Plan, scheduler=None, workers=None, chunk=None) -> None:
    """InputError (one line, naming the option and its range) for a bad ``workers``, ``chunk`` or
    ``scheduler`` of :func:`sweep`, before any work."""
    from .address import scheduler_address

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_WORKERS):
        raise InputError(f"workers: must be an integer from 1 to {MAX_WORKERS}, got {workers!r}")
    if chunk is not None:
        rows = p.study.rows
        least = max(1, -(-rows // MAX_TASKS))
        if isinstance(chunk, bool) or not isinstance(chunk, int) or not least <= chunk <= 1_000_000:
            raise InputError(f"chunk: must be an integer from {least} to 1000000 designs for {rows} designs (at most "
                             f"{MAX_TASKS} tasks), got {chunk!r}")
    if scheduler is not None:
        scheduler_address(scheduler)


def sweep(p: Plan, scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
          progress=None) -> dict[str, np.ndarray]:
    """Run a planned sweep; the columns, with ``feasible`` when it has constraints.

    ``workers``: threads of the local scheduler, 1 to :data:`MAX_WORKERS`; ``chunk``: designs per
    task, at least 1 and at least rows / :data:`MAX_TASKS` (each task has a fixed cost, so that a
    chunk of 1 on many designs would spend minutes on it); ``scheduler``: a dask.distributed address
    (:func:`pipeclamp.study.address.scheduler_address`)."""
    check_run_options(p, scheduler, workers, chunk)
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
        "own_metrics": [{"name": e.name, "expression": e.text, "column": e.column, "unit": e.unit}
                        for e in (_parsed(n, x) for n, x in o.custom)],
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
