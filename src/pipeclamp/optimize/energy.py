"""The least-energy move of a given duration, posed over the stroke (equivalent model, no jerk limit).

As for the minimum time (:mod:`.stroke`), the unknown is the speed b = |sdot| at the nodes of the
distance travelled, x = b**2 linear in it in each interval (constant acceleration), the time of an
interval 2*h/(b_k + b_k+1), and the force F = sigma*m_eq*u + c*x + d linear in x and the
acceleration u. The hydraulic energy is the integral of F*ds where it is positive (a cylinder gives
nothing back to the supply when the load drives it): on every interval, Simpson's rule over
epigraph variables e >= max(0, sigma*F) at both ends and the middle. The duration constraint
(sum of the intervals' times <= T) is convex, the constraints linear in x, the energy convex: the
problem is convex, and IPOPT finds its global optimum.

Its optimum is flat (once the rod coasts, how it coasts costs nothing), so a second solve, warm
-started from the first (energy E1), minimizes E/E1 + ENERGY_SLACK * R/R1, R the sum of the squared
changes of acceleration from interval to interval (R1 its value at the first solution): the
first solution being available to it, its energy is at most E1 * (1 + ENERGY_SLACK). The result's
energy is the returned move's, integrated by the simulator on a grid 40 times finer.

Both problems are one CasADi Function per interval count, the model's coefficients parameters.
"""

from __future__ import annotations

import math
import time as _time

import casadi as ca
import numpy as np

from .checks import with_violations
from .limits import Limits
from .move import coefficients, cosine_nodes, end_speed
from .result import OptimalMove, failed, solver_failure
from .stroke import check_feasible, stroke_move
from .timedomain import ENERGY_REFINE, ENERGY_SLACK, move_energy  # noqa: F401 (ENERGY_SLACK re-exported)


def least_energy(hand, s_from: float, s_to: float, sigma: float, limits: Limits, moment, intervals: int,
                 duration: float, end_arm_speed: float | None, base: OptimalMove) -> OptimalMove:
    """The least-energy move of ``duration`` (s) over the stroke (arguments checked by the caller;
    ``base``: the minimum-time move, its warm start)."""
    t0 = _time.perf_counter()
    N = intervals
    D = abs(s_to - s_from)
    xi = D * cosine_nodes(N)
    dxi = np.diff(xi)
    sn = s_from + sigma * xi
    sm = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    mn, cn, dn = (np.asarray(v) for v in coefficients(hand, sn, moment))
    mm, cm, dm = (np.asarray(v) for v in coefficients(hand, sm, moment))
    infeasible = check_feasible(limits, sigma, mn, cn, dn, sn)
    if infeasible:
        return failed(hand, "infeasible", infeasible, limits, t0, moment, "energy")
    vcap = limits.speed_max if sigma > 0 else -limits.speed_min
    v_end = min(end_speed(hand, s_to, end_arm_speed), vcap)
    amax = limits.accel_max if limits.accel_max is not None else 1e30
    # warm start: the minimum-time move slowed down to the duration
    b_min = np.sqrt(np.interp(xi, np.abs(base.s - s_from), base.sdot**2))  # x = b^2 is linear in each interval
    b0 = b_min * (base.duration / duration)
    b0[1:-1] = np.maximum(b0[1:-1], 1e-6 * vcap)
    solver = _solver(N)
    common = dict(dxi=dxi, coef=np.vstack([mn[:-1], cn[:-1], dn[:-1], mm, cm, dm, mn[1:], cn[1:], dn[1:]]),
                  blo=np.zeros(N + 1), bhi=np.full(N + 1, vcap), sigma=sigma, fmin=limits.force_min,
                  fmax=limits.force_max, amax=amax, vend=v_end, duration=duration)
    e_ref = max(1e-12, float(np.sum(np.abs(base.force * base.sdot)[:-1] * np.diff(base.t))))
    res = solver(b0=b0, e0=0.0, lam0=0.0, weights=[1.0, 0.0], scales=[e_ref, 1.0], **common)
    ok = bool(solver.stats().get("success", False))
    status = solver.stats().get("return_status", "?")
    b = np.asarray(res["b"]).ravel()
    e1, r1 = float(res["energy"]), float(res["roughness"])
    if ok and e1 > 0 and r1 > 0:
        # the tie-breaker, warm-started from the first solution and its multipliers
        warm = _solver(N, warm=True)
        res2 = warm(b0=b, e0=res["e"], lam0=res["lam"], weights=[1.0, ENERGY_SLACK], scales=[e1, r1], **common)
        if warm.stats().get("success", False):
            b = np.asarray(res2["b"]).ravel()
    b = np.clip(b, 0.0, vcap)
    # the duration constraint holds to the solver's tolerance: scale the speeds (by 1e-8 or so) so
    # that the move takes exactly the duration
    with np.errstate(divide="ignore"):
        total = float(np.sum(2 * dxi / (b[1:] + b[:-1])))
    if ok and math.isfinite(total) and total > duration:
        b = b * (total / duration)
    msg = "solved" if ok else solver_failure(status)
    move = stroke_move(hand, "energy", "optimal" if ok else "failed", msg, xi, b, s_from, sigma, mn, cn, dn,
                       _time.perf_counter() - t0, limits, moment, "ipopt")
    if not ok or not np.all(np.isfinite(move.t)):
        return failed(hand, "failed", msg if not ok else "the solution stalls (a zero speed inside the move); try other --intervals or a longer --duration",
                      limits, t0, moment, "energy")
    t = move.t.copy()
    t[-1] = duration
    move = OptimalMove(**{**move.__dict__, "t": t, "duration": float(duration)})
    move = OptimalMove(**{**move.__dict__, "objective_value": move_energy(move, ENERGY_REFINE),
                          "solve_time": _time.perf_counter() - t0})
    return with_violations(move)


_SOLVERS: dict = {}


def _solver(N: int, warm: bool = False) -> ca.Function:
    """The least-energy problem over N intervals (built once per N; ``warm``: the variant that
    starts from a solution and its multipliers, e0 and lam0). The force at the start, the
    middle and the end of every interval is sigma*m*u + c*x + d with that point's coefficients (the
    rows of ``coef``: m, c, d at the starts, the middles, the ends), so that a linearized model (the
    multibody model's, :mod:`.multibody`) uses the same problem; ``blo``, ``bhi`` bound the speed at
    every node (the speed limit, or a trust region)."""
    if (N, warm) in _SOLVERS:
        return _SOLVERS[(N, warm)]
    opti = ca.Opti()
    b = opti.variable(N + 1)
    e = opti.variable(3, N)  # positive sigma*F at the start, the middle and the end of every interval
    P = {k: opti.parameter(*(n if isinstance(n, tuple) else (n,))) for k, n in (
        ("dxi", N), ("coef", (9, N)), ("blo", N + 1), ("bhi", N + 1), ("sigma", 1), ("fmin", 1), ("fmax", 1),
        ("amax", 1), ("vend", 1), ("duration", 1), ("weights", 2), ("scales", 2))}
    sg = P["sigma"]
    C = P["coef"]
    x = b**2
    u = (x[1:] - x[:-1]) / (2 * P["dxi"])  # acceleration along the move, per interval
    xa, xm, xb = x[:-1], 0.5 * (x[1:] + x[:-1]), x[1:]
    forces = [sg * C[3 * i, :].T * u + C[3 * i + 1, :].T * xp + C[3 * i + 2, :].T for i, xp in enumerate((xa, xm, xb))]
    for i, f in enumerate(forces):
        opti.subject_to(opti.bounded(P["fmin"], f, P["fmax"]))
        opti.subject_to(e[i, :].T >= 0)
        opti.subject_to(e[i, :].T - sg * f >= 0)
    opti.subject_to(b[0] == 0)
    opti.subject_to(opti.bounded(P["blo"], b, P["bhi"]))
    opti.subject_to(b[N] <= P["vend"])
    opti.subject_to(opti.bounded(-P["amax"], u, P["amax"]))
    opti.subject_to(ca.sum1(2 * P["dxi"] / (b[1:] + b[:-1] + 1e-300)) <= P["duration"])
    energy = ca.dot(P["dxi"], (e[0, :] + 4 * e[1, :] + e[2, :]).T) / 6
    roughness = ca.sumsqr(u[1:] - u[:-1])
    opti.minimize(P["weights"][0] * energy / P["scales"][0] + P["weights"][1] * roughness / P["scales"][1])
    ipopt = {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 3000}
    if warm:
        ipopt.update({"warm_start_init_point": "yes", "mu_init": 1e-7, "warm_start_bound_push": 1e-9,
                      "warm_start_mult_bound_push": 1e-9, "warm_start_slack_bound_push": 1e-9})
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False}, ipopt)
    order = [k for k in P]
    f = opti.to_function(f"least_energy_{N}{'_warm' if warm else ''}", [b, e, opti.lam_g] + [P[k] for k in order],
                         [b, e, opti.lam_g, energy, roughness], ["b0", "e0", "lam0", *order],
                         ["b", "e", "lam", "energy", "roughness"])
    _SOLVERS[(N, warm)] = f
    return f
