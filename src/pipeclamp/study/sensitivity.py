"""Which design fields matter, and what manufacturing tolerances do: sensitivity and tolerance studies.

* :func:`global_indices` (``pipeclamp sensitivity``): the fields' global sensitivity indices of
  metrics over ranges (``--vary NAME=LOW:HIGH``), by SALib: Sobol's first-order and total indices
  (Saltelli's sample, N (k + 2) designs for k fields) with their bootstrap confidence intervals, or
  Morris's mu* and sigma (N trajectories, N (k + 1) designs). The samples are drawn first and
  evaluated as the rows of a sweep (:mod:`.engine`, Dask), so every metric of a sweep, one's own
  (``NAME=EXPR``) included, can be analyzed.
* :func:`local` (``pipeclamp sensitivity --local``): the exact derivatives of a metric with respect
  to design fields at the base design, from the derived CasADi functions (CasADi's algorithmic
  differentiation): ``swing`` (d|phi1(s_max) - phi1(s_min)|), ``min_transmission_angle`` and
  ``peak_force`` (their derivative where the least angle, the largest force, is: the envelope
  theorem, as the point of a smooth minimum moves with the fields to first order without changing
  the value).
* :func:`tolerance_study` (``pipeclamp tolerance``): Monte Carlo over manufacturing tolerances: each
  field ``nominal + e``, e normal with the tolerance as 3 sigma or uniform on +-tolerance, drawn from
  ``seed`` before the study runs (so that the same seed gives the same numbers on any engine); the
  metrics' 1, 50 and 99 % quantiles and the probability that a constraint fails (a design that does
  not assemble, or lacks a metric the constraint reads, fails it).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import InputError, shown
from .space import Axis, Space, parse_axis

METHODS = ("sobol", "morris")
#: Most base samples N; most designs a sensitivity or tolerance study evaluates.
MAX_COUNT = 1_000_000
MAX_ROWS = 10_000_000
DISTRIBUTIONS = ("normal", "uniform")
QUANTILES = (0.01, 0.5, 0.99)


def _salib():
    try:
        import SALib  # noqa: F401
    except ImportError:
        raise InputError("pipeclamp sensitivity needs SALib: pip install 'pipeclamp[study]' (or pip install SALib)") \
            from None


def _given(p, axes, values: np.ndarray):
    """The plan ``p`` with its rows the given field ``values`` (rows x fields) of ``axes``."""
    from .sweep import MAX_WORK

    space = Space(tuple(axes), "given", None, 0, np.ascontiguousarray(values, dtype=float))
    per_row = p.work // max(p.study.space.rows, 1)
    if per_row * space.rows > MAX_WORK:
        raise InputError(f"the study would make {per_row * space.rows:.3g} point evaluations, more than the "
                         f"{MAX_WORK:.0e} a study may; use a smaller --count or fewer metrics")
    return dataclasses.replace(p, study=dataclasses.replace(p.study, space=space))


def _check_count(count, what="--count"):
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_COUNT:
        raise InputError(f"{what}: must be a whole number from 1 to {MAX_COUNT:,}, got {count!r}")


def _metric_columns(p, metrics) -> list[str]:
    from .metrics import metric_columns

    cols = []
    for m in metrics:
        if "=" in m:
            name = m.split("=", 1)[0].strip()
            col = next(c for c in p.units if c == name or c.startswith(name + "_"))
        else:
            col = metric_columns(m, p.study.options.pipes)[0][0]
        cols.append(col)
    return cols


def global_indices(design, hand: str, vary, metrics, method: str = "sobol", count: int = 256, seed: int = 0,
                   scheduler=None, workers=None, progress=None, **sweep_args) -> dict:
    """The global sensitivity indices of ``metrics`` (names, or NAME=EXPR) to the fields of ``vary``
    (NAME=LOW:HIGH) of hand ``hand``: a dict with ``problem`` (SALib's), ``samples`` (rows x fields),
    ``columns`` (the study's), ``metrics`` {column: {unit, indices per field}}."""
    from .engine import run
    from .fields import hand_fields
    from .sweep import plan

    _salib()
    if method not in METHODS:
        raise InputError(f"--method: must be one of {', '.join(METHODS)}, got {shown(method)}")
    _check_count(count)
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**32:
        raise InputError(f"--seed: must be 0 to 2^32 - 1, got {seed!r}")
    fields = hand_fields(design, hand)
    axes = [parse_axis(v, fields, "sobol") for v in vary or ()]
    if len(axes) < 2:
        raise InputError("sensitivity: give two fields or more to compare, --vary NAME=LOW:HIGH (repeat)")
    if len({a.name for a in axes}) != len(axes):
        raise InputError("--vary: a field is given twice")
    if not metrics:
        raise InputError("sensitivity: give the metrics, --metric NAME (or NAME=EXPR)")
    problem = {"num_vars": len(axes), "names": [a.name for a in axes], "bounds": [[a.low, a.high] for a in axes]}
    k = len(axes)
    rows = count * (k + 2) if method == "sobol" else count * (k + 1)
    if rows > MAX_ROWS:
        raise InputError(f"--count: {rows:,} designs ({count:,} x {k + 2 if method == 'sobol' else k + 1}), more than the "
                         f"{MAX_ROWS:,} a sensitivity study may evaluate")
    if method == "sobol":
        from SALib.sample import sobol as sampler

        if count & (count - 1):
            raise InputError(f"--count: Sobol's indices need a power of 2 (Saltelli's sample), got {count}")
        X = sampler.sample(problem, count, calc_second_order=False, scramble=True, seed=seed)
    else:
        from SALib.sample import morris as sampler

        X = sampler.sample(problem, count, num_levels=4, seed=seed)
    base = plan(design, hand, [a.text() for a in axes], "sobol", 1, 0, list(metrics), (), **sweep_args)
    p = _given(base, axes, X)
    cols = run(p.study, scheduler, workers, progress=progress)
    out = {"problem": problem, "method": method, "count": count, "seed": seed, "samples": X, "columns": cols,
           "plan": p, "metrics": {}}
    for col in _metric_columns(p, metrics):
        Y = np.asarray(cols[col], dtype=float)
        bad = ~np.isfinite(Y)
        if bad.any():
            why = _why(cols, bad)
            raise InputError(f"sensitivity: {int(bad.sum()):,} of the {Y.size:,} sampled designs have no {col} ({why}); "
                             "narrow the --vary ranges to designs that have it")
        out["metrics"][col] = {"unit": p.units.get(col, ""), "indices": analyze(problem, method, X, Y, seed)}
    return out


def analyze(problem: dict, method: str, X: np.ndarray, Y: np.ndarray, seed: int = 0) -> list[dict]:
    """SALib's indices of the outputs ``Y`` of the samples ``X``, per field."""
    if method == "sobol":
        from SALib.analyze import sobol

        r = sobol.analyze(problem, Y, calc_second_order=False, print_to_console=False, seed=seed)
        keys = (("S1", "S1"), ("S1_conf", "S1_conf"), ("ST", "ST"), ("ST_conf", "ST_conf"))
    else:
        from SALib.analyze import morris

        r = morris.analyze(problem, X, Y, print_to_console=False, seed=seed, num_levels=4)
        keys = (("mu_star", "mu_star"), ("mu_star_conf", "mu_star_conf"), ("sigma", "sigma"))
    return [{"field": name, **{k: float(np.asarray(r[s])[i]) for k, s in keys}} for i, name in
            enumerate(problem["names"])]


def _why(cols, bad) -> str:
    ok = np.asarray(cols["assembles"], dtype=bool)
    if (bad & ~ok).any():
        r = cols["reason"][np.nonzero(bad & ~ok)[0][0]]
        return f"{int((bad & ~ok).sum()):,} do not assemble: {r}"
    n = cols["notes"][np.nonzero(bad)[0][0]]
    return str(n) or "no value"


# ---- local sensitivities -----------------------------------------------------------------------
LOCAL_METRICS = ("swing", "min_transmission_angle", "peak_force")


def local(design, hand: str, metric: str, names, **sweep_args) -> dict:
    """The exact derivatives of ``metric`` (swing, min_transmission_angle: deg per the field's unit;
    peak_force: N per unit) with respect to the fields ``names`` at the base design of ``hand``:
    {"value": the metric, "unit", "derivatives": {field: d metric / d field}}."""
    import casadi as ca

    from ..functions import _deserialize, loop_functions
    from .fields import field_named, hand_fields
    from .rows import Rows, parameter_values
    from .sweep import plan

    if metric not in LOCAL_METRICS:
        raise InputError(f"--local: {shown(metric)} has no local derivative here; metrics: {', '.join(LOCAL_METRICS)}")
    fields = hand_fields(design, hand)
    names = list(dict.fromkeys(names or ()))
    if not names:
        raise InputError("--local: give the fields, --vary NAME (or NAME=LOW:HIGH; the range is not used)")
    chosen = [field_named(fields, n.split("=", 1)[0]) for n in names]
    if any(f.name in ("p1_start", "p2_start", "pipe_center.0", "pipe_center.1") for f in chosen):
        raise InputError("--local: the start angles and the pipe centre follow from the geometry; vary l1, l2, ... instead")
    p = plan(design, hand, [], metrics=[metric], **sweep_args)
    from .metrics import evaluate

    cols = evaluate(design, hand, fields, {}, 1, p.study.options)
    if not bool(cols["assembles"][0]):
        raise InputError(f"--local: the base design of hand '{hand}' does not assemble: {cols['reason'][0]}")
    h = design.hand(hand)
    rows = Rows(design, hand, fields, {}, 1, p.study.options.points)
    lf = loop_functions(h.loop)
    fn = _deserialize(lf.folder / lf.entry["derive"]["sweep"]["file"], h.loop.name)
    x = ca.SX.sym("x", len(chosen))
    sym = {f.name: x[i] for i, f in enumerate(chosen)}

    def get(name):
        return sym[name] if name in sym else float(rows[name][0])

    params = ca.vertcat(*parameter_values(rows.batch.keys, get, float(rows.branch[0]),
                                          lambda f: math.radians(float(rows[f][0]))))
    s0, s1 = get("stroke.0"), get("stroke.1")
    zero = ca.SX(0)

    def at(s, sdot=zero, sddot=zero, moment=zero):
        return fn(s=s, sdot=sdot, sddot=sddot, moment=moment, params=params)

    if metric == "swing":
        expr = ca.fabs(at(s1)["phi1"] - at(s0)["phi1"]) * 180 / math.pi
        col = "swing_deg"
    elif metric == "min_transmission_angle":
        where = float(cols["min_transmission_angle_at_m"][0])
        s = s0 if where == float(rows["stroke.0"][0]) else s1 if where == float(rows["stroke.1"][0]) else where
        r = at(s)
        expr = ca.atan2(ca.fabs(r["link_cross"]), ca.fabs(r["link_dot"])) * 180 / math.pi
        col = "min_transmission_angle_deg"
    else:
        from ..simulate import make_profile

        o = p.study.options
        prof = make_profile(h, o.profile, o.dt, o.ramp)
        j = int(np.argmin(np.abs(prof.t - float(cols["peak_force_time_s"][0]))))
        r = at(s0 + float(prof.s[j] - h.stroke[0]), float(prof.sdot[j]), float(prof.sddot[j]), o.moment)
        expr = ca.fabs(r["force"])
        col = "peak_force_N"
    f = ca.Function("metric", [x], [expr, ca.jacobian(expr, x)])
    x0 = [float(rows[fl.name][0]) for fl in chosen]
    value, jac = f(x0)
    return {"metric": col, "unit": p.units.get(col, ""), "value": float(value), "expected": float(cols[col][0]),
            "derivatives": {fl.name: float(jac[0, i]) for i, fl in enumerate(chosen)},
            "units": {fl.name: fl.unit for fl in chosen}, "at": x0}


# ---- tolerances --------------------------------------------------------------------------------
def tolerance_samples(fields, tolerances: dict, distribution: str, count: int, seed: int):
    """(axes, values (count x fields)): each field nominal + e (normal, sigma = tolerance / 3, or uniform
    on +-tolerance), drawn from ``seed``."""
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"--distribution: must be one of {', '.join(DISTRIBUTIONS)}, got {shown(distribution)}")
    _check_count(count)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise InputError(f"--seed: must be 0 to 2^63 - 1, got {seed!r}")
    from .fields import field_named

    axes, nominal, tol = [], [], []
    for name, t in tolerances.items():
        f = field_named(fields, name)
        if f.name in ("p1_start", "p2_start", "pipe_center.0", "pipe_center.1"):
            raise InputError(f"--tolerance {name}: follows from the geometry; give tolerances of the lengths instead")
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not (math.isfinite(t) and t > 0):
            raise InputError(f"--tolerance {name}: must be a positive number in {f.unit or 'its unit'}, got {t!r}")
        if t > 0.5 * max(abs(f.value), 1e-300):
            raise InputError(f"--tolerance {name}: {t:g} {f.unit} is more than half of its nominal {f.value:g} {f.unit}")
        axes.append(Axis(f, f.value - t, f.value + t, None))
        nominal.append(f.value)
        tol.append(float(t))
    if not axes:
        raise InputError("tolerance: give the tolerances, --tolerance NAME=VALUE (repeat)")
    rng = np.random.default_rng(seed)
    if distribution == "normal":
        e = rng.standard_normal((count, len(axes))) * (np.array(tol) / 3.0)
    else:
        e = rng.uniform(-1.0, 1.0, (count, len(axes))) * np.array(tol)
    return axes, np.array(nominal)[None, :] + e


def tolerance_study(design, hand: str, tolerances: dict, metrics, distribution: str = "normal", count: int = 1000,
                    seed: int = 0, constraints=(), scheduler=None, workers=None, progress=None, **sweep_args) -> dict:
    """Monte Carlo over the tolerances (module docstring): per metric column its quantiles and how many
    samples lack it; with ``constraints``, the probability that they fail."""
    from .engine import run
    from .fields import hand_fields
    from .sweep import plan

    fields = hand_fields(design, hand)
    axes, X = tolerance_samples(fields, dict(tolerances), distribution, count, seed)
    if not metrics and not constraints:
        raise InputError("tolerance: give the metrics, --metric NAME (or NAME=EXPR), or a --constraint")
    base = plan(design, hand, [f"{a.name}={a.low!r}:{a.high!r}" for a in axes], "sobol", 1, 0, list(metrics),
                list(constraints or ()), **sweep_args)
    p = _given(base, axes, X)
    from .sweep import sweep

    cols = sweep(p, scheduler, workers, progress=progress)
    out = {"samples": X, "columns": cols, "plan": p, "metrics": {}, "count": count, "seed": seed,
           "distribution": distribution}
    for col in _metric_columns(p, metrics):
        y = np.asarray(cols[col], dtype=float)
        have = np.isfinite(y)
        q = np.quantile(y[have], QUANTILES) if have.any() else [math.nan] * 3
        out["metrics"][col] = {"unit": p.units.get(col, ""), "q01": float(q[0]), "q50": float(q[1]),
                               "q99": float(q[2]), "missing": int((~have).sum())}
    if p.constraints:
        fails = ~np.asarray(cols["feasible"], dtype=bool)
        k = int(fails.sum())
        # a binomial proportion and its 95 % Wilson interval
        z, n = 1.959963984540054, count
        ph = k / n
        centre = (ph + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(ph * (1 - ph) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        out["failure"] = {"constraints": [c.text for c in p.constraints], "failed": k,
                          "probability": ph, "low": max(centre - half, 0.0), "high": min(centre + half, 1.0)}
    return out
