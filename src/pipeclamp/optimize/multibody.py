"""The multibody model's minimum-time move, posed over the stroke and solved by IPOPT.

As for the equivalent model (:mod:`.stroke`), the unknown is the speed b = |sdot| at the nodes
of the distance travelled, x = b**2 linear in it in each interval (constant acceleration), and
the time 2*h/(b_k + b_k+1) per interval; the force is the multibody model's (every link's mass
and inertia, joint friction solved with the reactions), required within the limits at both ends
and the middle of every interval. With friction the problem is not convex, so it is warm-started
from the equivalent model's optimum (the compiled planner's, on the same nodes).

Joint friction changes fastest where a joint's relative speed passes the stiction velocity (a
speed range the nodes of a move step over: at the start and at the end of the move, and wherever
a joint's relative rotation reverses). The result is checked there (:func:`.checks.with_violations`);
where a limit is violated between the nodes, :data:`EXTRA_NODES` nodes are moved to the worst
places and the problem is solved again, warm-started (at most :data:`REFINE_ROUNDS` times); if a
violation remains, the violated limit is tightened by it and the problem solved once more. A move
that still fails says why.
"""

from __future__ import annotations

import time as _time

import casadi as ca
import numpy as np

from .checks import VIOLATION_TOLERANCE, all_violations, stiction_samples, with_violations
from .limits import Limits, limits_with, resolve_limits
from .move import check_intervals, check_moment, cosine_nodes, end_speed, move_geometry, moment_values
from .result import OptimalMove, failed, solver_failure

#: Nodes placed, beyond the cosine-spaced ones, where the friction law changes fastest.
EXTRA_NODES = 16
#: Re-solves with the extra nodes moved to the worst violations.
REFINE_ROUNDS = 3
#: The least-energy move's warm start: the equivalent model's, under the force limits times this.
WARM_MARGIN = 0.8
#: The moment table is resampled against the normalized stroke on this many points.
MOMENT_GRID = 201


def multibody_minimum_time(hand, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                           intervals: int = 100, end_arm_speed: float | None = None, friction: bool = True,
                           **limit_overrides) -> OptimalMove:
    """The minimum-time rest-to-rest move of the multibody model (see the module docstring); the
    options as for :func:`pipeclamp.optimize.minimum_time`, and ``friction`` (default True)."""
    return multibody_move(hand, "time", s_from, s_to, limits, moment, intervals, end_arm_speed, friction, None,
                          **limit_overrides)


def multibody_move(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                   intervals: int = 100, end_arm_speed: float | None = None, friction: bool = True,
                   duration: float | None = None, **limit_overrides) -> OptimalMove:
    """The multibody model's minimum-time (``objective="time"``) or least-energy (``"energy"``, at
    ``duration`` s) move over the stroke, warm-started from the equivalent model's."""
    from .dispatch import minimum_time
    from .timedomain import prepare

    if objective == "energy":
        a = prepare(hand, "energy", s_from, s_to, limits, moment, intervals, duration, None, "multibody", friction,
                    end_arm_speed, None, **limit_overrides)
        if isinstance(a, OptimalMove):
            return a
        limits, N, moment, s_from, s_to, sigma, base = (a[k] for k in ("limits", "N", "moment", "s_from", "s_to",
                                                                     "sigma", "base"))
        duration = a["duration"]
    else:
        limits = resolve_limits(hand, limits, limit_overrides)
        N = check_intervals(intervals, "multibody")
        moment = check_moment(moment)
        s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
        base = minimum_time(hand, s_from, s_to, limits, moment, N, end_arm_speed)
        if base.status == "infeasible":
            return OptimalMove(**{**base.__dict__, "model": "multibody", "friction": bool(friction), "method": "ipopt"})
    t0 = _time.perf_counter()
    D = abs(s_to - s_from)
    v_end = end_speed(hand, s_to, end_arm_speed)
    warm = base
    if objective == "energy":
        from .energy import least_energy

        # with a margin on the force limits, so that the multibody model's extra load (the coupler,
        # friction) leaves the warm start feasible
        margin = limits_with(limits, force_max=WARM_MARGIN * limits.force_max, force_min=WARM_MARGIN * limits.force_min)
        warm = least_energy(hand, s_from, s_to, sigma, margin, moment, N, duration, end_arm_speed, base)
        if warm.status != "optimal":
            warm = base
    extra = EXTRA_NODES if friction and hand.friction is not None else 0
    # the minimum time: extra nodes where the friction law changes fastest from the start (the force
    # limits bind there); the least energy: only where a limit turns out violated (tiny intervals
    # of a far-from-binding move only make it harder to solve)
    band = _band_positions(hand, warm, sigma, s_from, extra) if objective == "time" else np.zeros(0)
    xi = _merge(D * cosine_nodes(N), band, extra)
    placed = list(band)
    b = np.sqrt(np.interp(xi, np.abs(warm.s - s_from), warm.sdot**2))  # x = b^2 is linear in each interval
    free = None
    if objective == "energy" and extra:
        # friction makes the least-energy problem hard to start: first without it (a homotopy)
        b_free, ok_free, _ = _solve(hand, objective, False, moment, xi, s_from, sigma, limits, v_end, b, duration)
        if ok_free:
            b = b_free
            free = (xi, b_free)
    work = limits
    move = None
    notes = []
    for round_ in range(REFINE_ROUNDS + 2):
        b, ok, status = _solve(hand, objective, friction, moment, xi, s_from, sigma, work, v_end, b, duration)
        if status == "Solved_To_Acceptable_Level" and ACCEPTABLE_NOTE not in notes:
            notes = notes + [ACCEPTABLE_NOTE]
        move = _move(hand, objective, friction, moment, xi, b, s_from, sigma, limits, ok, status, t0, notes, duration)
        if not ok:
            break
        v = all_violations(move)
        worst = max(v, key=v.get)
        if v[worst] <= VIOLATION_TOLERANCE:
            break
        if round_ < REFINE_ROUNDS and extra:
            placed = list(_worst_positions(move, s_from, sigma, extra, placed))
            xi_new = _merge(D * cosine_nodes(N), np.array(placed), extra)
            b = np.sqrt(np.interp(xi_new, xi, b**2))
            xi = xi_new
        elif worst in ("force_max", "force_min", "speed_max", "speed_min", "accel_max"):
            # tighten the violated limit by its violation (and a margin), once
            old = getattr(work, worst)
            work = limits_with(work, **{worst: old * (1 - 1.5 * v[worst])})
            notes = notes + [f"{worst} tightened by {150 * v[worst]:.2g} % for the optimizer, so that it holds between "
                             "the nodes"]
        else:
            break
    if move.status != "optimal" and objective == "energy":
        # the likeliest reason: the duration is shorter than the multibody model's minimum time
        fastest = multibody_move(hand, "time", s_from, s_to, limits, moment, N, end_arm_speed, friction)
        if fastest.status == "optimal" and duration < fastest.duration:
            move = failed(hand, "infeasible", f"duration {duration:g} s is shorter than the multibody model's minimum "
                          f"time {fastest.duration:.6g} s under these limits", limits, t0, moment, "energy",
                          model="multibody", friction=bool(friction))
            return move
    from .timedomain import ENERGY_REFINE, move_energy

    if move.status != "optimal" and objective == "energy" and free is not None:
        # no converged answer with friction: the frictionless optimum, with friction, if it meets the limits
        fm = _move(hand, objective, friction, moment, free[0], free[1], s_from, sigma, limits, True, "", t0, notes,
                   duration)
        v = all_violations(fm)
        if max(v.values()) <= VIOLATION_TOLERANCE:
            e_fric = move_energy(fm, ENERGY_REFINE)
            e_free = move_energy(OptimalMove(**{**fm.__dict__, "friction": False}), ENERGY_REFINE)
            msg = (f"IPOPT did not converge with joint friction ({move.message}): the move is the frictionless "
                   f"optimum, which meets every limit with friction and uses {e_fric:.6g} J (the least energy "
                   f"without friction, a lower bound, is {e_free:.6g} J)")
            move = OptimalMove(**{**fm.__dict__, "status": "failed", "message": msg, "objective_value": e_fric})
            move = OptimalMove(**{**move.__dict__, "solve_time": _time.perf_counter() - t0})
            return with_violations(move)
    if move.status == "optimal" and objective == "energy":
        move = OptimalMove(**{**move.__dict__, "objective_value": move_energy(move, ENERGY_REFINE)})
    move = OptimalMove(**{**move.__dict__, "solve_time": _time.perf_counter() - t0})
    return with_violations(move)


def _merge(grid: np.ndarray, extra: np.ndarray, count: int) -> np.ndarray:
    """The nodes ``grid`` and up to ``count`` extra positions (padded by midpoints of the longest
    intervals), sorted, with every interval longer than 1e-9 of the distance."""
    D = grid[-1]
    extra = np.asarray(extra, dtype=float)
    extra = extra[(extra > 0) & (extra < D)][:count]
    pts = np.concatenate([grid, extra])
    pts = np.unique(np.clip(pts, 0.0, D))
    while len(pts) < len(grid) + count:
        k = int(np.argmax(np.diff(pts)))
        pts = np.insert(pts, k + 1, 0.5 * (pts[k] + pts[k + 1]))
    # separate near-coincident nodes
    min_gap = 1e-9 * D
    for _ in range(3):
        gaps = np.diff(pts)
        bad = np.nonzero(gaps < min_gap)[0]
        if not len(bad):
            break
        for k in bad:
            k = min(max(k, 1), len(pts) - 2)
            pts[k] = 0.5 * (pts[k - 1] + pts[k + 1])
        pts = np.sort(pts)
    return pts


def _band_positions(hand, base: OptimalMove, sigma, s_from, count):
    """Distances at which the warm start's piston speed makes a joint's relative speed equal to the
    stiction velocity (times 0.5, 1, 1.5), near the start and the end of the move."""
    if count == 0:
        return np.zeros(0)
    vs = hand.friction.stiction_velocity
    xi = np.abs(base.s - s_from)
    v = np.abs(base.sdot)
    out = []
    for end in (0, -1):
        st = hand.state(float(base.s[end]), 1.0)
        ratios = [abs(st.dphi1), abs(st.dphi2), abs(st.dphi1 - st.dphi2), abs(st.dphi1 + st.dphi2), 1.0]
        speeds = sorted({k * vs / r for r in ratios if r > 0 for k in (1.0, 0.5, 1.5)})
        # x = v^2 is linear in the distance inside each interval
        seg = slice(0, len(v) // 2 + 1) if end == 0 else slice(len(v) // 2, len(v))
        xs, vv = xi[seg], v[seg] ** 2
        if end == -1:
            xs, vv = xs[::-1], vv[::-1]
        for target in speeds:
            j = np.nonzero(vv >= target**2)[0]
            if not len(j) or j[0] == 0:
                continue
            k = j[0]
            f = (target**2 - vv[k - 1]) / (vv[k] - vv[k - 1])
            out.append(xs[k - 1] + f * (xs[k] - xs[k - 1]))
    out = np.array(out)
    return out[np.argsort(np.abs(out - 0.5 * xi[-1]))[::-1]][:count] if len(out) else out


def _worst_positions(move: OptimalMove, s_from, sigma, count, keep=()):
    """Distances of the worst force violations between the nodes (the check's samples), then, up to
    ``count``, the extra nodes' present positions ``keep``."""
    lim = move.limits
    pts = [move.sample(10)]
    extra = stiction_samples(move)
    if extra is not None:
        pts.append(extra)
    rows = []
    for smp in pts:
        c = move.simulate_samples(*smp).columns()
        over = np.maximum((c["force"] - lim.force_max) / abs(lim.force_max),
                          (lim.force_min - c["force"]) / abs(lim.force_min))
        rows.append((np.abs(np.asarray(smp[1]) - s_from), over))
    xi = np.concatenate([r[0] for r in rows])
    over = np.concatenate([r[1] for r in rows])
    order = np.argsort(-over)
    chosen = []
    for i in order:
        if over[i] <= 0 or len(chosen) >= count:
            break
        if all(abs(xi[i] - c) > 1e-12 for c in chosen):
            chosen.append(xi[i])
    for x in keep:
        if len(chosen) >= count:
            break
        if all(abs(x - c) > 1e-12 for c in chosen):
            chosen.append(x)
    return np.array(chosen)


def _move(hand, objective, friction, moment, xi, b, s_from, sigma, limits, ok, status, t0, notes,
          duration=None) -> OptimalMove:
    x = b**2
    h = np.diff(xi)
    with np.errstate(divide="ignore"):
        t = np.concatenate([[0.0], np.cumsum(2 * h / (b[1:] + b[:-1]))])
    if objective == "energy" and ok and t[-1] > duration:
        # the duration holds to the solver's tolerance: scale the speeds so that it holds exactly
        b = b * (t[-1] / duration)
        x = b**2
        t = t * (duration / t[-1])
        t[-1] = duration
    acc = (x[1:] - x[:-1]) / (2 * h)
    acc_n = np.concatenate([acc, [acc[-1]]])
    s = s_from + sigma * xi
    s = np.clip(s, *hand.stroke)
    st = hand.state(s, sigma * b, sigma * acc_n, moment_values(hand, moment, s), model="multibody", friction=friction)
    msg = "solved" if ok else solver_failure(status)
    return OptimalMove(hand.name, objective, "optimal" if ok else "failed", msg, float(t[-1]), float(t[-1]), t, s,
                       sigma * b, sigma * acc_n, np.asarray(st.force, dtype=float), _time.perf_counter() - t0, limits,
                       {}, hand, moment, "multibody", bool(friction), method="ipopt", notes=tuple(notes))


def _solve(hand, objective, friction, moment, xi, s_from, sigma, limits, v_end, b0, duration=None):
    from ..functions import multibody_function
    from ..params import parameter_vector
    from .energy import ENERGY_SLACK

    mb, names = multibody_function(hand.loop)
    pm = parameter_vector(hand, names)
    if not friction:
        for k in ("mu_static", "mu_dynamic"):
            pm[names.index(("hand", k))] = 0.0
    N = len(xi) - 1
    table = isinstance(moment, tuple)
    solver = _solver(hand, N, table, objective)
    mvals = moment_values(hand, moment, np.linspace(*hand.stroke, MOMENT_GRID)) if table else np.array([moment])
    vcap = limits.speed_max if sigma > 0 else -limits.speed_min
    amax = limits.accel_max if limits.accel_max is not None else 1e30
    b0 = np.clip(np.asarray(b0, dtype=float), 0.0, vcap)
    b0[0] = 0.0
    b0[-1] = min(b0[-1], v_end)
    b0[1:-1] = np.maximum(b0[1:-1], 1e-6 * vcap)
    args = dict(dxi=np.diff(xi), xi=xi, params=pm, moment=mvals, stroke=np.array(hand.stroke, dtype=float),
                ends=np.array([s_from, sigma, vcap, v_end]), limits=np.array([limits.force_min, limits.force_max, amax]))
    if objective == "energy":
        # the energy's scale and the epigraph's start: the warm start's positive power
        x0 = b0**2
        u0 = (x0[1:] - x0[:-1]) / (2 * np.diff(xi))
        s0 = np.clip(s_from + sigma * xi, *hand.stroke)
        st = hand.state(s0, sigma * b0, sigma * np.concatenate([u0, [u0[-1]]]), moment_values(hand, moment, s0),
                        model="multibody", friction=friction)
        pw = np.maximum(sigma * np.asarray(st.force), 0.0)
        e0 = np.vstack([pw[:-1], 0.5 * (pw[:-1] + pw[1:]), pw[1:]]) + 1e-9 * (1.0 + float(np.max(pw)))
        e_ref = max(1e-12, float(np.sum(np.diff(xi) * 0.5 * (pw[:-1] + pw[1:]))))
        args.update(duration=duration, weights=[1.0, 0.0], scales=[e_ref, 1.0], e0=e0)
    res = solver(b0=b0, **args)
    stats = solver.stats()
    ok = bool(stats.get("success", False))
    b = np.maximum(np.asarray(res["b"]).ravel(), 0.0)
    if objective == "energy" and ok:
        e1, r1 = float(res["energy"]), float(res["roughness"])
        if e1 > 0 and r1 > 0:
            args.update(weights=[1.0, ENERGY_SLACK], scales=[e1, r1], e0=np.asarray(res["e"]))
            res2 = solver(b0=b, **args)
            if solver.stats().get("success", False):
                b = np.maximum(np.asarray(res2["b"]).ravel(), 0.0)
    return b, ok, stats.get("return_status", "?")


#: A note for a move that IPOPT solved to its acceptable level only.
ACCEPTABLE_NOTE = ("IPOPT stopped at its acceptable level (joint friction makes the problem non-smooth): "
                   "the energy changed by less than 1e-7 over its last 8 iterations")


_SOLVERS: dict = {}


def _solver(hand, N: int, table: bool, objective: str = "time") -> ca.Function:
    key = (hand.loop.name, hand.loop.digest, N, table, objective)
    if key in _SOLVERS:
        return _SOLVERS[key]
    from ..functions import multibody_function

    mb, names = multibody_function(hand.loop)
    opti = ca.Opti()
    b = opti.variable(N + 1)
    dims = [("dxi", N), ("xi", N + 1), ("params", len(names)), ("moment", MOMENT_GRID if table else 1),
            ("stroke", 2), ("ends", 4), ("limits", 3)]
    if objective == "energy":
        dims += [("duration", 1), ("weights", 2), ("scales", 2)]
    P = {k: opti.parameter(n) for k, n in dims}
    s_from, sigma, vcap, vend = (P["ends"][i] for i in range(4))
    fmin, fmax, amax = (P["limits"][i] for i in range(3))
    x = b**2
    acc = (x[1:] - x[:-1]) / (2 * P["dxi"])
    s_nodes = s_from + sigma * P["xi"]
    s_mid = s_from + sigma * 0.5 * (P["xi"][1:] + P["xi"][:-1])
    b_mid = ca.sqrt(0.5 * (x[1:] + x[:-1]) + 1e-30)
    if table:
        interp = ca.interpolant("moment", "linear", [np.linspace(0.0, 1.0, MOMENT_GRID)], 1, {})

    def moment_at(sv):
        if not table:
            return P["moment"][0]
        u = (sv - P["stroke"][0]) / (P["stroke"][1] - P["stroke"][0])
        return ca.vertcat(*[interp(u[i], P["moment"]) for i in range(sv.numel())])

    def force(sv, bv, av):
        return mb(s=sv.T, sdot=sigma * bv.T, sddot=sigma * av.T, moment=moment_at(sv).T if table else moment_at(sv),
                  params=P["params"])["force_multibody"].T

    forces = [force(sv, bv, acc) for sv, bv in ((s_nodes[:-1], b[:-1]), (s_mid, b_mid), (s_nodes[1:], b[1:]))]
    for f in forces:
        opti.subject_to(opti.bounded(fmin, f, fmax))
    opti.subject_to(b[0] == 0)
    opti.subject_to(opti.bounded(0, b, vcap))
    opti.subject_to(b[N] <= vend)
    opti.subject_to(opti.bounded(-amax, acc, amax))
    time_total = ca.sum1(2 * P["dxi"] / (b[1:] + b[:-1] + 1e-300))
    outs, out_names = [b], ["b"]
    if objective == "energy":
        # Simpson's rule over the positive part of sigma*F (epigraph variables), as in .energy
        e = opti.variable(3, N)
        for i, f in enumerate(forces):
            opti.subject_to(e[i, :].T >= 0)
            opti.subject_to(e[i, :].T - sigma * f >= 0)
        opti.subject_to(time_total <= P["duration"])
        energy = ca.dot(P["dxi"], (e[0, :] + 4 * e[1, :] + e[2, :]).T) / 6
        roughness = ca.sumsqr(acc[1:] - acc[:-1])
        opti.minimize(P["weights"][0] * energy / P["scales"][0] + P["weights"][1] * roughness / P["scales"][1])
        outs += [energy, roughness, e]
        out_names += ["energy", "roughness", "e"]
    else:
        opti.minimize(time_total)
    ipopt = {"print_level": 0, "sb": "yes", "tol": 1e-9, "max_iter": 500,
             "hessian_approximation": "limited-memory"}  # the exact Hessian costs more than the iterations it saves
    if objective == "energy":
        # joint friction (the guide's |normal force|, the stiction law) makes the energy's optimum a
        # kink IPOPT approaches without meeting its tolerance: stop where the energy settles
        ipopt.update({"max_iter": 200, "acceptable_tol": 1e-3, "acceptable_obj_change_tol": 1e-7,
                      "acceptable_iter": 8})
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False}, ipopt)
    order = [k for k, _ in dims]
    ins, in_names = [b], ["b0"]
    if objective == "energy":
        ins, in_names = [b, e], ["b0", "e0"]
    f = opti.to_function(f"multibody_{objective}_{N}", ins + [P[k] for k in order], outs, in_names + order, out_names)
    _SOLVERS[key] = f
    return f
