"""Geometry synthesis: the best design of a hand by gradient-based optimization (IPOPT).

The varied fields (``--vary NAME=LOW:HIGH``, within their ranges) are the unknowns. The metrics
and the design's validity are written as CasADi expressions of them through the derived parametric
functions of the hand's loop type (the state function, the drive's omega_h: CasADi gives their
exact derivatives), on the stroke grid of ``points`` points:

* validity: the links' sin^2 = closure / (4 a^2 b^2) (the closure margin of the state function, a
  and b the lengths of the two links of unknown angle) at least PIPECLAMP_SWEEP_SINGULAR^2 at every
  grid point (the loop closes, no dead point), and dphi1/ds keeping the sign it has at the start;
* ``min_transmission_angle`` (deg): its sin^2 at every grid point at least sin^2 of the bound (an
  objective: maximized through a bound variable);
* ``swing`` (deg): |phi1(s_max) - phi1(s_min)|; ``peak_force`` (N): |force| at every profile
  sample below a bound variable; ``natural_frequency`` (Hz): omega_h at every grid point above
  one; ``clamp_force`` (N): per pipe an unknown contact stroke s_c with the active face's gap equal
  to the pipe's radius there (the other face of a V clear of it, the pipe clear of the open
  claws), the clamping force F / r (r the face's closing rate), the least over the pipes.

Constraints are comparisons of these metrics with numbers joined by ``and``. IPOPT starts from
the best rows of a sweep of the same space (the ``starts`` best feasible ones); every local
optimum it returns is evaluated again exactly as a sweep row is (:func:`.metrics.evaluate`), and
kept only if that row assembles and meets the constraints. The result is the best of those and the
best sweep row, so it is never worse than the sweep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..contact import features, linkage
from ..drive.parameters import drive_values
from ..errors import InfeasibleError, InputError, PipeclampError, shown
from ..functions import drive_functions, loop_functions
from .constraints import Constraint
from .engine import study_design
from .fields import hand_fields
from .metrics import evaluate
from .rows import drive_hand, parameter_values

#: Objectives and their sense (+1 minimized, -1 maximized).
OBJECTIVES = {"min_transmission_angle": -1, "swing": -1, "peak_force": 1, "clamp_force": -1, "natural_frequency": -1,
              "min_time": 1}
SINGULAR = 1e-6
#: Inequality constraints are posed this much (relative) inside their bound, so that the exact evaluation
#: of the optimum meets them.
MARGIN = 1e-9
#: The result columns the problem can write, and their metrics.
_COLUMN_METRICS = {"swing_deg": "swing", "min_transmission_angle_deg": "min_transmission_angle",
                   "peak_force_N": "peak_force", "natural_frequency_Hz": "natural_frequency", "clamp_force_N": "clamp_force",
                   "min_time_s": "min_time"}
#: Fields whose change alters a Table 1 profile's samples: not unknowns of a peak_force problem.
PROFILE_FIELDS = ("table1.", "stroke.1")


@dataclass
class Synthesis:
    """The result: the best design's field ``values`` and exact metric ``columns`` (one row), its
    ``objective`` value, the best sweep row's, and every start's outcome."""

    objective: str
    column: str
    sense: int
    value: float
    sweep_value: float
    sweep_row: int
    values: dict
    columns: dict
    starts: list = field(default_factory=list)
    improved: bool = False


class _Sym:
    """The fields of one design as CasADi expressions of the unknowns ``x`` (the varied fields)."""

    def __init__(self, rows, names, x, fixed, varied=()):
        self.rows, self.names, self.x, self.fixed = rows, list(names), x, fixed
        #: every varied field (the unknowns and those of a one-value range)
        self.varied = set(names) | set(varied)

    def __getitem__(self, name):
        if name in self.names:
            return self.x[self.names.index(name)]
        return float(self.fixed[name])


def _params(sym: _Sym, keys, branch: float):
    return ca.vertcat(*parameter_values(keys, sym.__getitem__, branch, lambda f: math.radians(sym.fixed[f])))


def _drive_params(sym: _Sym, keys, branch):
    hand = drive_hand(sym.rows.hand, sym.__getitem__, sym.varied)
    cyl = hand.cylinder
    own = drive_values(hand)
    base = _params(sym, [k for k in keys if k[0] != "drive"], branch)
    out, j = [], 0
    for source, name in keys:
        if source == "drive":
            out.append(own[name])
        else:
            out.append(base[j])
            j += 1
    return ca.vertcat(*out), cyl


def _objective_metric(objective: str, plan=None) -> str:
    if objective not in OBJECTIVES and (plan is None or objective not in {e.name for e in own_metrics(plan).values()}):
        raise InputError(f"--objective: must be one of {', '.join(OBJECTIVES)} or a --metric NAME=EXPR of your own, got "
                         f"{shown(objective)}")
    return objective


def own_metrics(plan) -> dict:
    """The metrics of your own of ``plan`` (--metric NAME=EXPR) by their columns, parsed."""
    from .metrics import parse_custom

    out = {}
    for name, text in plan.study.options.custom:
        e = parse_custom(name, text)
        out[e.column] = e
    return out


def objective_sense(plan, objective: str) -> int:
    """+1 (minimized) or -1 (maximized): a metric's own sense; a metric of your own's from ``plan.sense``."""
    if objective in OBJECTIVES:
        return OBJECTIVES[objective]
    return plan.sense if plan.sense in (1, -1) else -1


class _Problem:
    """The NLP of one start (module docstring)."""

    def __init__(self, plan, rows, start_values: dict, objective: str, constraints, contacts: dict, move=None,
                 direct: bool = False):
        """``direct``: the unknowns are the varied fields themselves (not scaled to [0, 1] over their
        ranges), as the local derivatives of :func:`.sensitivity.local` take them."""
        study = plan.study
        self._start_contacts = contacts
        self._start_move = move
        self.plan, self.rows = plan, rows
        hand = rows.hand
        self.constant = {a.name: a.low for a in study.space.axes if not a.high > a.low}  # a range of one value
        self.axes = [a for a in study.space.axes if a.high > a.low]
        self.names = [a.name for a in self.axes]
        fixed = {name: float(rows[name][0]) for name in rows.fields}
        fixed.update({k: float(v) for k, v in start_values.items()})
        lo = np.array([a.low for a in self.axes])
        hi = np.array([a.high for a in self.axes])
        self.lo, self.hi = lo, hi
        u = ca.MX.sym("u", len(self.names))
        x = u if direct else lo + u * (hi - lo)
        sym = _Sym(rows, self.names, x, fixed, self.constant)
        self.u = u
        fns = loop_functions(hand.loop)
        branch = float(rows.branch[0])
        p = _params(sym, fns.params, branch)
        #: the fields as expressions, the loop's parameters, the branch (for :func:`.sensitivity.local`)
        self.sym, self.params, self.branch = sym, p, branch
        #: a column's metric of your own reads through this where set (col -> its SI expression), else its own form
        self.scalar_of = None
        opts = study.options
        n = opts.points
        s0, s1 = sym["stroke.0"], sym["stroke.1"]
        k = np.arange(n) / (n - 1)
        s_grid = s0 + (s1 - s0) * ca.DM(k).T
        st = fns.state.map(n)(s=s_grid, sdot=0, sddot=0, moment=0, params=ca.repmat(p, 1, n))
        loop = hand.loop
        ia, ib = loop.unknown_vectors
        vals = {q: sym[q] for q in loop.parameters}
        a = loop.vectors[ia].length.evaluate({**vals, "s": s_grid})
        b = loop.vectors[ib].length.evaluate({**vals, "s": s_grid})
        sin2 = st["closure"] / (4 * a * a * b * b)
        sigma = float(np.sign(rows.kinematics["ratio_min"][0]))
        g, lbg, ubg = [], [], []

        def add(expr, low=-ca.inf, high=ca.inf):
            g.append(ca.vec(expr))
            m = g[-1].numel()
            lbg.extend([low] * m)
            ubg.extend([high] * m)

        add(sin2 - SINGULAR**2, 0.0)
        scale_r = max(abs(float(rows.kinematics["ratio_min"][0])), abs(float(rows.kinematics["ratio_max"][0])), 1e-9)
        add(sigma * st["dphi1_ds"] / scale_r, 1e-6)
        # cross-field conditions of a design file, where both sides can change
        for left, right in (("cylinder.rod", "cylinder.bore"),):
            if left in self.names or right in self.names:
                add((sym[right] - sym[left]) / 0.01, 1e-6)
        if "stroke.0" in self.names or "stroke.1" in self.names:
            add((s1 - s0) / 1e-3, 1e-3)
        if "J1" in self.names or "m1" in self.names or "c1" in self.names:
            add(sym["J1"] - sym["m1"] * sym["c1"] ** 2, 0.0)
        extra_x, extra_lo, extra_hi, extra_0 = [], [], [], []
        # the problem's lists, which a metric built later (metric_of) extends: its constraints and extra unknowns
        self.g_list, self.extra_x, self.extra_0 = g, extra_x, extra_0
        self.metric = {}
        self._own = own_metrics(plan)
        def metric_expr(col):
            if col in self.metric:
                return self.metric[col]
            name = _COLUMN_METRICS.get(col, "clamp_force" if col.startswith("clamp_force_N[") else None)
            if name == "swing":
                e = ca.fabs(st["phi1"][n - 1] - st["phi1"][0]) * 180 / math.pi
            elif name == "min_transmission_angle":
                e = ("min_sin2", sin2)
            elif name == "peak_force":
                e = ("max_abs", self._profile_forces(sym, fns, p))
            elif name == "natural_frequency":
                dfn = drive_functions(hand.loop)
                dp, _ = _drive_params(sym, dfn.params, branch)
                w = dfn.omega_h.map(n)(s=s_grid, params=ca.repmat(dp, 1, n))["omega_h"] / (2 * math.pi)
                e = ("min", w)
            elif name == "min_time":
                e = self._min_time(sym, fns, p, add, extra_x, extra_lo, extra_hi, extra_0)
            elif name == "clamp_force":
                e = ("min", self._clamp(sym, fns, p, branch, col, add, extra_x, extra_lo, extra_hi, extra_0))
            elif col in self._own:
                e = self._custom(self._own[col], sym, fns, p, st, s_grid, branch, metric_expr)
                if isinstance(e, tuple):  # min or max over the grid: a bound on every point, as the study's own
                    self.metric[col] = e
                    return e
            else:
                raise InputError(f"synthesize: {col} cannot be a constraint of synthesize (its metrics: "
                                 f"{', '.join(_COLUMN_METRICS)}, clamp_force_N[SIZE])")
            self.metric[col] = e
            return e

        #: a column's metric: an expression, or (kind, array) for a least or largest value over points
        self.metric_of = metric_expr
        # constraints
        for cons in constraints:
            for c in cons:
                e = metric_expr(c.metric)
                margin = MARGIN * max(abs(c.value), 1e-12)  # a hair inside: the exact check must pass
                lo_b, hi_b = {">": (c.value + margin, ca.inf), ">=": (c.value + margin, ca.inf),
                              "<": (-ca.inf, c.value - margin), "<=": (-ca.inf, c.value - margin),
                              "==": (c.value, c.value)}[c.op]
                if isinstance(e, tuple):
                    kind, arr = e
                    if kind == "min_sin2":
                        v = math.sin(math.radians(min(max(c.value, 0.0), 90.0))) ** 2
                        if hi_b == ca.inf:
                            add(arr - v, 0.0)
                        else:
                            raise InputError(f"synthesize: {c.metric} {c.op} {c.value:g}: only a lower bound on "
                                             "min_transmission_angle is supported")
                    elif kind == "min":
                        if hi_b == ca.inf:
                            add(arr, lo_b)
                        elif c.metric in self._own:  # an upper bound on a least value: not smooth, but exact
                            add(ca.mmin(arr), lo_b, hi_b)
                        else:
                            raise InputError(f"synthesize: {c.metric} {c.op} {c.value:g}: only a lower bound on it is "
                                             "supported")
                    elif kind == "max":
                        if lo_b == -ca.inf:
                            add(arr, -ca.inf, hi_b)
                        else:
                            add(ca.mmax(arr), lo_b, hi_b)
                    elif kind == "max_abs":
                        if lo_b == -ca.inf:
                            add(ca.fabs(arr), -ca.inf, hi_b)
                        else:
                            raise InputError(f"synthesize: {c.metric} {c.op} {c.value:g}: only an upper bound on it "
                                             "is supported")
                else:
                    add(e, lo_b, hi_b)
        # objective
        e = metric_expr(_column(plan, objective))
        sense = objective_sense(plan, objective)
        if isinstance(e, tuple) and e[0] in ("min", "max") and (e[0] == "min") != (sense < 0):
            e = ca.mmin(e[1]) if e[0] == "min" else ca.mmax(e[1])  # the least minimized, the largest maximized
        if isinstance(e, tuple) and e[0] == "max":
            kind, arr = e
            tau = ca.MX.sym("tau")
            t0 = float(start_values.get("_objective", 1.0))
            scale = max(abs(t0), 1e-9)
            add((tau - arr) / scale, 0.0)
            obj = tau / scale
            extra_x.append(tau), extra_lo.append(-ca.inf), extra_hi.append(ca.inf), extra_0.append(t0 + 1e-3 * scale)
        elif isinstance(e, tuple):
            kind, arr = e
            tau = ca.MX.sym("tau")
            t0 = float(start_values.get("_objective", 1.0))
            if kind == "min_sin2":
                add(arr - tau, 0.0)
                t_start = math.sin(math.radians(t0)) ** 2
                obj = -tau / max(t_start, 1e-6)
                extra_x.append(tau), extra_lo.append(0.0), extra_hi.append(1.0), extra_0.append(t_start * 0.999)
            elif kind == "min":
                scale = max(abs(t0), 1e-9)
                add((arr - tau) / scale, 0.0)
                obj = -tau / scale
                extra_x.append(tau), extra_lo.append(-ca.inf), extra_hi.append(ca.inf), extra_0.append(t0 * 0.999)
            else:  # max_abs, minimized
                scale = max(abs(t0), 1e-9)
                add((tau - ca.fabs(arr)) / scale, 0.0)
                obj = tau / scale
                extra_x.append(tau), extra_lo.append(0.0), extra_hi.append(ca.inf), extra_0.append(t0 * 1.001)
        else:
            t0 = float(start_values.get("_objective", 1.0))
            obj = sense * e / max(abs(t0), 1e-9)
        self.w = ca.vertcat(u, *extra_x)
        self.lbw = [0.0] * len(self.names) + extra_lo
        self.ubw = [1.0] * len(self.names) + extra_hi
        u0 = [float(start_values[nm]) if direct else (float(start_values[nm]) - a.low) / (a.high - a.low)
              for nm, a in zip(self.names, self.axes)]
        self.w0 = u0 + extra_0
        self.nlp = {"x": self.w, "f": obj, "g": ca.vertcat(*g)}
        self.lbg, self.ubg = lbg, ubg

    def _custom(self, expr, sym, fns, p, st, s_grid, branch, metric_expr):
        """A metric of your own (:mod:`.expression`) as a CasADi expression of the unknowns: its
        per-point quantities from the derived functions on the stroke grid (or at at(s=X)), its
        reductions mmin, mmax, the trapezoidal mean; exact derivatives (of a piecewise-smooth
        function where it takes a min or max)."""
        from ..functions import _deserialize

        hand = self.rows.hand
        lf = loop_functions(hand.loop)
        sweep_fn = _deserialize(lf.folder / lf.entry["derive"]["sweep"]["file"], hand.loop.name)
        n = self.plan.study.options.points

        def quantity(name, where):
            s, m = (s_grid, n) if where is None else (ca.MX(where), 1)
            if name == "s":
                return s
            if name == "force":
                return self._profile_forces(sym, fns, p)
            if name == "mechanical_advantage":
                raise InputError(f"synthesize: --metric {expr.name}: mechanical_advantage is not available to the "
                                 "optimizer (it needs the contact at every point); use it in pipeclamp sweep")
            if name == "omega_h":
                dfn = drive_functions(hand.loop)
                dp, _ = _drive_params(sym, dfn.params, branch)
                return dfn.omega_h.map(m)(s=s, params=ca.repmat(dp, 1, m))["omega_h"]
            r = sweep_fn.map(m)(s=s, sdot=0, sddot=0, moment=0, params=ca.repmat(p, 1, m))
            if name == "transmission_angle":
                return ca.atan2(ca.fabs(r["link_cross"]), ca.fabs(r["link_dot"]))
            return r[name]

        def scalar(col):
            if self.scalar_of is not None:
                return self.scalar_of(col)
            e = metric_expr(col)
            if not isinstance(e, tuple):
                return e * math.pi / 180 if col.endswith("_deg") else e
            kind, arr = e
            if kind == "min_sin2":
                return ca.asin(ca.sqrt(ca.mmin(arr)))
            return ca.mmin(arr) if kind == "min" else ca.mmax(ca.fabs(arr))

        def reduce(fn, v):
            if fn == "min":
                return ca.mmin(v)
            if fn == "max":
                return ca.mmax(v)
            if fn == "range":
                return ca.mmax(v) - ca.mmin(v)
            m = v.numel()
            if m == 1:
                return v
            w = np.ones(m)
            w[0] = w[-1] = 0.5
            return ca.dot(ca.vec(v), ca.DM(w)) / (m - 1)

        cmp = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
               "==": lambda a, b: a == b, "!=": lambda a, b: a != b}

        def ev(node, where=None):
            k = node.kind
            if k == "num":
                return ca.MX(node.value)
            if k == "quantity":
                return quantity(node.value, where)
            if k == "scalar":
                from .metrics import metric_columns

                return scalar(metric_columns(node.value)[0][0])
            if k == "pipe":
                return scalar(f"clamp_force_N[{node.value}]")
            if k == "pipe_seated":
                return scalar(f"clamp_force_seated_N[{node.value}]")
            if k == "at":
                return ev(node.items[0], node.value)
            if k == "reduce":
                return reduce(node.value, ev(node.items[0], where))
            a = [ev(i, where) for i in node.items]
            if k == "neg":
                return -a[0]
            if k == "pow":
                return a[0] ** node.value
            if k == "pointwise":
                return ca.fabs(a[0]) if node.value == "abs" else ca.sqrt(a[0])
            if k == "pair":
                return (ca.fmin if node.value == "min" else ca.fmax)(a[0], a[1])
            if k == "op":
                return {"+": lambda x, y: x + y, "-": lambda x, y: x - y, "*": lambda x, y: x * y,
                        "/": lambda x, y: x / y}[node.value](a[0], a[1])
            if k == "cmp":
                return cmp[node.value](a[0], a[1])
            if k == "and":
                return ca.logic_and(a[0], a[1])
            if k == "or":
                return ca.logic_or(a[0], a[1])
            if k == "not":
                return ca.logic_not(a[0])
            raise KeyError(k)  # pragma: no cover - the parser admits only these

        factor = 180 / math.pi if expr.unit == "deg" else 1.0
        tree = expr.tree
        if tree.kind == "reduce" and tree.value in ("min", "max") and tree.items[0].grid == "stroke":
            return tree.value, ev(tree.items[0]) * factor
        return ev(tree) * factor

    def _min_time(self, sym, fns, p, add, extra_x, extra_lo, extra_hi, extra_0):
        """The minimum-time move over the stroke as part of the problem: the speed squared x_k at the
        planner's nodes (cosine-clustered, rest at both ends) unknowns, constant acceleration per
        interval, the force limits at both ends of every interval and the speed limit at every node
        (the planner's discretization, :mod:`pipeclamp.optimize.planner`); the duration
        sum 2 h_k / (sqrt(x_k) + sqrt(x_k+1))."""
        n = self.plan.study.options.intervals
        move = self._start_move
        if move is None:
            raise InputError("synthesize: the start design has no minimum-time move")
        xi = (1.0 - np.cos(np.pi * np.arange(n + 1) / n)) / 2.0
        s0, s1 = sym["stroke.0"], sym["stroke.1"]
        nodes = s0 + (s1 - s0) * ca.DM(xi).T
        h = (s1 - s0) * ca.DM(np.diff(xi)).T
        x = ca.MX.sym("speed2", n - 1)
        x0 = np.maximum(np.asarray(move["sdot"], dtype=float)[1:-1] ** 2, 1e-12)
        scale = float(np.max(x0))
        extra_x.append(x), extra_lo.extend([0.0] * (n - 1)), extra_hi.extend([ca.inf] * (n - 1))
        extra_0.extend(list(x0))
        X = ca.vertcat(0, x, 0).T
        v = ca.sqrt(X)
        acc = (X[1:] - X[:-1]) / (2 * h)
        hand = self.rows.hand
        _, cyl = _drive_params(sym, drive_functions(hand.loop).params, float(self.rows.branch[0]))
        ps, pr = sym["hydraulics.supply_pressure"], sym["hydraulics.return_pressure"]
        fmax = ps * cyl.bore_area - pr * cyl.annulus_area
        fmin = -(ps * cyl.annulus_area - pr * cyl.bore_area)
        if move.get("speed_limited_by") == "valve_opening" or (hand.pump_flow is None and "pump_flow" not in sym.varied
                                                               and "table1.extend_speed" not in sym.varied):
            vmax = move["speed_max"]  # the start design's default (optimize.limits): geometry does not change it
        elif hand.pump_flow is not None or "pump_flow" in sym.varied:
            vmax = sym["pump_flow"] / cyl.bore_area
        else:
            vmax = sym["table1.extend_speed"]
        given = dict(self.plan.study.options.limits)  # the limits given replace the defaults, as in the sweep
        fmax, fmin = given.get("force_max", fmax), given.get("force_min", fmin)
        vmax = given.get("speed_max", vmax)
        if "accel_max" in given and math.isfinite(given["accel_max"]):
            add((given["accel_max"] - ca.fabs(acc)) / given["accel_max"], 0.0)
        f_scale = float(max(abs(move["force_max"]), 1.0))
        moment = given.get("moment", 0.0)  # as the sweep's min_time has it
        state = fns.state.map(n)
        for at in (slice(0, n), slice(1, n + 1)):
            f = state(s=nodes[at], sdot=v[at], sddot=acc, moment=moment, params=ca.repmat(p, 1, n))["force"]
            add((f - fmin) / f_scale, 0.0)
            add((fmax - f) / f_scale, 0.0)
        add((vmax * vmax - x) / scale, 0.0)
        return ca.sum2(2 * h / (v[:-1] + v[1:]))

    def _profile_forces(self, sym, fns, p):
        from types import SimpleNamespace

        from ..simulate import make_profile

        if any(n.startswith(PROFILE_FIELDS) for n in self.names):
            raise InputError("synthesize: peak_force needs a fixed profile; table1.* and stroke.1 cannot vary with it")
        o = self.plan.study.options
        t1 = self.rows.hand.table1
        L = self.rows.hand.stroke[1] - self.rows.hand.stroke[0]
        prof = make_profile(SimpleNamespace(name=self.rows.hand.name, table1=t1, stroke=(0.0, L)), o.profile, o.dt, o.ramp)
        m = len(prof.t)
        f = fns.state.map(m)(s=sym["stroke.0"] + ca.DM(prof.s).T, sdot=ca.DM(prof.sdot).T, sddot=ca.DM(prof.sddot).T,
                              moment=o.moment, params=ca.repmat(p, 1, m))
        return f["force"]

    def claw_faces(self, sym, fns, p, branch):
        """(faces_at(s, r): the claw's faces (features.faces, with each one's closing ``rate``) at
        stroke s on a pipe of radius r, the cylinder's force at the supply pressure) as expressions
        of the fields."""
        hand = self.rows.hand
        if hand.claw is None:
            raise InputError(f"synthesize: hand '{hand.name}' has no claw: no clamping force")
        if any(n in self.names for n in ("claw.bisector", "claw.half_angle")):
            raise InputError("synthesize: claw.bisector and claw.half_angle cannot vary for clamp_force")
        loop = hand.loop
        mount = linkage.mounting(loop)
        claw = hand.claw
        from types import SimpleNamespace

        cl = SimpleNamespace(kind=claw.kind, point=(sym["claw.point.0"], sym["claw.point.1"]), radius=sym["claw.radius"],
                             bisector_deg=claw.bisector_deg, half_angle_deg=claw.half_angle_deg)
        ops = linkage.casadi_ops()
        geo = {q: sym[q] for q in loop.parameters}
        # the symmetry line: the rod pin's displacement over the stroke (contact.linkage.frame)
        ends = []
        for s in (sym["stroke.0"], sym["stroke.1"]):
            st = fns.state(s=s, sdot=0, sddot=0, moment=0, params=p)
            ends.append(linkage.points(loop, mount, geo, s, st["phi1"], st["phi2"], ops)["pin"])
        ex, ey = ((ends[1][i] - ends[0][i]) / (sym["stroke.1"] - sym["stroke.0"]) for i in (0, 1))
        h = ca.sqrt(ex * ex + ey * ey)
        nx, ny = -ey / h, ex / h
        if {"pipe_center.0", "pipe_center.1"} & sym.varied:
            center = (sym["pipe_center.0"], sym["pipe_center.1"])
        else:  # the base design's pipe centre moved onto the symmetry line, as a sweep row has it
            cx, cy = self.rows.fields["pipe_center.0"].value, self.rows.fields["pipe_center.1"].value
            off = (cx - ends[0][0]) * nx + (cy - ends[0][1]) * ny
            center = (cx - off * nx, cy - off * ny)
        _, cyl = _drive_params(sym, drive_functions(loop).params, branch)
        force = sym["hydraulics.supply_pressure"] * cyl.bore_area - sym["hydraulics.return_pressure"] * cyl.annulus_area

        def faces_at(s, r, at=None):
            """The faces at stroke s, the pipe (radius r) centred at ``at`` (default the pipe centre);
            with the arm's angle theta and pivot."""
            st = fns.state(s=s, sdot=0, sddot=0, moment=0, params=p)
            pts = linkage.points(loop, mount, geo, s, st["phi1"], st["phi2"], ops)
            theta = linkage.arm_angle(loop, mount, geo, st["phi1"], ops)
            fs = features.faces(cl, pts["pivot"], theta, center if at is None else at, r, ops)
            for f_ in fs:
                f_["rate"] = features.gap_rate(f_, pts["pivot"], mount.arm_p1 * st["dphi1_ds"])
                f_["theta"], f_["pivot"] = theta, pts["pivot"]
            return fs

        #: the unit vector along the symmetry line and the pipe centre, expressions of the fields
        self.claw_line, self.claw_center = (ex / h, ey / h), center
        return faces_at, force

    def _clamp(self, sym, fns, p, branch, name, add, extra_x, extra_lo, extra_hi, extra_0):
        pipes = self.plan.study.options.pipes
        if "[" in name:
            pipes = [q for q in pipes if f"clamp_force_N[{q.name}]" == name]
        faces_at, force = self.claw_faces(sym, fns, p, branch)
        s0, s1 = sym["stroke.0"], sym["stroke.1"]
        values = []
        start = self._start_contacts

        for q in pipes:
            sc0, face = start.get(q.name, (None, None))
            if sc0 is None:
                raise InputError(f"synthesize: the start design does not reach pipe {q.name}")
            sc = ca.MX.sym(f"s_contact_{len(extra_x)}")
            extra_x.append(sc), extra_lo.append(-ca.inf), extra_hi.append(ca.inf), extra_0.append(sc0)
            # in mm; the contact a micrometre inside the stroke and the open claws a micrometre clear of the pipe,
            # so that the exact evaluation finds the same first contact
            add((sc - s0) / 1e-3, 1e-3)
            add((s1 - sc) / 1e-3, 1e-3)
            fs = faces_at(sc, q.radius)
            add(fs[face]["gap"] / 1e-3, 0.0, 0.0)
            for j, f_ in enumerate(fs):
                if j != face:
                    add(f_["gap"] / 1e-3, 1e-3)
            fs0 = faces_at(s0, q.radius)
            for f_ in fs0:
                add(f_["gap"] / 1e-3, 1e-3)
            rate = -fs[face]["rate"]
            add(rate, 1e-9)
            values.append(force / rate)
        return ca.vertcat(*values)

    def solve(self):
        solver = ca.nlpsol("synthesis", "ipopt", self.nlp, {"ipopt.print_level": 0, "print_time": False,
                                                             "ipopt.sb": "yes", "ipopt.max_iter": 300,
                                                             "ipopt.tol": 1e-10, "ipopt.constr_viol_tol": 1e-12,
                                                             "ipopt.bound_relax_factor": 0.0})
        res = solver(x0=self.w0, lbx=self.lbw, ubx=self.ubw, lbg=self.lbg, ubg=self.ubg)
        status = solver.stats().get("return_status", "")
        u = np.clip(np.asarray(res["x"]).ravel()[:len(self.names)], 0.0, 1.0)
        return {**self.constant, **{nm: float(a.low + ui * (a.high - a.low)) for nm, a, ui in zip(self.names, self.axes, u)}}, \
            status


#: Most local optimizations of one synthesis.
MAX_STARTS = 100


def synthesize(plan, objective: str, starts: int = 5, scheduler=None, progress=None) -> Synthesis:
    """The best design of the planned space ``plan`` for ``objective`` (module docstring)."""
    from .sweep import sweep

    if isinstance(starts, bool) or not isinstance(starts, int) or not 1 <= starts <= MAX_STARTS:
        raise InputError(f"starts: must be an integer from 1 to {MAX_STARTS}, got {starts!r}")
    objective = _objective_metric(objective, plan)
    study = plan.study
    for c in plan.constraints:
        _check_conjunction(c)
    if not study.space.axes:
        raise InputError("synthesize: give the fields to vary, --vary NAME=LOW:HIGH:COUNT")
    _check_unknowns(plan, objective)
    cols = sweep(plan, scheduler, progress=progress)
    col = _column(plan, objective)
    sense = objective_sense(plan, objective)
    ok = np.asarray(cols.get("feasible", cols["assembles"]), dtype=bool) & np.isfinite(cols[col])
    if not ok.any():
        raise InfeasibleError("synthesize: no design of the starting sweep assembles and meets the constraints; widen "
                              "the ranges or give more points")
    idx = np.nonzero(ok)[0]
    order = idx[np.argsort(sense * cols[col][idx], kind="stable")]
    best_row = int(order[0])
    best = {"value": float(cols[col][best_row]), "row": best_row, "values": _row_values(cols, plan, best_row)}
    design = study_design(study)
    fields = hand_fields(design, study.hand)
    outcomes = []
    winner = (best["value"], best["values"], None)
    for r in order[:starts]:
        r = int(r)
        start = _row_values(cols, plan, r)
        try:
            got, status = _local(plan, design, fields, start, objective, float(cols[col][r]), cols, r)
        except PipeclampError:
            raise
        except (RuntimeError, ValueError) as exc:
            outcomes.append({"row": r, "start": float(cols[col][r]), "status": f"failed: {str(exc).splitlines()[0]}"})
            continue
        check = _exact(plan, design, fields, got)
        value = float(check[col][0])
        good = bool(np.asarray(check.get("feasible", check["assembles"]))[0]) and math.isfinite(value)
        outcomes.append({"row": r, "start": float(cols[col][r]), "value": value if good else None, "status": status,
                         "valid": good})
        if good and sense * value < sense * winner[0]:
            winner = (value, got, check)
    value, values, check = winner
    if check is None:
        check = _exact(plan, design, fields, values)
    return Synthesis(objective, col, sense, value, best["value"], best_row, values,
                     {k: v[0] for k, v in check.items()}, outcomes, improved=sense * value < sense * best["value"])


def _check_unknowns(plan, objective: str) -> None:
    """InputError (one line), before any work, for unknowns the problem cannot take."""
    cols = {_column(plan, objective)} | {c.metric for cons in plan.constraints for c in _comparisons(cons)}
    names = [a.name for a in plan.study.space.axes if a.high > a.low]
    if "peak_force_N" in cols and any(n.startswith(PROFILE_FIELDS) for n in names):
        raise InputError("synthesize: peak_force needs a fixed profile; table1.* and stroke.1 cannot vary with it")
    if any(c.startswith("clamp_force") for c in cols) and {"claw.bisector", "claw.half_angle"} & set(names):
        raise InputError("synthesize: claw.bisector and claw.half_angle cannot vary for clamp_force")
    own = own_metrics(plan)
    for c in cols:
        if c in own and own[c].seated_pipes:
            raise InputError(f"synthesize: --metric {own[c].name} reads clamp_force_seated[SIZE], which synthesize "
                             "cannot optimize (its seat's stroke is not written as an expression of the fields); use "
                             "clamp_force[SIZE], or a sweep")
        if c not in _COLUMN_METRICS and not c.startswith("clamp_force_N[") and c not in own:
            raise InputError(f"synthesize: {c} cannot be a constraint of synthesize (its metrics: "
                             f"{', '.join(_COLUMN_METRICS)}, clamp_force_N[SIZE])")


def _check_conjunction(c: Constraint) -> None:
    node = c.tree
    items = node.items if node.kind == "and" else (node,)
    for it in items:
        if it.kind != "cmp" or it.cmp.op == "!=":
            raise InputError(f"synthesize: --constraint {shown(c.text)}: only comparisons (<, <=, >, >=, ==) joined by "
                             "'and' can be optimization constraints")


def _column(plan, objective):
    from .metrics import metric_columns

    if objective not in OBJECTIVES:
        return next(c for c, e in own_metrics(plan).items() if e.name == objective)
    return metric_columns(objective, plan.study.options.pipes)[0][0]


def _row_values(cols, plan, r) -> dict:
    out = {}
    for a in plan.study.space.axes:
        out[a.name] = float(cols[a.field.column][r])
    return out


def _exact(plan, design, fields, values) -> dict:
    """The row of the field ``values`` evaluated as a sweep row, with ``feasible``."""
    study = plan.study
    cols = evaluate(design, study.hand, fields, {k: np.array([v]) for k, v in values.items()}, 1, study.options)
    if plan.constraints:
        feasible = np.asarray(cols["assembles"], dtype=bool).copy()
        for c in plan.constraints:
            feasible &= c.holds(cols)
        cols["feasible"] = feasible
    return cols


def _local(plan, design, fields, start: dict, objective: str, start_value: float, cols, r):
    from .rows import Rows

    study = plan.study
    rows = Rows(design, study.hand, fields, {k: np.array([v]) for k, v in start.items()}, 1, study.options.points)
    sv = {**{k: float(v[0]) for k, v in rows.values().items()}, "_objective": start_value}
    cons = [_comparisons(c) for c in plan.constraints]
    move = None
    if objective == "min_time" or any(c.metric == "min_time_s" for cs in cons for c in cs):
        from .fields import row_design

        h = row_design(design, study.hand, fields, {k: float(v[0]) for k, v in rows.values().items()}).hand(study.hand)
        given = dict(study.options.limits)
        lim = {k: v for k, v in given.items() if k != "moment"}
        m = h.optimize("time", intervals=study.options.intervals, moment=given.get("moment", 0.0),
                       **({"limits": lim} if lim else {}))
        if m.status != "optimal":
            raise ValueError(f"the start design's minimum-time move: {m.status}")
        move = {"sdot": m.sdot, "force_max": m.limits.force_max, "speed_max": m.limits.speed_max,
                "speed_limited_by": m.limits.speed_limited_by}
    prob = _Problem(plan, rows, sv, objective, cons, _start_contacts(plan, rows), move)
    return prob.solve()


def _comparisons(c: Constraint):
    node = c.tree
    items = node.items if node.kind == "and" else (node,)
    return [it.cmp for it in items]


def _start_contacts(plan, rows) -> dict:
    """Per pipe, (contact stroke, active face) of the start design."""
    from . import contact as C

    out = {}
    if rows.hand.claw is None or not plan.study.options.pipes:
        return out
    idx = np.array([0])
    cr = C.ClawRows(rows, idx)
    s = C.stroke_grid(rows, C.GRID)
    c, _ = cr.clearance(s)
    for q in plan.study.options.pipes:
        sc, reaches = C.contact_stroke(cr, s, c, q.radius)
        if not reaches[0]:
            continue
        fs = cr.faces(np.array([[sc[0]]]), q.radius)
        gaps = [float(np.asarray(f["gap"]).ravel()[0]) for f in fs]
        out[q.name] = (float(sc[0]), int(np.argmin(np.abs(gaps))))
    return out
