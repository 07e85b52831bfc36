"""The metrics of a study and their evaluation on a chunk of rows.

Every metric is a column (or a few) of the results, its SI unit in the column's name:

* ``assembles`` (and ``reason`` where not): the row is a valid design (:mod:`.rows`): its loop
  closes over the whole stroke without a dead point, and loading its design file succeeds;
* ``swing`` (``swing_deg``): |phi1(s_max) - phi1(s_min)|, as ``pipeclamp hands`` gives it;
* ``min_transmission_angle`` (``_deg``, and ``_at_m``): the least transmission angle over the
  stroke, folded into [0, 90] deg (the angle between arm and coupler, or between the two links of
  unknown angle; 90 deg transmits best, 0 is a dead point): the least of the ``--points`` stroke
  grid, refined by golden-section search;
* ``peak_force`` (``_N``, and ``peak_force_time_s``): the largest |cylinder force| over the
  samples of ``--profile`` (``table1``, ``table1-smooth``, ``table1-smooth5`` at ``--dt``, with
  ``--moment``), as ``pipeclamp simulate HAND --profile P`` gives it;
* ``clamp_force`` (``_N``): the least static clamping force over ``--pipes`` at the supply
  pressure (frictionless, as ``pipeclamp clamp HAND --pipe SIZE``), and per pipe
  ``clamp_force_N[SIZE]``;
* ``clamp_force_seated`` (``_N``, and ``clamp_force_seated_N[SIZE]``): the same with the pipe's
  centre free along the symmetry line, seated on both faces of each V-block (as ``pipeclamp clamp
  HAND --pipe SIZE --seated``; missing for a pad or roller, which has no seat);
* ``reach`` (``reach_od_min_m``, ``reach_od_max_m``): the outside diameters the claws clamp;
* ``natural_frequency`` (``_Hz``, and ``_at_m``): the lowest hydraulic natural frequency over the
  stroke, as ``hand.lowest_natural_frequency()`` finds it;
* ``min_time`` (``_s``): the minimum-time rest-to-rest move over the whole stroke (extending) under
  the design's default limits (force from the supply and return pressures, speed from the pump
  flow) by the C planner (``pipeclamp_<loop>_min_time_parametric``, ``--intervals``, default 100),
  as ``pipeclamp optimize HAND`` gives it.

A metric a row does not have (the row does not assemble, a pipe is out of reach, the profile
leaves the stroke) is missing (NaN in memory, null in Parquet, empty in CSV), and ``notes`` says
why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ..design import Table1Motion
from ..errors import InputError
from ..profiles import STROKE_TOLERANCE
from . import contact as C
from .fields import column

#: name -> (unit, what).
METRICS = {
    "assembles": ("", "the row is a valid design"),
    "swing": ("deg", "|phi1(s_max) - phi1(s_min)|"),
    "min_transmission_angle": ("deg", "least transmission angle over the stroke, folded into [0, 90] deg"),
    "peak_force": ("N", "largest |cylinder force| over the --profile samples"),
    "min_time": ("s", "minimum-time move over the whole stroke, rest to rest (the C planner)"),
    "clamp_force": ("N", "least static clamping force over --pipes at the supply pressure"),
    "clamp_force_seated": ("N", "least static clamping force over --pipes at the supply pressure, the pipe's centre "
                                "free along the symmetry line (seated on both faces of each V-block)"),
    "reach": ("m", "the outside diameters the claws clamp (od_min, od_max)"),
    "natural_frequency": ("Hz", "lowest hydraulic natural frequency over the stroke"),
}
PROFILES = ("table1", "table1-smooth", "table1-smooth5")
#: Intervals of the minimum-time move over the stroke (pipeclamp optimize's default).
INTERVALS = 100
#: The metrics of the clamp on --pipes (a column per pipe each).
CLAMP_METRICS = ("clamp_force", "clamp_force_seated")
#: The metrics computed when none are asked for (peak_force with --profile, clamp_force and reach with --pipes).
DEFAULT = ("swing", "min_transmission_angle")


def metric_columns(metric: str, pipes=()) -> list[tuple[str, str]]:
    """(column, unit) of each column a metric fills."""
    unit = METRICS[metric][0]
    if metric == "assembles":
        return [("assembles", ""), ("reason", "")]
    if metric == "reach":
        return [("reach_od_min_m", "m"), ("reach_od_max_m", "m")]
    cols = [(column(metric, unit), unit)]
    if metric == "min_transmission_angle":
        cols.append(("min_transmission_angle_at_m", "m"))
    if metric == "peak_force":
        cols.append(("peak_force_time_s", "s"))
    if metric == "natural_frequency":
        cols.append(("natural_frequency_at_m", "m"))
    if metric in CLAMP_METRICS:
        cols += [(f"{metric}_N[{p.name}]", "N") for p in pipes]
    return cols


@dataclass(frozen=True)
class Options:
    """What a chunk evaluates: ``metrics``, the stroke grid's ``points``, the ``profile`` (name, dt,
    ramp), the ``moment`` (N*m), the ``pipes``, the planner's intervals."""

    metrics: tuple[str, ...]
    points: int = 101
    profile: str | None = None
    dt: float = 1e-3
    ramp: float = 0.05
    moment: float = 0.0
    pipes: tuple = ()
    intervals: int = INTERVALS
    #: metrics of your own: (NAME, EXPR) pairs (:mod:`.expression`)
    custom: tuple = ()
    #: min_time's limits given (name -> value, :data:`LIMITS`); the others are the design's defaults
    limits: tuple = ()


#: The limits of min_time a study may give (as pipeclamp optimize): option, unit, column of limits_of.
LIMITS = {"force_max": ("N", 0), "force_min": ("N", 1), "speed_max": ("m/s", 2), "speed_min": ("m/s", 3),
          "accel_max": ("m/s^2", 4), "moment": ("N*m", 5)}


def scalar_dimensions() -> dict:
    """The study's own metrics an expression may read (one number per design) and their dimensions."""
    from .expression import UNITS

    out = {}
    for name, (unit, _) in METRICS.items():
        if name in ("assembles", "reach"):
            continue
        out[name] = UNITS[unit][0]
    return out


def parse_custom(name: str, text: str):
    """The :class:`.expression.Expression` of metric ``name`` (InputError, one line, if it does not parse)."""
    from .. import pipes as _pipes
    from .expression import Expression

    def pipe_of(size):
        try:
            return _pipes.get(size).name
        except InputError:
            raise InputError(f"--metric {name}: {size!r} is not a pipe size") from None

    return Expression(name, text, scalar_dimensions(), pipe_of)


class _Profiles:
    """The rows' profiles: one per distinct Table 1 motion (cut at the stroke ends as
    :mod:`pipeclamp.profiles` cuts it), shared by the rows that have it."""

    def __init__(self, opts: Options):
        self.opts = opts
        self.times: list[np.ndarray] = []
        self.samples: list[tuple] = []
        self.notes: np.ndarray | None = None
        self.of: np.ndarray | None = None

    def __call__(self, rows):
        from ..simulate import make_profile

        n = rows.n
        names = ("table1.extend_speed", "table1.extend_time", "table1.retract_speed", "table1.retract_time")
        cols = [rows[k] for k in names]
        length = rows["stroke.1"] - rows["stroke.0"]
        ve, te, vr, tr = cols
        cut = (ve * te > length + STROKE_TOLERANCE) | (vr * tr > np.minimum(ve * te, length) + STROKE_TOLERANCE)
        keys = np.column_stack([*cols, np.where(cut, length, -1.0)])
        uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
        profiles, self.times, table, notes = [], [], {}, np.full(n, "", dtype=object)
        of = np.zeros(n, dtype=np.int64)
        for u, key in enumerate(uniq):
            members = np.nonzero(inverse.ravel() == u)[0]
            L = key[4] if key[4] >= 0 else float(np.max(length[members]))
            stand_in = SimpleNamespace(name=rows.hand.name, table1=Table1Motion(*(float(x) for x in key[:4])),
                                       stroke=(0.0, float(L)))
            try:
                p = make_profile(stand_in, self.opts.profile, self.opts.dt, self.opts.ramp)
            except InputError as exc:
                notes[members] = f"peak_force: {exc}"
                of[members] = -1
                continue
            table[u] = len(profiles)
            profiles.append((p.s, p.sdot, p.sddot))
            self.times.append(p.t)
            of[members] = table[u]
        self.notes, self.of = notes, of
        self.samples = profiles
        if not profiles:
            return [], None
        return profiles, np.where(of >= 0, of, 0)


#: The planner's code where the limits cannot make the move (pipeclamp.h, PIPECLAMP_E_INFEASIBLE).
E_INFEASIBLE = -7


def check_min_time(design, hand: str, intervals: int) -> None:
    """InputError (one line) unless ``hand`` can have a minimum-time metric: a pump flow (or Table 1 to
    infer it from) and ``intervals`` from 2 to 20,000."""
    h = design.hand(hand)
    if isinstance(intervals, bool) or not isinstance(intervals, int) or not 2 <= intervals <= 20_000:
        raise InputError(f"--intervals: must be a whole number from 2 to 20000, got {intervals!r}")
    if h.flow is None:
        raise InputError(f"--metric min_time: hand '{hand}' has no pump_flow and no table1 to infer it from; give "
                         "pump_flow (m^3/s) in the design")
    if h.hydraulics is None:
        raise InputError(f"--metric min_time: hand '{hand}' has no hydraulics for the force limits")


#: Fields the default limits of pipeclamp optimize depend on (the supply, the valve, the cylinder, Table 1).
LIMIT_FIELDS = ("pump_flow", "hydraulics.", "cylinder.", "valve.", "table1.", "supply.")


def limits_of(rows, given=(), valid=None) -> np.ndarray:
    """The default limits of ``pipeclamp optimize`` for each row (n x 6: force_max, force_min in N,
    speed_max, speed_min in m/s, accel_max (none: inf), moment 0), as
    :func:`pipeclamp.optimize.limits.default_limits` gives them for the row's design file (the
    supply's pressure on the bore and annulus; the pump's flow or the valve's full opening, the
    tighter): computed once per distinct combination of the fields they depend on (one for all rows
    where none of them varies); ``given``: (name, value) pairs of :data:`LIMITS` that replace them.
    Rows whose design file cannot be made (``valid`` false) get NaN."""
    from ..errors import DesignError
    from ..optimize.limits import default_limits
    from .fields import row_design

    n = rows.n
    out = np.full((n, 6), np.nan)
    keys = sorted(k for k in rows.varied if k.startswith(LIMIT_FIELDS))
    ok = np.ones(n, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    table = np.column_stack([rows[k] for k in keys]) if keys else np.zeros((n, 0))
    idx = np.nonzero(ok)[0]
    uniq, inverse = (np.unique(table[idx], axis=0, return_inverse=True) if keys else (np.zeros((1, 0)),
                                                                                      np.zeros(idx.size, dtype=int)))
    inverse = np.asarray(inverse).ravel()
    design, fields = rows.design, rows.fields
    for u, vals in enumerate(uniq):
        members = idx[inverse == u]
        if not members.size:
            continue
        try:
            d = row_design(design, rows.hand.name, fields, dict(zip(keys, map(float, vals))))
            lim = default_limits(d.hand(rows.hand.name), d.hydraulics)
        except (DesignError, InputError):
            continue
        out[members] = [lim.force_max, lim.force_min, lim.speed_max, lim.speed_min, math.inf, 0.0]
    for name, value in given:
        out[:, LIMITS[name][1]] = value
    return out


def _planner_times(rows, opts, valid, note):
    n = rows.n
    out = np.full(n, np.nan)
    idx = np.nonzero(valid)[0]
    if not idx.size:
        return out
    stroke = np.column_stack([rows["stroke.0"], rows["stroke.1"]])[idx]
    d, code = rows.batch.min_time(rows.params[idx], stroke, limits_of(rows, opts.limits, valid)[idx], opts.intervals)
    out[idx] = d
    bad = np.zeros(n, dtype=bool)
    bad[idx] = code == E_INFEASIBLE
    note(bad, "min_time: the limits cannot make the move")
    other = np.zeros(n, dtype=bool)
    other[idx] = (code != 0) & (code != E_INFEASIBLE)
    note(other, "min_time: the planner refused the move")
    return out


def evaluate(design, hand_name: str, fields, values: dict, n: int, opts: Options) -> dict[str, np.ndarray]:
    """The result columns of n rows (``values``: the varied fields' arrays), metrics ``opts``."""
    from .rows import Rows

    prof = _Profiles(opts) if "peak_force" in opts.metrics or opts.profile is not None else None
    rows = Rows(design, hand_name, fields, values, n, opts.points, prof, opts.moment)
    valid = rows.valid
    out: dict[str, np.ndarray] = {}
    for name, v in rows.values().items():
        out[fields[name].column] = np.asarray(v, dtype=float)
    notes = np.full(n, "", dtype=object)

    def note(mask, text):
        mask = np.asarray(mask, dtype=bool) & valid
        notes[mask] = np.where(notes[mask] == "", text, notes[mask] + "; " + text)

    out["assembles"] = valid.copy()
    out["reason"] = rows.reason  # objects: the rows share their reasons' strings
    kin = rows.kinematics
    nan = np.full(n, np.nan)
    if "swing" in opts.metrics:
        out["swing_deg"] = np.where(valid, np.degrees(kin["swing"]), nan)
    if "min_transmission_angle" in opts.metrics:
        out["min_transmission_angle_deg"] = np.where(valid, np.degrees(kin["transmission"]), nan)
        out["min_transmission_angle_at_m"] = np.where(valid, kin["transmission_at"], nan)
    if "peak_force" in opts.metrics:
        ok = valid & (prof.of >= 0)
        out["peak_force_N"] = np.where(ok, kin["peak_force"], nan)
        t = np.full(n, np.nan)
        for k, times in enumerate(prof.times):
            m = ok & (prof.of == k)
            t[m] = times[kin["peak_force_at"][m].astype(np.int64)]
        out["peak_force_time_s"] = t
        for text in sorted(set(prof.notes[prof.notes != ""])):
            note(prof.notes == text, text)
    if "natural_frequency" in opts.metrics:
        w, at = rows.batch.omega(rows.drive_matrix())
        out["natural_frequency_Hz"] = np.where(valid, w / (2 * math.pi), nan)
        out["natural_frequency_at_m"] = np.where(valid, at, nan)
    if {*CLAMP_METRICS, "reach"} & set(opts.metrics):
        _claws(rows, opts, valid, out, note)
    if "min_time" in opts.metrics:
        out["min_time_s"] = _planner_times(rows, opts, valid, note)
    if opts.custom:
        from .contact import stroke_grid
        from .custom import evaluate_expression

        s = stroke_grid(rows, opts.points)
        profiles = None if prof is None else (prof.of, [(t, *smp) for t, smp in zip(prof.times, prof.samples)])
        for name, text in opts.custom:
            e = parse_custom(name, text)
            out[e.column] = evaluate_expression(e, rows, valid, out, s, profiles, opts.moment, note)
    out["notes"] = notes
    return out


def _claws(rows, opts, valid, out, note):
    n = rows.n
    idx = np.nonzero(valid)[0]
    cr = C.ClawRows(rows, idx)
    s = C.stroke_grid(rows, C.GRID)[idx]
    c, _ = cr.clearance(s) if idx.size else (np.zeros((0, C.GRID)), None)
    if "reach" in opts.metrics:
        lo, hi = (np.full(n, np.nan) for _ in range(2))
        if idx.size:
            lo[idx], hi[idx] = C.reach(cr, s, c)
        out["reach_od_min_m"], out["reach_od_max_m"] = lo, hi
    if not set(CLAMP_METRICS) & set(opts.metrics):
        return
    dh = rows.drive_hand()
    force = rows["hydraulics.supply_pressure"] * dh.cylinder.bore_area - rows["hydraulics.return_pressure"] * \
        dh.cylinder.annulus_area
    fixed, seated = "clamp_force" in opts.metrics, "clamp_force_seated" in opts.metrics
    least = {m: np.full(n, np.inf) for m in CLAMP_METRICS}
    for pipe in opts.pipes:
        f = {m: np.full(n, np.nan) for m in CLAMP_METRICS}
        if idx.size:
            sc, reaches = C.contact_stroke(cr, s, c, pipe.radius)
            miss = np.zeros(n, dtype=bool)
            miss[idx] = ~reaches
            if fixed:
                f["clamp_force"][idx] = C.clamp_force(cr, sc, pipe.radius, force[idx], rows.hand.claws)
            if seated:
                ss, shift = C.seated_stroke(cr, s, sc, pipe.radius)
                f["clamp_force_seated"][idx] = C.seated_clamp_force(cr, ss, shift, pipe.radius, force[idx],
                                                                    rows.hand.claws)
            for m in CLAMP_METRICS if seated and fixed else ("clamp_force_seated",) if seated else ("clamp_force",):
                note(miss, f"{m}: pipe {pipe.name} out of reach")
                other = np.zeros(n, dtype=bool)
                other[idx] = reaches & np.isnan(f[m][idx])
                if m == "clamp_force":
                    note(other, f"clamp_force: the cylinder cannot press the claws on pipe {pipe.name}")
                elif rows.hand.claw.kind != "v_block":
                    note(other, f"clamp_force_seated: a {rows.hand.claw.kind} claw has no seat for pipe {pipe.name} "
                                "(the pipe is pushed out along the symmetry line)")
                else:
                    note(other, f"clamp_force_seated: pipe {pipe.name} finds no seat on both faces of the V-blocks "
                                "that presses it within the stroke")
        for m, on in (("clamp_force", fixed), ("clamp_force_seated", seated)):
            if on:
                out[f"{m}_N[{pipe.name}]"] = f[m]
                least[m] = np.where(np.isnan(f[m]) | np.isnan(least[m]), np.nan, np.minimum(least[m], f[m]))
    for m, on in (("clamp_force", fixed), ("clamp_force_seated", seated)):
        if on:
            out[f"{m}_N"] = np.where(valid & np.isfinite(least[m]), least[m], np.nan)
