"""The minimum-time move posed over the stroke, solved by IPOPT (the cross-check of the planner).

The move is monotone, so it is posed over the stroke instead of over time: with w = |sdot| and
x = w**2 as the unknown function of the distance travelled xi, the equivalent model's force is
linear in x and dx/dxi (see :mod:`.move`),

    F = sigma * m_eq(s) * x'/2 + c(s) * x + d(s),   s = s0 + sigma * xi,

and the time is T = integral dxi / sqrt(x). On N intervals (nodes clustered toward both ends,
where the speed changes fastest) with x linear in xi (constant acceleration in each interval) the
time of an interval is exactly 2*dxi / (sqrt(x_i) + sqrt(x_i+1)): convex in x, under linear
constraints (the force at both ends and the middle of every interval), so IPOPT (through CasADi's
Opti) finds the global optimum. It is solved in b = sqrt(x) (b >= 0), which keeps the objective
smooth at the rest ends, warm-started from a trapezoidal profile; the problem is built once per
number of intervals as a CasADi Function with the model's coefficients as parameters
(``expand=True``) and reused, so repeated solves (a sequence, a sweep) pay only the solve.

The compiled planner (:mod:`.planner`) solves the same discretization by reachability, exactly
and in microseconds; this formulation also takes a moment table against phi1 and is the
fallback where no C compiler is available.
"""

from __future__ import annotations

import math
import time as _time

import casadi as ca
import numpy as np

from .checks import with_violations
from .limits import Limits
from .move import coefficients, cosine_nodes, end_speed
from .reference import accel_bounds
from .result import OptimalMove, failed, solver_failure


def minimum_time_ipopt(hand, s_from: float, s_to: float, sigma: float, limits: Limits, moment, intervals: int,
                       end_arm_speed: float | None, notes=()) -> OptimalMove:
    """The minimum-time move over the stroke by IPOPT (arguments checked by the caller)."""
    D = abs(s_to - s_from)
    N = intervals
    xi = D * cosine_nodes(N)
    dxi = np.diff(xi)
    mid = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    m, c, d = (np.asarray(v) for v in coefficients(hand, mid, moment))
    cap = (limits.speed_max if sigma > 0 else -limits.speed_min) ** 2
    t0 = _time.perf_counter()
    mn, cn, dn = (np.asarray(v) for v in coefficients(hand, s_from + sigma * xi, moment))
    infeasible = check_feasible(limits, sigma, mn, cn, dn, s_from + sigma * xi)
    if infeasible:
        return failed(hand, "infeasible", infeasible, limits, t0, moment, notes=tuple(notes))
    v_end = min(end_speed(hand, s_to, end_arm_speed), math.sqrt(cap))
    # warm start: a trapezoid at half the speed limit and a modest acceleration
    vcap = math.sqrt(cap)
    a0 = min(limits.accel_max or math.inf, 0.25 * min(limits.force_max, -limits.force_min) / float(np.max(m)))
    vpk = min(0.5 * vcap, math.sqrt(a0 * D))
    guess = np.minimum(vpk, np.sqrt(2 * a0 * np.minimum(xi, D - xi)))
    guess[1:-1] = np.maximum(guess[1:-1], 1e-3 * vpk)
    amax = limits.accel_max if limits.accel_max is not None else math.inf
    solver = _minimum_time_solver(N)
    bv = np.asarray(solver(guess, dxi, m, c, d, mn, cn, dn, sigma, limits.force_min, limits.force_max,
                           min(amax, 1e300), vcap, v_end)).ravel()
    ok = solver.stats().get("success", False)
    status, message = ("optimal", "solved") if ok else ("failed", solver_failure(solver.stats().get("return_status", "?")))
    solve_time = _time.perf_counter() - t0
    move = stroke_move(hand, "time", status, message, xi, bv, s_from, sigma, mn, cn, dn, solve_time, limits, moment,
                       "ipopt", notes)
    return with_violations(move)


def stroke_move(hand, objective, status, message, xi, b, s_from, sigma, mn, cn, dn, solve_time, limits, moment,
                method, notes=(), objective_value=None, **extra) -> OptimalMove:
    """An :class:`OptimalMove` from the speed b >= 0 at the nodes xi of a solution over the stroke
    (constant acceleration per interval); mn, cn, dn: the model's coefficients at the nodes."""
    xv = b**2
    dxi = np.diff(xi)
    with np.errstate(divide="ignore"):
        dts = 2 * dxi / (b[1:] + b[:-1])
    t = np.concatenate([[0.0], np.cumsum(dts)])
    acc = (xv[1:] - xv[:-1]) / (2 * dxi)  # along the move, per interval
    acc_nodes = np.concatenate([acc, [acc[-1]]])  # node k: the interval after it (the last: before)
    force = sigma * mn * acc_nodes + cn * xv + dn
    return OptimalMove(hand.name, objective, status, message, float(t[-1]),
                       float(t[-1]) if objective_value is None else objective_value, t, s_from + sigma * xi,
                       sigma * b, sigma * acc_nodes, force, solve_time, limits, {}, hand, moment, method=method,
                       notes=tuple(notes), **extra)


_SOLVERS: dict = {}


def _minimum_time_solver(N: int) -> ca.Function:
    """The minimum-time NLP over N intervals as one reusable CasADi Function (built once per N).

    Inputs: b0 (warm start), dxi, the model's coefficients m, c, d at the midpoints and mn, cn, dn
    at the nodes, sigma, force_min, force_max, accel_max, the speed limit and the end speed;
    output: the speed b at the nodes.
    """
    if N in _SOLVERS:
        return _SOLVERS[N]
    opti = ca.Opti()
    b = opti.variable(N + 1)  # b = speed along the move = sqrt(x)
    P = {k: opti.parameter(n) for k, n in (("dxi", N), ("m", N), ("c", N), ("d", N), ("mn", N + 1),
                                             ("cn", N + 1), ("dn", N + 1), ("sigma", 1), ("fmin", 1),
                                             ("fmax", 1), ("amax", 1), ("vcap", 1), ("vend", 1))}
    x = b**2
    opti.subject_to(b[0] == 0)
    opti.subject_to(opti.bounded(0, b[N], P["vend"]))
    opti.subject_to(opti.bounded(0, b, P["vcap"]))
    acc = (x[1:] - x[:-1]) / (2 * P["dxi"])  # along the move
    xm = 0.5 * (x[1:] + x[:-1])
    force = P["sigma"] * P["m"] * acc + P["c"] * xm + P["d"]
    opti.subject_to(opti.bounded(P["fmin"], force, P["fmax"]))
    # the force also at both ends of each interval (the acceleration is constant inside it)
    for sl in (slice(0, N), slice(1, N + 1)):
        f_end = P["sigma"] * P["mn"][sl] * acc + P["cn"][sl] * x[sl] + P["dn"][sl]
        opti.subject_to(opti.bounded(P["fmin"], f_end, P["fmax"]))
    opti.subject_to(opti.bounded(-P["amax"], acc, P["amax"]))
    opti.minimize(ca.sum1(2 * P["dxi"] / (b[1:] + b[:-1] + 1e-300)))
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False},
                {"print_level": 0, "sb": "yes", "tol": 1e-12, "max_iter": 3000})
    order = ("dxi", "m", "c", "d", "mn", "cn", "dn", "sigma", "fmin", "fmax", "amax", "vcap", "vend")
    f = opti.to_function(f"minimum_time_{N}", [b] + [P[k] for k in order], [b], ["b0", *order], ["b"])
    _SOLVERS[N] = f
    return f


def check_feasible(limits, sigma, m, c, d, s) -> str:
    """Where even the limits' extreme force cannot start (or stop) the move at rest: a one-line
    reason, or "" (m, c, d: the model's coefficients at the piston coordinates s)."""
    up0, down0 = accel_bounds(limits, sigma, m, c, d, 0.0)
    if np.any(up0 <= 0):
        k = int(np.argmax(up0 <= 0))
        which = "force_max" if sigma > 0 else "force_min"
        return (f"{which} = {getattr(limits, which):g} N cannot overcome the moment at s = {s[k]:.6g} m "
                f"(it would need {abs(d[k]):.4g} N there)")
    if np.any(down0 >= 0):
        k = int(np.argmax(down0 >= 0))
        which = "force_min" if sigma > 0 else "force_max"
        return (f"{which} = {getattr(limits, which):g} N cannot stop the rod against the moment at s = {s[k]:.6g} m "
                f"(it would need {abs(d[k]):.4g} N there)")
    return ""
