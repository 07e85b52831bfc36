"""The least-energy move of a given duration, posed over the stroke (equivalent model, no jerk limit).

As for the minimum time (:mod:`.stroke`), the move is monotone and posed over the distance
travelled xi; the unknown is x = sdot**2 at the nodes, linear in xi in each interval (constant
acceleration u = dx/dxi / 2), so that the time of an interval is 2*h/(sqrt(x_k) + sqrt(x_k+1)) and
the force F = sigma*m*u + c*x + d is linear in x (m, c, d: the model's coefficients at the point;
for the equivalent model m_eq(s), c(s), d(s) of :mod:`.move`). The hydraulic energy is the
integral of F*ds where it is positive (a cylinder gives nothing back to the supply when the load
drives it): on every interval, Simpson's rule over epigraph variables e >= max(0, sigma*F) at both
ends and the middle. Every constraint is linear in x but the duration's (sum of the intervals'
times <= T), which is convex (1/(sqrt(a) + sqrt(b)) is convex), and the energy is linear in the
epigraph variables: the problem is convex, and IPOPT finds its global optimum in a few tens of
iterations. The start is at rest (x_0 = 0 is no unknown); the end speed b_N is the unknown at the
last node (x_N = b_N**2: the move may end at rest, where sqrt(x) has no derivative). The unknowns
are scaled to order one (x by the warm start's largest x, e by its mean force), the bounds of
single unknowns are IPOPT's variable bounds, and IPOPT does not relax them (the speeds stay >= 0).

Its optimum is flat (once the rod coasts, how it coasts costs nothing), so a second solve, warm
-started from the first (energy E1) and its multipliers, minimizes E/E1 + ENERGY_SLACK * R/R1, R
the sum of the squared changes of acceleration from interval to interval (R1 its value at the first
solution): the first solution being available to it, its energy is at most E1 * (1 + ENERGY_SLACK).
The result's energy is the returned move's, integrated by the simulator on a grid 40 times finer.
Where the load drives the move, the least energy may take less than the duration (the duration
constraint is an upper bound): the move then ends early and holds still (:func:`held_to`).

Both problems are one CasADi Function per interval count (:func:`solver`), the coefficients of the
force at the start, the middle and the end of every interval parameters, and so are bounds on x
at every node (the speed limit, or a trust region): the multibody model's least energy
(:mod:`.multibody`) solves the same problem about its linearized force.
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
    sn = s_from + sigma * xi
    sm = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    mn, cn, dn = (np.asarray(v) for v in coefficients(hand, sn, moment))
    mm, cm, dm = (np.asarray(v) for v in coefficients(hand, sm, moment))
    infeasible = check_feasible(limits, sigma, mn, cn, dn, sn)
    if infeasible:
        return failed(hand, "infeasible", infeasible, limits, t0, moment, "energy")
    vcap = limits.speed_max if sigma > 0 else -limits.speed_min
    v_end = min(end_speed(hand, s_to, end_arm_speed), vcap)
    coef = np.vstack([mn[:-1], cn[:-1], dn[:-1], mm, cm, dm, mn[1:], cn[1:], dn[1:]])
    x0 = slowed_warm_start(base, s_from, xi, duration)
    x, ok, status = solve(xi, coef, sigma, limits, vcap, v_end, duration, x0)
    msg = "solved" if ok else solver_failure(status)
    b = np.sqrt(np.clip(x, 0.0, vcap**2))
    move = stroke_move(hand, "energy", "optimal" if ok else "failed", msg, xi, b, s_from, sigma, mn, cn, dn,
                       _time.perf_counter() - t0, limits, moment, "ipopt")
    if not ok or not np.all(np.isfinite(move.t)):
        return failed(hand, "failed", msg if not ok else "the solution stalls (a zero speed inside the move); try other --intervals or a longer --duration",
                      limits, t0, moment, "energy")
    move = held_to(move, duration)
    move = OptimalMove(**{**move.__dict__, "objective_value": move_energy(move, ENERGY_REFINE),
                          "solve_time": _time.perf_counter() - t0})
    return with_violations(move)


#: A least-energy move shorter than the duration by less than this fraction ends at the duration
#: (the duration constraint holds to the solver's tolerance); one shorter by more ends early.
DURATION_ROUNDING = 1e-4
#: The note of a least-energy move that needs less than the duration given.
EARLY_NOTE = ("the least energy needs only {early:.6g} s of the {duration:g} s given (the load drives the move): "
              "the move ends there and holds still")


def held_to(move: OptimalMove, duration: float) -> OptimalMove:
    """``move`` with its last node at ``duration`` where it ends there to rounding (1e-9; :func:`solve`
    scales a move within :data:`DURATION_ROUNDING` of it), else as it is, ending early with
    :data:`EARLY_NOTE` (holding still costs no hydraulic energy)."""
    t = move.t.copy()
    if t[-1] >= duration * (1 - 1e-9):
        t[-1] = duration
        return OptimalMove(**{**move.__dict__, "t": t, "duration": float(duration)})
    note = EARLY_NOTE.format(early=float(t[-1]), duration=duration)
    return OptimalMove(**{**move.__dict__, "duration": float(t[-1]), "notes": tuple(move.notes) + (note,)})


def slowed_warm_start(base: OptimalMove, s_from: float, xi: np.ndarray, duration: float) -> np.ndarray:
    """x = sdot**2 at the distances ``xi`` of the minimum-time move ``base`` slowed down to ``duration``
    (x is linear in the distance inside each of its intervals)."""
    x = np.interp(xi, np.abs(base.s - s_from), base.sdot**2) * (base.duration / duration) ** 2
    return x


def forces(coef: np.ndarray, x: np.ndarray, dxi: np.ndarray, sigma: float) -> np.ndarray:
    """The force (N) at the start, the middle and the end of every interval (rows), for x at the nodes."""
    u = (x[1:] - x[:-1]) / (2 * dxi)
    pts = (x[:-1], 0.5 * (x[1:] + x[:-1]), x[1:])
    return np.vstack([sigma * coef[3 * i] * u + coef[3 * i + 1] * xp + coef[3 * i + 2] for i, xp in enumerate(pts)])


def energy_of(coef, x, dxi, sigma) -> float:
    """The problem's energy (J) of x: Simpson's rule on the positive part of sigma*F."""
    e = np.maximum(sigma * forces(coef, x, dxi, sigma), 0.0)
    return float(np.dot(dxi, e[0] + 4 * e[1] + e[2]) / 6)


def solve(xi, coef, sigma, limits: Limits, vcap, v_end, duration, x0, x_lo=None, x_hi=None, slack=None):
    """The least energy over the nodes ``xi`` for the force coefficients ``coef`` (rows m, c, d at the
    starts, the middles and the ends of the intervals), from x0, with the speed limit vcap, the end
    speed v_end and bounds x_lo, x_hi on x at every node; then the tie-breaker (``slack``: its weight,
    default ENERGY_SLACK). Returns (x at the nodes, converged, IPOPT's return status)."""
    N = len(xi) - 1
    dxi = np.diff(xi)
    slack = ENERGY_SLACK if slack is None else slack
    x_lo = np.zeros(N + 1) if x_lo is None else np.maximum(np.asarray(x_lo, dtype=float), 0.0)
    x_hi = np.full(N + 1, vcap**2) if x_hi is None else np.minimum(np.asarray(x_hi, dtype=float), vcap**2)
    x_hi[-1] = min(x_hi[-1], v_end**2)
    x0 = np.clip(np.asarray(x0, dtype=float), x_lo, x_hi)
    x0[0] = 0.0
    # strictly inside the bounds, where the problem is smooth
    inner = x0[1:-1]
    lo, hi = x_lo[1:-1], x_hi[1:-1]
    x0[1:-1] = np.clip(inner, lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo))
    xs = max(float(np.max(x0)), 1e-12 * vcap**2, 1e-300)
    f0 = forces(coef, x0, dxi, sigma)
    p0 = np.maximum(sigma * f0, 0.0)
    e_start = float(np.dot(dxi, p0[0] + 4 * p0[1] + p0[2]) / 6)
    D = float(xi[-1] - xi[0])
    fs = max(e_start / D, 1e-6 * max(limits.force_max, -limits.force_min))
    amax = limits.accel_max if limits.accel_max is not None else 1e30
    fl = max(limits.force_max, -limits.force_min)
    common = dict(dxi=dxi, coef=coef, xlo=x_lo, xhi=x_hi, sigma=sigma, fmin=limits.force_min, fmax=limits.force_max,
                  amax=amax, duration=duration, xs=xs, fs=fs, fl=fl)
    cold = solver(N, accel_limited=limits.accel_max is not None)
    # the energy's scale: the start's, or (a start that costs nothing, the load driving the move) the
    # epigraph's scale over the distance, never 0
    res = cold(x0=x0, e0=p0 + 1e-3 * fs, lam0=0.0, weights=[1.0, 0.0], scales=[max(e_start, fs * D), 1.0], **common)
    st = cold.stats()
    ok = bool(st.get("success", False))
    status = st.get("return_status", "?")
    x = np.asarray(res["x"]).ravel()
    e1, r1 = float(res["energy"]), float(res["roughness"])
    if ok and e1 > 0 and r1 > 0 and slack > 0:
        warm = solver(N, warm=True, accel_limited=limits.accel_max is not None)
        res2 = warm(x0=x, e0=res["e"], lam0=res["lam"], weights=[1.0, slack], scales=[e1, r1], **common)
        if warm.stats().get("success", False):
            x = np.asarray(res2["x"]).ravel()
    x = np.clip(x, 0.0, vcap**2)
    x[0] = 0.0
    # the duration constraint holds to the solver's tolerance: scale the speeds (by 1e-6 or so) so
    # that the move takes exactly the duration (a move shorter by more than DURATION_ROUNDING needs
    # less time: it keeps its own)
    b = np.sqrt(x)
    with np.errstate(divide="ignore"):
        total = float(np.sum(2 * dxi / (b[1:] + b[:-1])))
    if ok and math.isfinite(total) and total > duration * (1 - DURATION_ROUNDING):
        x = x * (total / duration) ** 2
    return x, ok, status


_SOLVERS: dict = {}


def solver(N: int, warm: bool = False, accel_limited: bool = True) -> ca.Function:
    """The least-energy problem over N intervals (built once per N; ``warm``: the variant that
    starts from a solution and its multipliers, e0 and lam0). Inputs: x0 (x at the nodes, the start),
    e0 (the epigraph's start, 3 x N), lam0, and the parameters: dxi, coef (the force's m, c, d at the
    starts, the middles and the ends of the intervals, 9 x N), xlo, xhi (bounds on x at the nodes),
    sigma, fmin, fmax, amax (unused unless ``accel_limited``), duration, weights and scales of the
    energy and roughness terms, and the scales xs of x, fs of the epigraph and fl of the force
    limits. Outputs: x, e, lam, energy (J), roughness."""
    key = (N, warm, accel_limited)
    if key in _SOLVERS:
        return _SOLVERS[key]
    opti = ca.Opti()
    P = {k: opti.parameter(*(n if isinstance(n, tuple) else (n,))) for k, n in (
        ("dxi", N), ("coef", (9, N)), ("xlo", N + 1), ("xhi", N + 1), ("sigma", 1), ("fmin", 1), ("fmax", 1),
        ("amax", 1), ("duration", 1), ("weights", 2), ("scales", 2), ("xs", 1), ("fs", 1), ("fl", 1))}
    xs, fs, fl, sg, C, h = P["xs"], P["fs"], P["fl"], P["sigma"], P["coef"], P["dxi"]
    X = opti.variable(N - 1)  # x / xs at the inner nodes
    W = opti.variable()  # the end speed / sqrt(xs)
    E = opti.variable(3, N)  # positive sigma*F / fs at the start, the middle and the end of every interval
    opti.subject_to(opti.bounded(P["xlo"][1:N] / xs, X, P["xhi"][1:N] / xs))
    opti.subject_to(opti.bounded(ca.sqrt(P["xlo"][N] / xs), W, ca.sqrt(P["xhi"][N] / xs)))
    x = xs * ca.vertcat(0, X, W**2)
    u = (x[1:] - x[:-1]) / (2 * h)  # acceleration along the move, per interval
    pts = (x[:-1], 0.5 * (x[1:] + x[:-1]), x[1:])
    for i, xp in enumerate(pts):
        f = sg * C[3 * i, :].T * u + C[3 * i + 1, :].T * xp + C[3 * i + 2, :].T
        opti.subject_to(opti.bounded(P["fmin"] / fl, f / fl, P["fmax"] / fl))
        opti.subject_to(E[i, :].T >= 0)
        opti.subject_to(E[i, :].T - sg * f / fs >= 0)
    if accel_limited:
        opti.subject_to(opti.bounded(-P["amax"], u, P["amax"]))
    # the time of every interval: the first starts at rest, the last ends at the speed W
    sq = ca.sqrt(xs) * ca.vertcat(0, ca.sqrt(X), W)
    opti.subject_to(ca.sum1(2 * h / (sq[1:] + sq[:-1])) / P["duration"] <= 1)
    e = fs * E
    energy = ca.dot(h, (e[0, :] + 4 * e[1, :] + e[2, :]).T) / 6
    roughness = ca.sumsqr(u[1:] - u[:-1])
    opti.minimize(P["weights"][0] * energy / P["scales"][0] + P["weights"][1] * roughness / P["scales"][1])
    # about 20 iterations a solve: the iteration limit bounds the time of one that does not converge
    ipopt = {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 500, "bound_relax_factor": 0.0}
    if warm:
        ipopt.update({"warm_start_init_point": "yes", "mu_init": 1e-7, "warm_start_bound_push": 1e-9,
                      "warm_start_mult_bound_push": 1e-9, "warm_start_slack_bound_push": 1e-9})
    else:
        # the first solve only sets E1 (the tie-breaker's start and bound): a looser tolerance, from
        # a start that already meets the epigraph
        ipopt.update({"tol": 1e-6, "mu_init": 1e-3})
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False, "detect_simple_bounds": True},
                ipopt)
    order = [k for k in P]
    # the inputs: x0 is mapped onto the unknowns (X, W) and e0 onto E
    f = opti.to_function(f"least_energy_{N}{'_warm' if warm else ''}",
                         [X, W, E, opti.lam_g] + [P[k] for k in order], [x, e, opti.lam_g, energy, roughness],
                         ["X0", "W0", "E0", "lam0", *order], ["x", "e", "lam", "energy", "roughness"])
    g = _Wrapped(f, N)
    _SOLVERS[key] = g
    return g


class _Wrapped:
    """The CasADi Function of :func:`solver` called with x0 and e0 in physical units."""

    def __init__(self, f: ca.Function, N: int):
        self.f, self.N = f, N

    def __call__(self, x0, e0, lam0, **p):
        xs, fs = float(p["xs"]), float(p["fs"])
        x0 = np.asarray(x0, dtype=float).ravel()
        E0 = np.broadcast_to(np.asarray(e0, dtype=float), (3, self.N)) / fs
        return self.f(X0=x0[1:-1] / xs, W0=math.sqrt(max(x0[-1], 0.0) / xs), E0=E0, lam0=lam0, **p)

    def stats(self):
        return self.f.stats()
