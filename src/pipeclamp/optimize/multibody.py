"""The multibody model's minimum-time and least-energy moves, posed over the stroke.

As for the equivalent model (:mod:`.stroke`, :mod:`.energy`), the move is monotone and posed over
the distance travelled, x = sdot**2 linear in it in each interval (constant acceleration), the time
2*h/(b_k + b_k+1) per interval (b = sqrt(x)); the force is the multibody model's (every link's mass
and inertia, joint friction solved with the reactions), required within the limits at both ends and
the middle of every interval.

* **Minimum time**: IPOPT on the exact multibody force, warm-started from the equivalent model's
  optimum (the compiled planner's, on the same nodes).
* **Least energy**: by sequential linearization. The multibody force is linearized at the current
  move in x and the acceleration at every point (exact in value and slope there; without friction
  it is exactly linear in them, as the equivalent model's), and the least-energy problem of
  :mod:`.energy` (convex, with its tie-breaker) is solved about that linearization within a trust
  region on each node's speed; the step is taken if the energy and the force limits with the exact
  model agree with their linearization (else the trust region shrinks where they disagree: joint
  friction changes fastest around the stiction velocity, at the start and the end of the move, and
  the guide's |normal force| has a kink), and the trust region grows again after a good step. It
  starts from the equivalent model's least energy (under force limits with a margin) and stops at
  the fixed point (the step vanishes), or where the energy with friction changed by less than
  :data:`SETTLE` over the last :data:`SETTLE_ROUNDS` linearizations (joint friction is not smooth:
  the energy settles while the speeds at the few nodes around the stiction velocity still creep),
  with a note; at most :data:`LINEARIZATIONS` linearizations over all the re-solves of a move, so
  that one that does not converge fails in bounded time.

Joint friction changes fastest where a joint's relative speed passes the stiction velocity (a
speed range the nodes of a move step over: at the start and at the end of the move, and wherever
a joint's relative rotation reverses). The result is checked there (:func:`.checks.with_violations`);
where a limit is violated between the nodes, :data:`EXTRA_NODES` nodes are moved to the worst
places and the problem is solved again, warm-started (at most :data:`REFINE_ROUNDS` times); if a
violation remains, the violated limit is tightened by it and the problem solved once more. A move
that still fails says why; a least-energy move whose duration is shorter than the multibody
model's minimum time is infeasible, and says so.

With a heel (``tilt_deg``, :mod:`pipeclamp.gravity`) every link's weight enters the multibody
force through its Newton-Euler equations: the hand's force is the mean of the mirrored claws' runs,
each with gravity as its claw sees it (:func:`pipeclamp.gravity.multibody_parameter_sets`), in the
solver, the linearization and the checks alike (the move's ``tilt_deg``); the equivalent model's warm
starts take it as a moment table (:func:`pipeclamp.gravity.heel_moment_table`).
"""

from __future__ import annotations

import time as _time

import casadi as ca
import numpy as np

from .checks import VIOLATION_TOLERANCE, all_violations, stiction_samples, with_violations
from .energy import DURATION_ROUNDING, EARLY_NOTE, forces, least_energy, solve
from .limits import Limits, limits_with, resolve_limits
from .move import check_intervals, check_moment, cosine_nodes, end_speed, move_geometry, moment_values
from .result import OptimalMove, failed, solver_failure
from .timedomain import ENERGY_REFINE, move_energy, prepare

#: Nodes placed, beyond the cosine-spaced ones, where the friction law changes fastest.
EXTRA_NODES = 16
#: Re-solves with the extra nodes moved to the worst violations.
REFINE_ROUNDS = 3
#: The least-energy move's warm start: the equivalent model's, under the force limits times this.
WARM_MARGIN = 0.8
#: The moment table is resampled against the normalized stroke on this many points.
MOMENT_GRID = 201
#: The least energy: at most this many linearizations in all (over every re-solve of a move), so
#: that a move that does not converge fails in bounded time (about 50 ms a linearization at 100
#: intervals, 0.2 s at 400; 10 to 40 are used).
LINEARIZATIONS = 100
#: ... done where the largest change of a node's speed is below STEP_TOLERANCE of the largest speed
#: (the fixed point), or where the energy changed by less than SETTLE (relative) over the last
#: SETTLE_ROUNDS of them with the force limits met.
SETTLE = 1e-5  # the energy's tolerance is 5e-3
SETTLE_ROUNDS = 6
STEP_TOLERANCE = 1e-7
#: The trust region on each node's speed: a fraction of it (at least TRUST_FLOOR of the largest
#: speed), from TRUST_START, at most TRUST_MAX.
TRUST_START = 0.125
TRUST_MAX = 0.5
TRUST_FLOOR = 0.02
#: A step is taken where the energy with the exact model is its linearization's to within this
#: fraction of the predicted change, and the force limits' largest relative violation does not grow
#: beyond max(its present value, TRUST_FEASIBILITY).
TRUST_AGREEMENT = 0.25
TRUST_FEASIBILITY = 1e-5
#: The note of a least-energy move whose linearizations stopped where the energy settled.
SETTLED_NOTE = ("joint friction is not smooth around the stiction velocity: the sequential linearization stopped "
                f"where the energy changed by less than {SETTLE:g} over its last {SETTLE_ROUNDS} rounds")


def multibody_minimum_time(hand, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                           intervals: int = 100, end_arm_speed: float | None = None, friction: bool = True,
                           tilt_deg: float = 0.0, **limit_overrides) -> OptimalMove:
    """The minimum-time rest-to-rest move of the multibody model (see the module docstring); the
    options as for :func:`pipeclamp.optimize.minimum_time`, ``friction`` (default True) and
    ``tilt_deg`` (the deck's heel, deg)."""
    return multibody_move(hand, "time", s_from, s_to, limits, moment, intervals, end_arm_speed, friction, None,
                          tilt_deg=tilt_deg, **limit_overrides)


def multibody_move(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                   intervals: int = 100, end_arm_speed: float | None = None, friction: bool = True,
                   duration: float | None = None, tilt_deg: float = 0.0, **limit_overrides) -> OptimalMove:
    """The multibody model's minimum-time (``objective="time"``) or least-energy (``"energy"``, at
    ``duration`` s) move over the stroke, warm-started from the equivalent model's; ``tilt_deg``: the
    deck's heel, deg (the module docstring)."""
    from ..gravity import check_tilt, heel_moment_table
    from .dispatch import minimum_time

    tilt = check_tilt(tilt_deg)
    moment = check_moment(moment)
    # the equivalent model's warm starts carry the heel as a moment table; the multibody force carries it itself
    warm_moment = heel_moment_table(hand, tilt, moment) if tilt else moment
    if objective == "energy":
        a = prepare(hand, "energy", s_from, s_to, limits, warm_moment, intervals, duration, None, "multibody", friction,
                    end_arm_speed, None, **limit_overrides)
        if isinstance(a, OptimalMove):
            return OptimalMove(**{**a.__dict__, "_moment": moment, "tilt_deg": tilt}) if tilt else a
        limits, N, s_from, s_to, sigma, base = (a[k] for k in ("limits", "N", "s_from", "s_to", "sigma", "base"))
        duration = a["duration"]
    else:
        limits = resolve_limits(hand, limits, limit_overrides)
        N = check_intervals(intervals, "multibody")
        s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
        base = minimum_time(hand, s_from, s_to, limits, warm_moment, N, end_arm_speed)
        if base.status == "infeasible":
            return OptimalMove(**{**base.__dict__, "model": "multibody", "friction": bool(friction), "method": "ipopt",
                                  "_moment": moment, "tilt_deg": tilt})
    t0 = _time.perf_counter()
    D = abs(s_to - s_from)
    v_end = end_speed(hand, s_to, end_arm_speed)
    warm = base
    if objective == "energy":
        # with a margin on the force limits, so that the multibody model's extra load (the coupler,
        # friction) leaves the warm start feasible
        margin = limits_with(limits, force_max=WARM_MARGIN * limits.force_max, force_min=WARM_MARGIN * limits.force_min)
        warm = least_energy(hand, s_from, s_to, sigma, margin, warm_moment, N, duration, end_arm_speed, base)
        if warm.status != "optimal":
            warm = least_energy(hand, s_from, s_to, sigma, limits, warm_moment, N, duration, end_arm_speed, base)
        if warm.status != "optimal":
            warm = OptimalMove(**{**base.__dict__, "sdot": base.sdot * (base.duration / duration)})
    extra = EXTRA_NODES if friction and hand.friction is not None else 0
    # the minimum time: extra nodes where the friction law changes fastest from the start (the force
    # limits bind there); the least energy: only where a limit turns out violated (tiny intervals
    # of a far-from-binding move only make it harder to solve)
    band = _band_positions(hand, warm, sigma, s_from, extra) if objective == "time" else np.zeros(0)
    xi = _merge(D * cosine_nodes(N), band, extra) if objective == "time" else D * cosine_nodes(N)
    placed = list(band)
    b = np.sqrt(np.interp(xi, np.abs(warm.s - s_from), warm.sdot**2))  # x = b^2 is linear in each interval
    work = limits
    move = None
    notes = []
    budget = LINEARIZATIONS
    for round_ in range(REFINE_ROUNDS + 2):
        if objective == "energy":
            b, ok, status, settled, used = _least_energy(hand, friction, moment, xi, s_from, sigma, work, v_end, b,
                                                         duration, budget, tilt)
            budget -= used
            if settled and SETTLED_NOTE not in notes:
                notes = notes + [SETTLED_NOTE]
            message = None if ok or status != SLP_LIMIT else (
                f"the sequential linearization did not converge in {LINEARIZATIONS} linearizations (joint friction "
                "is not smooth); try other --intervals or --no-friction")
        else:
            b, ok, status = _solve(hand, friction, moment, xi, s_from, sigma, work, v_end, b, tilt)
            message = None
            if status == "Solved_To_Acceptable_Level" and ACCEPTABLE_NOTE not in notes:
                notes = notes + [ACCEPTABLE_NOTE]
        move = _move(hand, objective, friction, moment, xi, b, s_from, sigma, limits, ok, status, t0, notes, duration,
                     message, tilt)
        if not ok:
            break
        v = all_violations(move)
        worst = max(v, key=v.get)
        if v[worst] <= VIOLATION_TOLERANCE:
            break
        if round_ == REFINE_ROUNDS + 1 or (objective == "energy" and budget <= 0):
            break  # no re-solve left: the move stands, not optimal (with_violations says why)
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
        fastest = multibody_move(hand, "time", s_from, s_to, limits, moment, N, end_arm_speed, friction, tilt_deg=tilt)
        if fastest.status == "optimal" and duration < fastest.duration:
            move = failed(hand, "infeasible", f"duration {duration:g} s is shorter than the multibody model's minimum "
                          f"time {fastest.duration:.6g} s under these limits", limits, t0, moment, "energy",
                          model="multibody", friction=bool(friction), tilt_deg=tilt)
            return move
    if objective == "energy":
        # the returned move's energy on the 40x finer grid (also for a move that failed: what it costs)
        e = move_energy(move, ENERGY_REFINE) if np.all(np.isfinite(move.t)) else float("nan")
        move = OptimalMove(**{**move.__dict__, "objective_value": e})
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
          duration=None, message=None, tilt: float = 0.0) -> OptimalMove:
    """The move of the speeds b at the nodes xi (the distance travelled) with the multibody force; a
    least-energy move's speeds scaled so that it takes ``duration`` exactly. ``message``: the reason
    for a failure (default IPOPT's ``status`` in the user's words)."""
    x = b**2
    h = np.diff(xi)
    with np.errstate(divide="ignore"):
        t = np.concatenate([[0.0], np.cumsum(2 * h / (b[1:] + b[:-1]))])
    if objective == "energy" and ok and t[-1] > duration * (1 - DURATION_ROUNDING):
        # the duration holds to the solver's tolerance: scale the speeds so that it holds exactly
        b = b * (t[-1] / duration)
        x = b**2
        t = t * (duration / t[-1])
        t[-1] = duration
    acc = (x[1:] - x[:-1]) / (2 * h)
    acc_n = np.concatenate([acc, [acc[-1]]])
    s = s_from + sigma * xi
    s = np.clip(s, *hand.stroke)
    st = hand.state(s, sigma * b, sigma * acc_n, moment_values(hand, moment, s), model="multibody", friction=friction,
                    tilt_deg=tilt)
    msg = "solved" if ok else (message or solver_failure(status))
    if objective == "energy" and ok and t[-1] < duration:
        notes = list(notes) + [EARLY_NOTE.format(early=float(t[-1]), duration=duration)]
    return OptimalMove(hand.name, objective, "optimal" if ok else "failed", msg, float(t[-1]), float(t[-1]), t, s,
                       sigma * b, sigma * acc_n, np.asarray(st.force, dtype=float), _time.perf_counter() - t0, limits,
                       {}, hand, moment, "multibody", bool(friction), method="ipopt", notes=tuple(notes), tilt_deg=tilt)


def _parameters(hand, friction, tilt: float = 0.0) -> np.ndarray:
    """The hand's parameter vectors for its loop type's multibody function (the friction
    coefficients 0 without friction), as columns: one on a level deck, one per claw under a heel
    (:func:`pipeclamp.gravity.multibody_parameter_sets`: the hand's force is their runs' mean)."""
    from ..functions import multibody_function
    from ..gravity import multibody_parameter_sets
    from ..params import parameter_vector

    _, names = multibody_function(hand.loop)
    pm = parameter_vector(hand, names)
    if not friction:
        for k in ("mu_static", "mu_dynamic"):
            pm[names.index(("hand", k))] = 0.0
    return np.column_stack(multibody_parameter_sets(hand, pm, names, tilt))


def _solve(hand, friction, moment, xi, s_from, sigma, limits, v_end, b0, tilt: float = 0.0):
    """The minimum time with the exact multibody force by IPOPT, from the speeds b0 at the nodes xi:
    (speeds at the nodes, converged, IPOPT's return status)."""
    pm = _parameters(hand, friction, tilt)
    N = len(xi) - 1
    table = isinstance(moment, tuple)
    solver = _solver(hand, N, table, pm.shape[1])
    mvals = moment_values(hand, moment, np.linspace(*hand.stroke, MOMENT_GRID)) if table else np.array([moment])
    vcap = limits.speed_max if sigma > 0 else -limits.speed_min
    amax = limits.accel_max if limits.accel_max is not None else 1e30
    b0 = np.clip(np.asarray(b0, dtype=float), 0.0, vcap)
    b0[0] = 0.0
    b0[-1] = min(b0[-1], v_end)
    b0[1:-1] = np.maximum(b0[1:-1], 1e-6 * vcap)
    res = solver(b0=b0, dxi=np.diff(xi), xi=xi, params=pm, moment=mvals, stroke=np.array(hand.stroke, dtype=float),
                 ends=np.array([s_from, sigma, vcap, v_end]), limits=np.array([limits.force_min, limits.force_max, amax]))
    stats = solver.stats()
    ok = bool(stats.get("success", False))
    # IPOPT meets its bounds to its tolerance (b[0] = 0 to about 1e-30 m/s, b within a relaxation of
    # 1e-8): the speeds on them exactly, so that the move starts at rest bit for bit
    b = np.clip(np.asarray(res["b"]).ravel(), 0.0, vcap)
    b[0] = 0.0
    b[-1] = min(b[-1], v_end)
    return b, ok, stats.get("return_status", "?")


#: A note for a move that IPOPT solved to its acceptable level only.
ACCEPTABLE_NOTE = "IPOPT stopped at its acceptable level (joint friction makes the problem non-smooth)"


class _Linearized:
    """The multibody force at the start, the middle and the end of every interval of the nodes xi
    (the points of :mod:`.energy`), exact, and linearized in x = sdot**2 and the acceleration."""

    def __init__(self, hand, friction, moment, xi, s_from, sigma, tilt: float = 0.0):
        self.xi, self.dxi, self.sigma, self.N = xi, np.diff(xi), sigma, len(xi) - 1
        s = np.concatenate([s_from + sigma * xi[:-1], s_from + sigma * 0.5 * (xi[1:] + xi[:-1]), s_from + sigma * xi[1:]])
        self.s = np.clip(s, *hand.stroke)
        self.moment = moment_values(hand, moment, self.s)
        self.params = _parameters(hand, friction, tilt)
        self.f = _force_slopes(hand).map(3 * self.N)

    def evaluate(self, x):
        """(x, acceleration along the move, force, dF/dsdot, dF/dsddot) at the points, for x at the nodes."""
        u = (x[1:] - x[:-1]) / (2 * self.dxi)
        xp = np.concatenate([x[:-1], 0.5 * (x[1:] + x[:-1]), x[1:]])
        up = np.tile(u, 3)
        runs = [[np.asarray(o).ravel() for o in self.f(self.s, self.sigma * np.sqrt(np.maximum(xp, 0.0)),
                                                         self.sigma * up, self.moment, p)] for p in self.params.T]
        # one run on a level deck; under a heel the claws' mean (each run is claws times its claw)
        F, Fv, Fa = runs[0] if len(runs) == 1 else (sum(r[i] for r in runs) / len(runs) for i in range(3))
        return xp, up, F, Fv, Fa

    def coefficients(self, x):
        """(coefficient rows m, c, d at the starts, the middles and the ends, as :func:`.energy.solve`
        takes them; the exact force at the points): F = sigma*m*u + c*x + d, exact in value and slope
        at x (slope 0 in x where x = 0, which is then no unknown)."""
        N, sg = self.N, self.sigma
        xp, up, F, Fv, Fa = self.evaluate(x)
        m = Fa  # sddot = sigma*u: dF/du = sigma*dF/dsddot, so that F = sigma*m*u + ... has m = dF/dsddot
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(xp > 0, Fv * sg / (2 * np.sqrt(np.maximum(xp, 1e-300))), 0.0)  # dF/dx = dF/dsdot * dsdot/dx
        d = F - sg * m * up - c * xp
        rows = [r[i * N:(i + 1) * N] for i in range(3) for r in (m, c, d)]
        return np.vstack(rows), F

    def interval_energies(self, F) -> np.ndarray:
        """Every interval's energy (J): Simpson's rule on the positive part of sigma*F at its points."""
        e = np.maximum(self.sigma * F, 0.0).reshape(3, self.N)
        return self.dxi * (e[0] + 4 * e[1] + e[2]) / 6

    def energy(self, F) -> float:
        """The move's energy (J) by Simpson's rule, as :mod:`.energy` counts it."""
        return float(np.sum(self.interval_energies(F)))


def _violation(F, limits) -> np.ndarray:
    """The relative violation of the force limits at every point (0 where they hold)."""
    return np.maximum(0.0, np.maximum((F - limits.force_max) / limits.force_max, (limits.force_min - F) / -limits.force_min))


#: The status of a sequential linearization that ran out of linearizations.
SLP_LIMIT = "Linearizations_Exceeded"


def _least_energy(hand, friction, moment, xi, s_from, sigma, limits, v_end, b0, duration, budget=LINEARIZATIONS,
                  tilt: float = 0.0):
    """The least energy with the multibody force by sequential linearization (see the module
    docstring), from the speeds b0 at the nodes xi, in at most ``budget`` linearizations: (speeds
    at the nodes, converged, IPOPT's last return status or :data:`SLP_LIMIT`, whether it stopped
    where the energy settled rather than at the fixed point, the linearizations used)."""
    lin = _Linearized(hand, friction, moment, xi, s_from, sigma, tilt)
    N = lin.N
    vcap = limits.speed_max if sigma > 0 else -limits.speed_min
    x = np.clip(np.asarray(b0, dtype=float), 0.0, vcap) ** 2
    x[0] = 0.0
    x[-1] = min(x[-1], v_end**2)
    coef, F = lin.coefficients(x)
    E, V = lin.energy(F), float(np.max(_violation(F, limits)))
    r = np.full(N + 1, TRUST_START)
    history = [E]  # the energy after every linearization
    status = "not solved"
    for used in range(1, max(budget, 0) + 1):
        b = np.sqrt(x)
        width = r * np.maximum(b, TRUST_FLOOR * float(np.max(b)))
        x_new, ok, status = solve(xi, coef, sigma, limits, vcap, v_end, duration, x,
                                  np.maximum(b - width, 0.0) ** 2, (b + width) ** 2)
        if not ok:
            if np.all(r >= TRUST_MAX):
                return np.sqrt(x), False, status, False, used
            r = np.minimum(4 * r, TRUST_MAX)  # a larger region may hold a feasible move
            continue
        F_lin = forces(coef, x_new, lin.dxi, sigma).ravel()
        coef_new, F_new = lin.coefficients(x_new)
        E_lin, E_new = lin.energy(F_lin), lin.energy(F_new)
        viol = _violation(F_new, limits)
        V_new = float(np.max(viol))
        step = float(np.max(np.abs(np.sqrt(x_new) - b))) / max(float(np.max(b)), 1e-300)
        agree = abs(E_new - E_lin) <= TRUST_AGREEMENT * abs(E - E_lin) + 1e-9 * E
        bound = max(V, TRUST_FEASIBILITY)
        feasible = V_new <= bound
        if agree and feasible:
            x, coef, E, V = x_new, coef_new, E_new, V_new
            if step <= STEP_TOLERANCE:
                return np.sqrt(x), True, status, False, used
            r = np.minimum(2 * r, TRUST_MAX)
        else:
            # shrink the trust region where the exact model and its linearization disagree: the
            # intervals holding 90 % of the energy's disagreement, and those violating a limit
            err = np.abs(lin.interval_energies(F_new) - lin.interval_energies(F_lin))
            order = np.argsort(-err)
            share = np.cumsum(err[order]) / max(float(np.sum(err)), 1e-300)
            bad = set(order[: int(np.searchsorted(share, 0.9)) + 1]) if not agree else set()
            if not feasible:
                bad |= set(np.nonzero(viol.reshape(3, N).max(axis=0) > bound)[0]) or set(range(N))
            nodes = np.array(sorted(bad), dtype=int)
            r[np.unique(np.concatenate([nodes, nodes + 1]))] /= 4
        history.append(E)
        window = history[-SETTLE_ROUNDS - 1:]
        if len(history) > SETTLE_ROUNDS and max(window) - min(window) <= SETTLE * E and V <= TRUST_FEASIBILITY:
            return np.sqrt(x), True, status, True, used
    return np.sqrt(x), False, SLP_LIMIT, False, max(budget, 0)


_FORCE_SLOPES: dict = {}


def _force_slopes(hand) -> ca.Function:
    """The multibody force and its derivatives in the speed and the acceleration at one point
    (inputs s, sdot, sddot, moment, params), for the hand's loop type."""
    from ..functions import multibody_function

    key = (hand.loop.name, hand.loop.digest)
    if key not in _FORCE_SLOPES:
        mb, names = multibody_function(hand.loop)
        s, v, a, M = (ca.SX.sym(k) for k in ("s", "sdot", "sddot", "moment"))
        p = ca.SX.sym("params", len(names))
        F = mb(s=s, sdot=v, sddot=a, moment=M, params=p)["force_multibody"]
        _FORCE_SLOPES[key] = ca.Function("multibody_force_slopes", [s, v, a, M, p],
                                         [F, ca.jacobian(F, v), ca.jacobian(F, a)],
                                         ["s", "sdot", "sddot", "moment", "params"],
                                         ["force", "dforce_dsdot", "dforce_dsddot"])
    return _FORCE_SLOPES[key]


_SOLVERS: dict = {}


def _solver(hand, N: int, table: bool, runs: int = 1) -> ca.Function:
    """The multibody model's minimum-time problem over N intervals (built once per loop type and N):
    the hand's force from ``runs`` parameter vectors (the columns of ``params``: one, or the claws'
    under a heel, whose forces' mean it takes)."""
    key = (hand.loop.name, hand.loop.digest, N, table, runs)
    if key in _SOLVERS:
        return _SOLVERS[key]
    from ..functions import multibody_function

    mb, names = multibody_function(hand.loop)
    opti = ca.Opti()
    b = opti.variable(N + 1)
    dims = [("dxi", N), ("xi", N + 1), ("params", (len(names), runs)), ("moment", MOMENT_GRID if table else 1),
            ("stroke", 2), ("ends", 4), ("limits", 3)]
    P = {k: opti.parameter(*(n if isinstance(n, tuple) else (n,))) for k, n in dims}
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
        f = [mb(s=sv.T, sdot=sigma * bv.T, sddot=sigma * av.T, moment=moment_at(sv).T if table else moment_at(sv),
                params=P["params"][:, k])["force_multibody"].T for k in range(runs)]
        return f[0] if runs == 1 else sum(f) / runs

    forces = [force(sv, bv, acc) for sv, bv in ((s_nodes[:-1], b[:-1]), (s_mid, b_mid), (s_nodes[1:], b[1:]))]
    for f in forces:
        opti.subject_to(opti.bounded(fmin, f, fmax))
    opti.subject_to(b[0] == 0)
    opti.subject_to(opti.bounded(0, b, vcap))
    opti.subject_to(b[N] <= vend)
    opti.subject_to(opti.bounded(-amax, acc, amax))
    opti.minimize(ca.sum1(2 * P["dxi"] / (b[1:] + b[:-1] + 1e-300)))
    ipopt = {"print_level": 0, "sb": "yes", "tol": 1e-9, "max_iter": 500,
             "hessian_approximation": "limited-memory"}  # the exact Hessian costs more than the iterations it saves
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False}, ipopt)
    order = [k for k, _ in dims]
    f = opti.to_function(f"multibody_time_{N}", [b] + [P[k] for k in order], [b], ["b0"] + order, ["b"])
    _SOLVERS[key] = f
    return f
