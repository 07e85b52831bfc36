"""Which design fields matter, and what manufacturing tolerances do: sensitivity and tolerance studies.

* :func:`global_indices` (``pipeclamp sensitivity``): the fields' global sensitivity indices of
  metrics over ranges (``--vary NAME=LOW:HIGH``), by SALib: Sobol's first-order and total indices
  (Saltelli's sample, N (k + 2) designs for k fields) with their bootstrap confidence intervals, or
  Morris's mu* and sigma (N trajectories, N (k + 1) designs). The samples are drawn first and
  evaluated as the rows of a sweep (:mod:`.engine`, Dask), so every metric of a sweep, one's own
  (``NAME=EXPR``) included, can be analyzed.
* :func:`local` (``pipeclamp sensitivity --local``): the exact derivatives of a metric with respect
  to design fields at the base design, from the derived CasADi functions (CasADi's algorithmic
  differentiation): ``swing``, ``min_transmission_angle``, ``peak_force``, ``natural_frequency``,
  ``clamp_force``, ``clamp_force_seated`` and metrics of your own (``NAME=EXPR``); least and
  largest values where they are (the envelope theorem: the point of a smooth minimum moves with the
  fields to first order without changing the value), a pipe's contact stroke (and a seated pipe's
  stroke and shift) by the implicit function theorem.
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


def _check_count(count, what="--count", low: int = 1, why: str = ""):
    if isinstance(count, bool) or not isinstance(count, int) or not low <= count <= MAX_COUNT:
        raise InputError(f"{what}: must be a whole number from {low} to {MAX_COUNT:,}{why}, got {count!r}")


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
    _check_count(count, low=2, why=f" ({method} needs at least 2 base samples: one gives no "
                                   f"{'confidence interval' if method == 'sobol' else 'sigma'})")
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
#: The metrics with exact local derivatives (and a metric of your own, NAME=EXPR).
LOCAL_METRICS = ("swing", "min_transmission_angle", "peak_force", "natural_frequency", "clamp_force",
                 "clamp_force_seated")
#: The metrics without one, and why (the one line :func:`local` gives).
NOT_SMOOTH = {
    "min_time": "the value of an optimization (its limits switch where they bind); compare designs with a sweep",
    "reach": "the ends of the range of diameters the claws reach, found on a grid of the stroke",
    "assembles": "a yes or no",
}
#: Newton steps at most for a pipe's contact stroke (where the active face's gap is zero).
NEWTON_STEPS = 30


def local(design, hand: str, metric: str, names, **sweep_args) -> dict:
    """The exact derivatives of ``metric`` with respect to the fields ``names`` at the base design of
    ``hand``: {"metric": its column, "unit", "value", "expected" (the sweep's value), "derivatives":
    {field: d metric / d field}, "units", "at"}, in the metric's unit (deg for angles) per the field's.

    The metric is written as a CasADi expression of the fields through the derived functions, as
    :mod:`.synthesize` writes it (its ``_Problem``, with the fields themselves the unknowns), and
    differentiated by CasADi:

    * ``swing``: |phi1(s_max) - phi1(s_min)|;
    * ``min_transmission_angle`` and ``natural_frequency``: the least of a smooth function over the
      stroke, refined between grid points: its derivative at the point where it is least, that point
      held (the envelope theorem: it moves with the fields without changing the value to first
      order), or at the stroke end it is at, that end moving with stroke.0 or stroke.1;
    * ``peak_force``: |force| at the profile sample where it is largest;
    * ``clamp_force``: F / r at each pipe's contact stroke s_c, which its own equation (the active
      face's gap equal to the pipe's radius) fixes: by the implicit function theorem,
      dV/dx = V_x - V_s E_s^-1 E_x; the least over the pipes at the pipe where it is least;
    * ``clamp_force_seated``: F (c2 - c1) / (r1 c2 - r2 c1) (the faces' split of
      :func:`pipeclamp.contact.statics.seated_forces`: r_j a face's closing rate, c_j its normal's
      component along the symmetry line u) at the seat: the stroke s and the shift d of the pipe's
      centre along u are fixed by two equations, the V's seat point P on the line ((P - W) . n = 0)
      and d = (P - W) . u, W the pipe centre; the implicit function theorem on both;
    * ``NAME=EXPR``: the expression as synthesize builds it (min, max and range over the stroke grid
      at the grid point where they are taken, the metrics it reads as above).

    A least or largest value is differentiable where one point attains it; where two do (a tie) the
    derivative is of the one taken. ``min_time``, ``reach``, ``assembles`` and comparisons have none:
    InputError (one line)."""
    import casadi as ca

    from ..contact.solve import ACTIVE_TOLERANCE
    from ..functions import _deserialize, drive_functions, loop_functions
    from .fields import field_named, hand_fields
    from .expression import split_metric
    from .metrics import evaluate, metric_columns
    from .rows import Rows
    from .sweep import plan
    from .synthesize import _drive_params, _Problem, _start_contacts, own_metrics

    own = split_metric(metric) if isinstance(metric, str) else None
    if own is None and metric in NOT_SMOOTH:
        raise InputError(f"--local: {metric} has no derivative: {NOT_SMOOTH[metric]}")
    if own is None and metric not in LOCAL_METRICS:
        raise InputError(f"--local: {shown(metric)} is not a metric with a derivative; metrics: "
                         f"{', '.join(LOCAL_METRICS)}, or NAME=EXPR of your own")
    fields = hand_fields(design, hand)
    names = list(dict.fromkeys(names or ()))
    if not names:
        raise InputError("--local: give the fields, --vary NAME (or NAME=LOW:HIGH; the range is not used)")
    chosen = [field_named(fields, n.split("=", 1)[0]) for n in names]
    if any(f.name in ("p1_start", "p2_start", "pipe_center.0", "pipe_center.1") for f in chosen):
        raise InputError("--local: the start angles and the pipe centre follow from the geometry; vary l1, l2, ... instead")
    if len({f.name for f in chosen}) != len(chosen):
        raise InputError("--vary: a field is given twice")
    x0 = [float(f.value) for f in chosen]
    # a range around each field makes it an unknown of the problem; the unknowns are the fields themselves
    vary = [f"{f.name}={v!r}:{float(np.nextafter(v, math.inf))!r}:2" for f, v in zip(chosen, x0)]
    # the options that one metric of several (pipeclamp sensitivity --local) does not read
    if "clamp_force" not in metric:
        sweep_args.pop("pipes", None)
    if own is None and metric != "peak_force":
        sweep_args.pop("profile", None)
    p = plan(design, hand, vary, metrics=[metric], **sweep_args)
    opts = p.study.options
    cols = evaluate(design, hand, fields, {}, 1, opts)
    if not bool(cols["assembles"][0]):
        raise InputError(f"--local: the base design of hand '{hand}' does not assemble: {cols['reason'][0]}")
    if own is None:
        col = metric_columns(metric, opts.pipes)[0][0]
    else:
        e = next(iter(own_metrics(p).values()))
        if e.tree.kind in ("cmp", "and", "or", "not"):
            raise InputError(f"--local: --metric {e.name} is a comparison (yes or no): it has no derivative")
        col = e.column
    if not math.isfinite(float(cols[col][0])):
        raise InputError(f"--local: the base design has no {col} ({cols['notes'][0] or 'no value'})")
    rows = Rows(design, hand, fields, {}, 1, opts.points)
    start = {**{k: float(v[0]) for k, v in rows.values().items()}, **dict(zip([f.name for f in chosen], x0))}
    try:
        contacts = _start_contacts(p, rows)
        prob = _Problem(p, rows, {**start, "_objective": 1.0}, "swing", [], contacts, direct=True)
    except InputError as exc:
        raise InputError("--local: " + str(exc).removeprefix("synthesize: ")) from None
    sym, h = prob.sym, rows.hand
    u = prob.u
    lf = loop_functions(h.loop)
    sweep_fn = _deserialize(lf.folder / lf.entry["derive"]["sweep"]["file"], h.loop.name)
    # unknowns besides the fields (contact strokes), their values at the design, the equations fixing
    # them, and gaps that must stay closed for the derivative to exist (faces touching at once)
    extra, extra0, equations, closed = [], [], [], []

    def end_or(where: float):
        """s where a least value is: the stroke end as an expression of the fields, else the point (held)."""
        if where == float(rows["stroke.0"][0]):
            return sym["stroke.0"]
        return sym["stroke.1"] if where == float(rows["stroke.1"][0]) else ca.MX(where)

    def clamp(pipe):
        """F * sum(r) / sum(r^2) over the faces in contact at the pipe's contact stroke (contact.clamp_force)."""
        faces_at, force = prob.claw_faces(sym, lf, prob.params, prob.branch)
        sc0, face = contacts[pipe.name]
        sc = ca.MX.sym(f"s_contact_{len(extra)}")
        fs = faces_at(sc, pipe.radius)
        gap = fs[face]["gap"]
        f = ca.Function("contact", [u, sc], [gap, ca.jacobian(gap, sc), ca.vertcat(*[g["gap"] for g in fs])])
        s_k = float(sc0)
        for _ in range(NEWTON_STEPS):  # the contact stroke where the active face's gap is exactly zero
            g, g_s = (float(np.asarray(a).ravel()[0]) for a in f(x0, s_k)[:2])
            step = g / g_s
            s_k -= step
            if abs(step) <= 1e-15 * max(abs(s_k), 1e-3):
                break
        gaps = np.asarray(f(x0, s_k)[2]).ravel()
        active = [j for j in range(len(fs)) if j == face or gaps[j] <= ACTIVE_TOLERANCE]
        rates = [-fs[j]["rate"] for j in active]
        extra.append(sc), extra0.append(s_k), equations.append(gap)
        closed.extend((fs[j]["gap"], pipe.name) for j in active if j != face)
        return force * sum(rates[1:], rates[0]) / sum((r * r for r in rates[1:]), rates[0] * rates[0])

    def seated(pipe):
        """The seated clamp (contact.seated_clamp_force): unknowns the stroke s and the shift d along the
        line u fixed by the seat point P on the line ((P - W) . n = 0) and d = (P - W) . u; the faces'
        split N1 r1 + N2 r2 = F / claws, N1 c1 + N2 c2 = 0 (c_j = n_j . u), so the force
        F (c2 - c1) / (r1 c2 - r2 c1) over both claws."""
        from . import contact as C

        faces_at, force = prob.claw_faces(sym, lf, prob.params, prob.branch)
        (ux, uy), (wx, wy) = prob.claw_line, prob.claw_center
        s_seat, d_seat = ca.MX.sym(f"s_seat_{len(extra)}"), ca.MX.sym(f"shift_{len(extra)}")
        fs0 = faces_at(s_seat, pipe.radius)
        theta, (ox, oy) = fs0[0]["theta"], fs0[0]["pivot"]
        c_, sn = ca.cos(theta), ca.sin(theta)
        p0, p1 = sym["claw.point.0"], sym["claw.point.1"]
        reach_v = pipe.radius / math.sin(math.radians(h.claw.half_angle_deg))
        phi = theta + math.radians(h.claw.bisector_deg)
        px, py = ox + c_ * p0 - sn * p1 + reach_v * ca.cos(phi), oy + sn * p0 + c_ * p1 + reach_v * ca.sin(phi)
        across = (px - wx) * -uy + (py - wy) * ux
        along = (px - wx) * ux + (py - wy) * uy
        eqs = ca.vertcat(across, d_seat - along)
        zz = ca.vertcat(s_seat, d_seat)
        # the base design's seat, as the study finds it, refined by Newton on the two equations
        cr = C.ClawRows(rows, np.array([0]))
        grid = C.stroke_grid(rows, C.GRID)
        sc, _ = C.contact_stroke(cr, grid, cr.clearance(grid)[0], pipe.radius)
        z_k = np.array([a[0] for a in C.seated_stroke(cr, grid, sc, pipe.radius)])
        if not np.all(np.isfinite(z_k)):
            raise InputError(f"--local: the base design has no seat for pipe {pipe.name}")
        fn = ca.Function("seat", [u, zz], [eqs, ca.jacobian(eqs, zz)])
        for _ in range(NEWTON_STEPS):
            e_k, j_k = (np.asarray(a) for a in fn(x0, z_k))
            step = np.linalg.solve(j_k, e_k.ravel())
            z_k = z_k - step
            if abs(step[0]) <= 1e-15 * max(abs(z_k[0]), 1e-3) and abs(step[1]) <= 1e-15:
                break
        extra.extend((s_seat, d_seat)), extra0.extend(float(v) for v in z_k), equations.extend((across, d_seat - along))
        fs = faces_at(s_seat, pipe.radius, (wx + d_seat * ux, wy + d_seat * uy))
        (r1, r2) = (-f_["rate"] for f_ in fs)
        (c1, c2) = (f_["normal"][0] * ux + f_["normal"][1] * uy for f_ in fs)
        return force * (c2 - c1) / (r1 * c2 - r2 * c1)

    def expression(c):
        """Column ``c``'s metric as an expression of the fields, in the column's unit."""
        if c == "min_transmission_angle_deg":
            r = sweep_fn(s=end_or(float(cols["min_transmission_angle_at_m"][0])), sdot=0, sddot=0, moment=0,
                         params=prob.params)
            return ca.atan2(ca.fabs(r["link_cross"]), ca.fabs(r["link_dot"])) * 180 / math.pi
        if c == "natural_frequency_Hz":
            dfn = drive_functions(h.loop)
            dp, _ = _drive_params(sym, dfn.params, prob.branch)
            return dfn.omega_h(s=end_or(float(cols["natural_frequency_at_m"][0])), params=dp)["omega_h"] / (2 * math.pi)
        for base, force in (("clamp_force_N", clamp), ("clamp_force_seated_N", seated)):
            if not c.startswith(base):
                continue
            pipes = [q for q in opts.pipes if c in (base, f"{base}[{q.name}]")]
            values = [float(cols[f"{base}[{q.name}]"][0]) for q in pipes]
            if not pipes or not all(math.isfinite(v) for v in values):
                raise InputError(f"--local: the base design has no {c} ({cols['notes'][0] or 'no pipe given'})")
            try:
                return force(pipes[int(np.argmin(values))])  # the least over the pipes: at the pipe where it is least
            except InputError as exc:
                raise InputError("--local: " + str(exc).removeprefix("synthesize: ")) from None
        if c in NOT_SMOOTH_COLUMNS:
            raise InputError(f"--local: --metric {col} reads {NOT_SMOOTH_COLUMNS[c]}, which has no derivative: "
                             f"{NOT_SMOOTH[NOT_SMOOTH_COLUMNS[c]]}")
        try:
            v = prob.metric_of(c)
        except InputError as exc:
            raise InputError("--local: " + str(exc).removeprefix("synthesize: ")) from None
        if isinstance(v, tuple):
            kind, arr = v
            v = ca.mmin(arr) if kind == "min" else ca.mmax(ca.fabs(arr) if kind == "max_abs" else arr)
        return v

    def scalar(c):  # a metric an expression reads, in SI (rad for an angle)
        v = expression(c)
        return v * math.pi / 180 if c.endswith("_deg") else v

    prob.scalar_of = scalar
    value = expression(col)
    z = ca.vertcat(*extra) if extra else ca.MX(0, 1)
    E = ca.vertcat(*equations) if extra else ca.MX(0, 1)
    G = ca.vertcat(*[g for g, _ in closed]) if closed else ca.MX(0, 1)
    f = ca.Function("metric", [u, z], [value, ca.jacobian(value, u), ca.jacobian(value, z), ca.jacobian(E, u),
                                       ca.jacobian(E, z), ca.jacobian(G, u), ca.jacobian(G, z)])
    v, v_u, v_z, e_u, e_z, g_u, g_z = (np.atleast_2d(np.asarray(a)) for a in f(x0, np.array(extra0)))
    jac = v_u.ravel()
    if extra:  # the implicit function theorem: dz/dx = -E_z^-1 E_x
        dz = -np.linalg.solve(e_z, e_u)
        jac = jac + (v_z @ dz).ravel()
        if closed:  # a second face touching: its gap must stay closed along the change, or the force jumps
            moved = g_u + g_z @ dz
            for i, fl in enumerate(chosen):
                for k, (_, pipe) in enumerate(closed):
                    if abs(moved[k, i]) > 1e-9 * max(abs(e_u[:, i]).max(), 1e-12):
                        raise InputError(f"--local: {col}: the pipe {pipe} touches two faces of the claw at once; a "
                                         f"change of {fl.name} lifts it off one (the force jumps): no derivative")
    return {"metric": col, "unit": p.units.get(col, ""), "value": float(v.ravel()[0]), "expected": float(cols[col][0]),
            "derivatives": {fl.name: float(jac[i]) for i, fl in enumerate(chosen)},
            "units": {fl.name: fl.unit for fl in chosen}, "at": x0}


#: The columns of the metrics without a derivative, by metric.
NOT_SMOOTH_COLUMNS = {"min_time_s": "min_time", "reach_od_min_m": "reach", "reach_od_max_m": "reach"}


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
        f = field_named(fields, name, "--tolerance")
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
