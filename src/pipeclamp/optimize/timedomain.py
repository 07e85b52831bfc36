"""Moves posed over time: the energy, jerk and mix objectives, any move with a jerk limit, and the
multibody model's moves other than the minimum time (see :mod:`.multibody`).

N intervals of constant jerk (their lengths clustered toward both ends, cosine spacing), exact
integration of s, sdot, sddot across each, rest (sdot = sddot = 0) at both ends (or an end speed
up to ``end_arm_speed``'s), the duration fixed (energy, jerk) or free (time, mix with a time
weight). The limits hold at the nodes and at two interior points of every interval (the
Gauss-Lobatto points, where the speed, a quadratic in time, and the force are checked too).

The energy is the hydraulic energy the pump delivers, the integral of F*sdot where it is positive
(a cylinder gives nothing back to the supply when the load drives it). It is bounded on each
interval by the 4-point Gauss-Lobatto rule over epigraph variables e >= max(0, F*sdot) at the
nodes and the two interior points (exact for polynomials of degree 5; the power of a constant-jerk
interval is one, up to the slowly varying model coefficients), so the optimizer cannot hide power
between the points where it is counted. The energy-optimal move is found lexicographically: first
the least energy E* with nothing else in the objective, then the least jerk (the integral of
jerk^2) among the moves within :data:`ENERGY_SLACK` of E*: the tie-breaker makes the flat optimum
unique without moving it by more than that. The reported energy is the returned move's, integrated
by the simulator on a grid 40 times finer.

Every problem is built once per interval count and structure (equivalent or multibody model, free
or fixed duration, with or without the energy term, a constant moment or a table) as a CasADi
Function whose inputs are the initial guess and the parameters (the hand's geometry and masses,
the limits, the end points, the duration, the weights, the interval fractions), and reused.
"""

from __future__ import annotations

import math
import numbers
import time as _time

import casadi as ca
import numpy as np

from ..errors import InputError
from .checks import with_violations
from .limits import Limits, resolve_limits
from .move import check_intervals, check_moment, cosine_nodes, end_speed, move_geometry, moment_values
from .result import OptimalMove, failed

#: The energy-optimal move: the least jerk among the moves within this (relative) of the least energy.
ENERGY_SLACK = 1e-3
#: Relative weight of the jerk tie-breaker of the minimum-time objective with a jerk limit.
TIME_JERK_WEIGHT = 1e-10
#: The energy of a result is integrated on a grid this many times finer than its intervals.
ENERGY_REFINE = 40
#: Infinity for IPOPT's bounds.
_INF = 1e30
#: Gauss-Lobatto points inside an interval (fractions of it) and the 4-point rule's weights.
LOBATTO = (0.5 - 0.5 / math.sqrt(5.0), 0.5 + 0.5 / math.sqrt(5.0))
LOBATTO_WEIGHTS = (1.0 / 12.0, 5.0 / 12.0, 5.0 / 12.0, 1.0 / 12.0)
#: The moment table is resampled against the normalized stroke on this many points.
MOMENT_GRID = 201


def objective_weights(objective: str, weights: dict | None) -> dict:
    """The weights of the time, energy and jerk terms (each scaled by its size on a reference move)."""
    if objective == "mix":
        if not isinstance(weights, dict) or not weights:
            raise InputError("weights: the mix objective needs weights, e.g. {'time': 1, 'energy': 0.5, 'jerk': 0.1}")
        bad = set(weights) - {"time", "energy", "jerk"}
        if bad:
            raise InputError(f"weights: unknown term '{sorted(bad)[0]}' (terms: time, energy, jerk)")
        out = {}
        for k in ("time", "energy", "jerk"):
            v = weights.get(k, 0.0)
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise InputError(f"weights: {k} must be a number, got {v!r}")
            out[k] = float(v)
        if any(not math.isfinite(v) or v < 0 for v in out.values()) or not any(out.values()):
            raise InputError("weights: must be finite, >= 0 and not all 0")
        return out
    if weights is not None:
        raise InputError(f"weights: only with the mix objective, not {objective!r}")
    return {
        "time": {"time": 1.0, "energy": 0.0, "jerk": TIME_JERK_WEIGHT},
        "energy": {"time": 0.0, "energy": 1.0, "jerk": 0.0},
        "jerk": {"time": 0.0, "energy": 0.0, "jerk": 1.0},
    }[objective]


def jerk_scale(s_from, s_to, duration) -> float:
    """The jerk cost of a cosine move of the same length and duration (to scale the jerk term)."""
    D = abs(s_to - s_from)
    return (D / 2) ** 2 * (math.pi / duration) ** 6 * duration / 2


def _check_duration(duration, objective):
    if isinstance(duration, bool) or not isinstance(duration, numbers.Real) or not math.isfinite(duration) \
            or duration <= 0:
        raise InputError(f"duration: the {objective} objective needs a duration > 0 s, got {duration!r}")
    return float(duration)


def _check_jerk_max(jerk_max):
    if jerk_max is None:
        return None
    if isinstance(jerk_max, bool) or not isinstance(jerk_max, numbers.Real) or not math.isfinite(jerk_max) \
            or jerk_max <= 0:
        raise InputError(f"jerk_max: must be a finite number > 0 m/s^3, got {jerk_max!r}")
    return float(jerk_max)


def time_domain(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                intervals: int = 100, duration: float | None = None, jerk_max: float | None = None,
                model: str = "equivalent", friction: bool = True, end_arm_speed: float | None = None,
                weights: dict | None = None, **limit_overrides) -> OptimalMove:
    """A move posed over time, constant jerk per interval (see the module docstring).

    ``objective``: ``time`` (free duration), ``energy`` or ``jerk`` (``duration`` in s required),
    ``mix`` (``weights``); ``model``: ``equivalent`` or ``multibody`` (with joint friction unless
    ``friction=False``); ``jerk_max`` (m/s^3) limits the jerk.
    """
    moment = check_moment(moment)
    if model not in ("equivalent", "multibody"):
        raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")
    limits = resolve_limits(hand, limits, limit_overrides)
    N = check_intervals(intervals)
    jerk_max = _check_jerk_max(jerk_max)
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    w = objective_weights(objective, weights)
    if w["time"] > 0 and duration is not None:
        raise InputError("duration: not with an objective that weighs the time (the duration is what it minimizes)")
    if w["time"] == 0:
        duration = _check_duration(duration, objective)
    t0 = _time.perf_counter()
    from .dispatch import minimum_time

    # the minimum time without a jerk limit (equivalent model): a feasibility test, the scale of
    # the terms and the duration's lower bound
    base = minimum_time(hand, s_from, s_to, limits, moment, max(N, 50), end_arm_speed)
    if base.status == "infeasible":
        return OptimalMove(**{**base.__dict__, "objective": objective, "model": model, "friction": bool(friction)})
    if w["time"] == 0 and duration < base.duration * (1 - 1e-9):
        return failed(hand, "infeasible",
                      f"duration {duration:g} s is shorter than the minimum time {base.duration:.6g} s under these limits",
                      limits, t0, moment, objective, model=model, friction=bool(friction))
    problem = Problem(hand, model, friction, moment, N, s_from, s_to, sigma, limits, jerk_max,
                      end_speed(hand, s_to, end_arm_speed), base.duration, duration)
    guess = None
    if model == "multibody":
        # warm start from the equivalent model's move of the same objective
        eq = Problem(hand, "equivalent", friction, moment, N, s_from, s_to, sigma, limits, jerk_max, problem.v_end,
                     base.duration, duration)
        sol, _ = eq.solve_objective(objective, w, base)
        guess = sol
    sol, stats = problem.solve_objective(objective, w, base, guess)
    move = problem.move(objective, sol, stats, w, base, t0)
    return with_violations(move)


class Problem:
    """One time-domain problem: the data of the move and the cached solver for its structure."""

    def __init__(self, hand, model, friction, moment, N, s_from, s_to, sigma, limits, jerk_max, v_end, t_min,
                 duration):
        self.hand, self.model, self.friction, self.moment = hand, model, bool(friction), moment
        self.N, self.s_from, self.s_to, self.sigma = N, s_from, s_to, sigma
        self.limits, self.jerk_max, self.v_end = limits, jerk_max, min(v_end, abs(s_to - s_from) * 1e6)
        self.t_min, self.duration = t_min, duration
        self.frac = np.diff(cosine_nodes(N))

    # ---- parameters ---------------------------------------------------------------------
    def _model_params(self):
        h = self.hand
        if self.model == "multibody":
            from ..functions import multibody_function
            from ..model import parameter_vector

            mb, names = multibody_function(h.loop)
            pm = parameter_vector(h, names)
            if not self.friction:
                for k in ("mu_static", "mu_dynamic"):
                    pm[names.index(k)] = 0.0
            return pm
        from ..functions import loop_functions
        from ..model import parameter_vector

        fns = loop_functions(h.loop)
        return np.concatenate([parameter_vector(h, fns.params), [h.claws * h.J1, h.m_rod, h.claws]])

    def _moment_params(self):
        if isinstance(self.moment, tuple):
            grid = np.linspace(self.hand.stroke[0], self.hand.stroke[1], MOMENT_GRID)
            return moment_values(self.hand, self.moment, grid)
        return np.array([self.moment])

    def params(self, weights, scales, duration, energy_cap):
        lim = self.limits
        amax = lim.accel_max if lim.accel_max is not None else _INF
        jmax = self.jerk_max if self.jerk_max is not None else _INF
        vals = {
            "model": self._model_params(), "moment": self._moment_params(),
            "stroke": np.array(self.hand.stroke, dtype=float),
            "ends": np.array([self.s_from, self.s_to, self.v_end]),
            "limits": np.array([lim.force_min, lim.force_max, lim.speed_min, lim.speed_max, amax, jmax]),
            "frac": self.frac, "duration": np.array([duration if duration is not None else 0.0]),
            "tbounds": np.array([0.2 * self.t_min, 50.0 * self.t_min]),
            "weights": np.array([weights["time"], weights["energy"], weights["jerk"]]),
            "scales": np.array(scales), "ecap": np.array([energy_cap]),
        }
        return vals

    # ---- solving ------------------------------------------------------------------------
    def solve_objective(self, objective, w, base, guess=None):
        """Solve for ``objective`` with weights ``w``; (solution dict, stats). The energy objective
        is lexicographic: least energy, then least jerk within ENERGY_SLACK of it."""
        free_time = w["time"] > 0
        t_ref = base.duration if free_time else self.duration
        e_ref = max(1e-9, float(np.sum(np.abs(base.force * base.sdot)[:-1] * np.diff(base.t))))
        scales = (t_ref, e_ref, max(1e-300, jerk_scale(self.s_from, self.s_to, t_ref)))
        with_energy = w["energy"] > 0
        solver = _solver(self.hand, self.model, self.N, free_time, with_energy, isinstance(self.moment, tuple))
        x0 = guess if guess is not None else self.initial_guess(1.2 * base.duration if free_time else self.duration)
        p = self.params(w, scales, self.duration, _INF)
        sol, stats = _call(solver, x0, p)
        if objective == "energy":
            cap = float(np.asarray(sol["energy"]).ravel()[0]) * (1.0 + ENERGY_SLACK)
            p2 = self.params({"time": 0.0, "energy": 0.0, "jerk": 1.0}, scales, self.duration, cap)
            sol2, stats2 = _call(solver, sol, p2)
            if stats2["success"]:
                sol, stats = sol2, stats2
        return sol, stats

    def initial_guess(self, T):
        N = self.N
        tg = T * cosine_nodes(N)
        D = self.s_to - self.s_from
        w_ = math.pi / T
        s = self.s_from + D * (1 - np.cos(w_ * tg)) / 2
        v = D * w_ * np.sin(w_ * tg) / 2
        a = D * w_**2 * np.cos(w_ * tg) / 2
        J = np.diff(a) / np.diff(tg)
        return {"X": np.vstack([s, v, a]), "J": J, "T": T, "e": np.ones(3 * N + 1) * 1e-3}

    def move(self, objective, sol, stats, w, base, t0) -> OptimalMove:
        status, message = ("optimal", "solved") if stats["success"] else \
            ("failed", f"IPOPT: {stats.get('return_status', '?')}")
        X = np.asarray(sol["X"])
        J = np.asarray(sol["J"]).ravel()
        T = float(sol["T"]) if w["time"] > 0 else float(self.duration)
        t = T * cosine_nodes(self.N)
        F = np.asarray(sol["F"]).ravel()
        move = OptimalMove(self.hand.name, objective, status, message, T, math.nan, t, X[0], X[1], X[2], F,
                           _time.perf_counter() - t0, self.limits, {}, self.hand, self.moment, self.model,
                           self.friction, J, jerk_max=self.jerk_max)
        terms = {"time": T, "jerk": float(np.sum(J**2 * np.diff(t)))}
        if objective in ("energy", "mix"):
            terms["energy"] = move_energy(move, ENERGY_REFINE)
        if objective == "mix":
            t_ref = base.duration
            e_ref = max(1e-9, float(np.sum(np.abs(base.force * base.sdot)[:-1] * np.diff(base.t))))
            j_ref = max(1e-300, jerk_scale(self.s_from, self.s_to, t_ref))
            value = w["time"] * T / t_ref + w["energy"] * terms.get("energy", 0.0) / e_ref + w["jerk"] * terms["jerk"] / j_ref
        else:
            value = terms[objective]
        return OptimalMove(**{**move.__dict__, "objective_value": float(value), "solve_time": _time.perf_counter() - t0})


def move_energy(move: OptimalMove, refine: int = ENERGY_REFINE) -> float:
    """The hydraulic energy (J) of ``move``: the integral of F*sdot where positive, by the trapezoid
    on the simulator's samples ``refine`` per interval."""
    c = move.simulate(refine).columns()
    p = np.maximum(c["force"] * c["sdot"], 0.0)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(c["t"])))


def _call(solver: ca.Function, x0: dict, p: dict):
    X0 = np.asarray(x0["X"], dtype=float)
    n_e = solver.size_in("e0")[0]
    e0 = np.asarray(x0.get("e", np.zeros(0)), dtype=float).ravel()
    if e0.size != n_e:
        e0 = np.full(n_e, 1e-3)
    T0 = x0.get("T")
    args = {"X0": X0, "J0": np.asarray(x0["J"], dtype=float).ravel(), "T0": float(T0) if T0 is not None else 1.0,
            "e0": e0}
    args.update(p)
    args = {k: v for k, v in args.items() if k in solver.name_in()}
    res = solver(**args)
    stats = dict(solver.stats())
    stats["success"] = bool(stats.get("success", False))
    out = {k: np.asarray(v) for k, v in res.items()}
    out["T"] = float(np.asarray(res["T"]).ravel()[0])
    return out, stats


_SOLVERS: dict = {}


def _solver(hand, model: str, N: int, free_time: bool, with_energy: bool, moment_table: bool) -> ca.Function:
    """The time-domain NLP of this structure as a reusable CasADi Function (built once)."""
    key = (hand.loop.name, hand.loop.digest, model, N, free_time, with_energy, moment_table)
    if key in _SOLVERS:
        return _SOLVERS[key]
    if model == "multibody":
        from ..functions import multibody_function

        mb, names = multibody_function(hand.loop)
        n_model = len(names)
    else:
        from ..functions import loop_functions

        fns = loop_functions(hand.loop)
        ratio = fns.role("ratio")
        n_model = len(fns.params) + 3
    opti = ca.Opti()
    X = opti.variable(3, N + 1)  # s, sdot, sddot at the nodes
    J = opti.variable(N)
    P = {k: opti.parameter(n) for k, n in (
        ("model", n_model), ("moment", MOMENT_GRID if moment_table else 1), ("stroke", 2), ("ends", 3),
        ("limits", 6), ("frac", N), ("duration", 1), ("tbounds", 2), ("weights", 3), ("scales", 3), ("ecap", 1))}
    T = opti.variable() if free_time else P["duration"]
    fmin, fmax, vmin, vmax, amax, jmax = (P["limits"][i] for i in range(6))
    h = T * P["frac"]
    for k in range(N):
        sk, vk, ak, hk = X[0, k], X[1, k], X[2, k], h[k]
        opti.subject_to(X[0, k + 1] == sk + vk * hk + ak * hk**2 / 2 + J[k] * hk**3 / 6)
        opti.subject_to(X[1, k + 1] == vk + ak * hk + J[k] * hk**2 / 2)
        opti.subject_to(X[2, k + 1] == ak + J[k] * hk)
    s_from, s_to, v_end = P["ends"][0], P["ends"][1], P["ends"][2]
    opti.subject_to(X[0, 0] == s_from)
    opti.subject_to(X[1, 0] == 0)
    opti.subject_to(X[2, 0] == 0)
    opti.subject_to(X[0, N] == s_to)
    opti.subject_to(opti.bounded(-v_end, X[1, N], v_end))
    opti.subject_to(X[2, N] == 0)
    opti.subject_to(opti.bounded(P["stroke"][0], X[0, :], P["stroke"][1]))
    opti.subject_to(opti.bounded(vmin, X[1, :], vmax))
    opti.subject_to(opti.bounded(-amax, X[2, :], amax))
    opti.subject_to(opti.bounded(-jmax, J, jmax))
    # the two Gauss-Lobatto points of every interval
    hT = h.T
    inner = []
    for tau in LOBATTO:
        d = tau * hT
        inner.append((X[0, :-1] + X[1, :-1] * d + X[2, :-1] * d**2 / 2 + J.T * d**3 / 6,
                      X[1, :-1] + X[2, :-1] * d + J.T * d**2 / 2,
                      X[2, :-1] + J.T * d))
    if moment_table:
        table = ca.interpolant("moment", "linear", [np.linspace(0.0, 1.0, MOMENT_GRID)], 1, {})

    def moment_at(sv):
        if not moment_table:
            return P["moment"][0]
        u = (sv - P["stroke"][0]) / (P["stroke"][1] - P["stroke"][0])
        return ca.horzcat(*[table(u[i], P["moment"]) for i in range(sv.numel())])

    def force_at(sv, vv, av):
        Mv = moment_at(sv)
        if model == "multibody":
            return mb(s=sv, sdot=vv, sddot=av, moment=Mv, params=P["model"])["force_multibody"]
        r = ratio(s=sv, params=P["model"][: n_model - 3])
        g, g1 = r["dphi1_ds"], r["d2phi1_ds2"]
        K, m_rod, claws = P["model"][n_model - 3], P["model"][n_model - 2], P["model"][n_model - 1]
        return (K * g**2 + m_rod) * av + K * g * g1 * vv**2 + claws * Mv * g

    F = force_at(X[0, :], X[1, :], X[2, :])
    opti.subject_to(opti.bounded(fmin, F, fmax))
    F_in = []
    for sv, vv, av in inner:
        opti.subject_to(opti.bounded(vmin, vv, vmax))
        f = force_at(sv, vv, av)
        F_in.append(f)
        opti.subject_to(opti.bounded(fmin, f, fmax))
    jerk_cost = ca.dot(J**2, h)
    wt, we, wj = P["weights"][0], P["weights"][1], P["weights"][2]
    t_ref, e_ref, j_ref = P["scales"][0], P["scales"][1], P["scales"][2]
    obj = wt * T / t_ref + wj * jerk_cost / j_ref
    e = opti.variable(3 * N + 1 if with_energy else 1)
    energy = ca.MX(0)
    if with_energy:
        # epigraph of the positive power at the nodes (e[0..N]) and the interior points
        pw_nodes = F * X[1, :]
        pw_in = [f * vv for f, (_, vv, _) in zip(F_in, inner)]
        en, e1, e2 = e[: N + 1], e[N + 1: 2 * N + 1], e[2 * N + 1:]
        opti.subject_to(en >= 0)
        opti.subject_to(e1 >= 0)
        opti.subject_to(e2 >= 0)
        opti.subject_to(en - pw_nodes.T >= 0)
        opti.subject_to(e1 - pw_in[0].T >= 0)
        opti.subject_to(e2 - pw_in[1].T >= 0)
        w0, w1, w2, w3 = LOBATTO_WEIGHTS
        energy = ca.dot(h, w0 * en[:-1] + w1 * e1 + w2 * e2 + w3 * en[1:])
        obj = obj + we * energy / e_ref
        opti.subject_to(energy <= P["ecap"])
    else:
        opti.subject_to(e == 0)  # a placeholder: one variable, so that every structure has the same inputs
    if free_time:
        opti.subject_to(opti.bounded(P["tbounds"][0], T, P["tbounds"][1]))
    opti.minimize(obj)
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False},
                {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 3000})
    names = ["model", "moment", "stroke", "ends", "limits", "frac", "duration", "tbounds", "weights", "scales", "ecap"]
    T_out = T if free_time else P["duration"]
    ins = [X, J, e] + ([T] if free_time else []) + [P[k] for k in names]
    in_names = ["X0", "J0", "e0"] + (["T0"] if free_time else []) + names
    f = opti.to_function(f"time_domain_{model}_{N}", ins, [X, J, e, T_out, F, energy], in_names,
                         ["X", "J", "e", "T", "F", "energy"])
    _SOLVERS[key] = f
    return f
