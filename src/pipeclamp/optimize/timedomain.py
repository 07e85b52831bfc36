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
between the points where it is counted. The energy-optimal move is found in two solves: first the
least energy E1 with nothing else in the objective, then E/E1 + ENERGY_SLACK * J/J1 (J the
integral of jerk^2, J1 its value at the first solution), warm-started from it: since the first
solution is available to the second, E <= E1 * (1 + ENERGY_SLACK) at the second's optimum, so the
tie-breaker makes the flat optimum unique without moving it by more than that. The reported
energy is the returned move's, integrated by the simulator on a grid 40 times finer.

The equivalent model's coefficients m_eq(s), c(s), d(s) (F = m_eq*sddot + c*sdot^2 + d, the
moment's d a table's too) enter each solve linearized about a reference trajectory, exact there
in value and slope: a solve, then the coefficients again about its trajectory, until they differ
there from their linearization by less than 1e-6 (one or two solves). At that fixed point the
optimality conditions are the exact model's (they involve the constraints' values and first
derivatives only), and the problem's derivatives are cheap: the geometry is evaluated by the
compiled library, not differentiated inside the solver. The multibody model enters exact.

Every problem is built once per interval count and structure (equivalent or multibody model, free
or fixed duration, with or without the energy term, a constant moment or a table) as a CasADi
Function whose inputs are the initial guess and the parameters (the coefficients or the hand's
parameters, the limits, the end points, the duration, the weights, the interval fractions), and
reused.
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
from .move import check_intervals, check_moment, coefficients, cosine_nodes, end_speed, move_geometry, moment_values
from .result import OptimalMove, failed, solver_failure

#: The energy-optimal move: the tie-breaker's weight, which bounds the energy above the least by this (relative).
ENERGY_SLACK = 1e-3
#: Linearization rounds of the equivalent model's coefficients, at most; they stop once the
#: coefficients at the solution differ from their linearization by less than LINEAR_TOLERANCE
#: (relative).
LINEAR_ROUNDS = 8
LINEAR_TOLERANCE = 1e-6
#: The minimum time with a jerk limit: re-solves with nodes moved to the jerk's switching instants.
SWITCH_ROUNDS = 2
#: The energy of a result is integrated on a grid this many times finer than its intervals.
ENERGY_REFINE = 40
#: The initial guess cruises at this fraction of the speed limit where the quintic would exceed it.
GUESS_SPEED = 0.95
#: Infinity for IPOPT's bounds.
_INF = 1e30
#: IPOPT's options for the time-domain problems (cold start), and those of a warm start from a
#: solution and its multipliers.
IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 3000}
#: The equivalent model's first round (coefficients linearized about the initial guess) needs no
#: tight solution: it stops earlier, from a smaller barrier parameter, and the later, warm-started
#: rounds polish the solution to IPOPT_OPTIONS' tolerance.
IPOPT_FIRST_ROUND = {"tol": 1e-6, "mu_init": 1e-3}
IPOPT_WARM = {"warm_start_init_point": "yes", "mu_init": 1e-7, "warm_start_bound_push": 1e-9,
              "warm_start_mult_bound_push": 1e-9, "warm_start_slack_bound_push": 1e-9}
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
        "time": {"time": 1.0, "energy": 0.0, "jerk": 0.0},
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
    from ..profiles import MAX_PROFILE_TIME

    if duration > MAX_PROFILE_TIME:  # as a profile's: 1e308 s was taken (and a move of 4e6 s reported)
        raise InputError(f"duration: must be at most {MAX_PROFILE_TIME:g} s (as a motion profile's), got {duration:g} s")
    return float(duration)


def _check_jerk_max(jerk_max):
    if jerk_max is None:
        return None
    if isinstance(jerk_max, bool) or not isinstance(jerk_max, numbers.Real) or not math.isfinite(jerk_max) \
            or jerk_max <= 0:
        raise InputError(f"jerk_max: must be a finite number > 0 m/s^3, got {jerk_max!r}")
    return float(jerk_max)


def prepare(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
            intervals: int = 100, duration: float | None = None, jerk_max: float | None = None,
            model: str = "equivalent", friction: bool = True, end_arm_speed: float | None = None,
            weights: dict | None = None, **limit_overrides) -> dict | OptimalMove:
    """The checked arguments of a move of ``objective`` (a dict), with ``base``, the minimum-time
    move of the equivalent model without a jerk limit (a feasibility test, the scale of the terms,
    a warm start); or the result already where the move is infeasible."""
    moment = check_moment(moment)
    if model not in ("equivalent", "multibody"):
        raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")
    limits = resolve_limits(hand, limits, limit_overrides)
    N = check_intervals(intervals, "multibody" if model == "multibody" else "time")
    jerk_max = _check_jerk_max(jerk_max)
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    w = objective_weights(objective, weights)
    if w["time"] > 0 and duration is not None:
        raise InputError("duration: not with an objective that weighs the time (the duration is what it minimizes)")
    if w["time"] == 0:
        duration = _check_duration(duration, objective)
    t0 = _time.perf_counter()
    from .dispatch import minimum_time

    base = minimum_time(hand, s_from, s_to, limits, moment, N, end_arm_speed)
    if base.status == "infeasible":
        return OptimalMove(**{**base.__dict__, "objective": objective, "model": model, "friction": bool(friction)})
    if w["time"] == 0 and duration < base.duration * (1 - 1e-9):
        return failed(hand, "infeasible",
                      f"duration {duration:g} s is shorter than the minimum time {base.duration:.6g} s under these limits",
                      limits, t0, moment, objective, model=model, friction=bool(friction))
    return dict(moment=moment, limits=limits, N=N, jerk_max=jerk_max, s_from=s_from, s_to=s_to, sigma=sigma,
                weights=w, duration=duration, base=base, t0=t0, model=model, friction=bool(friction),
                end_arm_speed=end_arm_speed)


def time_domain(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                intervals: int = 100, duration: float | None = None, jerk_max: float | None = None,
                model: str = "equivalent", friction: bool = True, end_arm_speed: float | None = None,
                weights: dict | None = None, tilt_deg: float = 0.0, start_speed: float = 0.0,
                start_accel: float = 0.0, **limit_overrides) -> OptimalMove:
    """A move posed over time, constant jerk per interval (see the module docstring).

    ``start_speed`` (m/s) and ``start_accel`` (m/s^2): a moving start (sdot and sddot at s_from;
    the cross-check of the compiled jerk-limited planner's re-planning).

    ``objective``: ``time`` (free duration), ``energy`` or ``jerk`` (``duration`` in s required),
    ``mix`` (``weights``); ``model``: ``equivalent`` or ``multibody`` (with joint friction unless
    ``friction=False``); ``jerk_max`` (m/s^3) limits the jerk. ``tilt_deg`` (the deck's heel, deg;
    the multibody model: every link's weight in its Newton-Euler equations, the claws' runs averaged,
    :func:`pipeclamp.gravity.multibody_parameter_sets`; the equivalent model takes a heel as a moment
    table, :func:`pipeclamp.gravity.heel_moment_table`, which :func:`pipeclamp.optimize.optimize` makes).
    """
    from ..gravity import check_tilt, heel_moment_table

    tilt = check_tilt(tilt_deg)
    if tilt and model != "multibody":
        raise InputError("tilt_deg: the equivalent model takes a heel as a moment table on phi1 (pipeclamp.gravity."
                         "heel_moment_table, as optimize() passes it)")
    user = check_moment(moment)
    # the equivalent model's warm starts take the heel as a moment table
    a = prepare(hand, objective, s_from, s_to, limits, heel_moment_table(hand, tilt, user) if tilt else user, intervals,
                duration, jerk_max, model, friction, end_arm_speed, weights, **limit_overrides)
    if isinstance(a, OptimalMove):
        return OptimalMove(**{**a.__dict__, "_moment": user, "tilt_deg": tilt}) if tilt else a
    args = (hand, model, a["friction"], user if tilt else a["moment"], a["N"], a["s_from"], a["s_to"], a["sigma"],
            a["limits"], a["jerk_max"], end_speed(hand, a["s_to"], end_arm_speed), a["base"], a["duration"])
    problem = Problem(*args, tilt=tilt, start=(float(start_speed), float(start_accel)))
    guess = None
    if model == "multibody":
        # warm start from the equivalent model's move of the same objective
        guess, _ = Problem(hand, "equivalent", a["friction"], a["moment"], *args[4:]).solve_objective(objective,
                                                                                                     a["weights"])
    sol, stats = problem.solve_objective(objective, a["weights"], guess)
    return with_violations(problem.move(objective, sol, stats, a["weights"], a["t0"]))


class Problem:
    """One time-domain problem: the data of the move, and its solves."""

    def __init__(self, hand, model, friction, moment, N, s_from, s_to, sigma, limits, jerk_max, v_end, base,
                 duration, tilt: float = 0.0, start: tuple = (0.0, 0.0)):
        self.hand, self.model, self.friction, self.moment = hand, model, bool(friction), moment
        self.tilt = tilt  # the multibody model's heel, deg (its gravity parameters)
        self.start = start  # sdot and sddot at s_from (m/s, m/s^2)
        self.N, self.s_from, self.s_to, self.sigma = N, s_from, s_to, sigma
        self.limits, self.jerk_max, self.v_end = limits, jerk_max, v_end
        self.base, self.duration = base, duration
        self.frac = np.diff(cosine_nodes(N))
        self.t_ref = base.duration if duration is None else duration
        self.e_ref = max(1e-12, float(np.sum(np.abs(base.force * base.sdot)[:-1] * np.diff(base.t))))
        self.j_ref = max(1e-300, jerk_scale(s_from, s_to, base.duration))

    # ---- parameters ---------------------------------------------------------------------
    def _common(self, weights, scales) -> dict:
        lim = self.limits
        amax = lim.accel_max if lim.accel_max is not None else _INF
        jmax = self.jerk_max if self.jerk_max is not None else _INF
        return {
            "stroke": np.array(self.hand.stroke, dtype=float),
            "ends": np.array([self.s_from, self.s_to, self.v_end, *self.start]),
            "limits": np.array([lim.force_min, lim.force_max, lim.speed_min, lim.speed_max, amax, jmax]),
            "frac": self.frac, "duration": np.array([self.duration if self.duration is not None else 0.0]),
            "tbounds": np.array([0.2 * self.base.duration, 50.0 * self.base.duration]),
            "weights": np.array([weights["time"], weights["energy"], weights["jerk"]]),
            "scales": np.array(scales, dtype=float),
        }

    def _multibody_params(self) -> dict:
        from ..functions import multibody_function
        from ..gravity import multibody_parameter_sets
        from ..params import parameter_vector

        mb, names = multibody_function(self.hand.loop)
        pm = parameter_vector(self.hand, names)
        if not self.friction:
            for k in ("mu_static", "mu_dynamic"):
                pm[names.index(("hand", k))] = 0.0
        if isinstance(self.moment, tuple):
            grid = np.linspace(self.hand.stroke[0], self.hand.stroke[1], MOMENT_GRID)
            mvals = moment_values(self.hand, self.moment, grid)
        else:
            mvals = np.array([self.moment])
        # the claws' parameter vectors as columns under a heel (the hand's force is their runs' mean)
        return {"model": np.column_stack(multibody_parameter_sets(self.hand, pm, names, self.tilt)), "moment": mvals}

    def points(self, sol) -> np.ndarray:
        """s at the nodes, then at the first and the second Gauss-Lobatto point of every interval."""
        X = np.asarray(sol["X"], dtype=float)
        J = np.asarray(sol["J"], dtype=float).ravel()
        T = float(sol["T"]) if self.duration is None else self.duration
        h = T * self.frac
        out = [X[0]]
        for tau in LOBATTO:
            d = tau * h
            out.append(X[0, :-1] + X[1, :-1] * d + X[2, :-1] * d**2 / 2 + J * d**3 / 6)
        return np.concatenate(out)

    def linearized(self, s: np.ndarray) -> np.ndarray:
        """Rows m0, m1, c0, c1, d0, d1: the coefficients and their slopes (per m) at s, from the
        compiled geometry (slopes by central differences, one-sided at the stroke's ends)."""
        lo, hi = self.hand.stroke
        s = np.clip(s, lo, hi)
        step = 1e-6 * (hi - lo)
        sp_, sm_ = np.minimum(s + step, hi), np.maximum(s - step, lo)
        f0 = np.array(coefficients(self.hand, s, self.moment))
        fp = np.array(coefficients(self.hand, sp_, self.moment))
        fm = np.array(coefficients(self.hand, sm_, self.moment))
        slope = (fp - fm) / (sp_ - sm_)
        return np.vstack([f0[0], slope[0], f0[1], slope[1], f0[2], slope[2], s])

    # ---- solving ------------------------------------------------------------------------
    def solve_objective(self, objective, w, guess=None):
        """Solve for ``objective`` with weights ``w``; (solution dict, stats). The energy objective
        takes two solves: the least energy, then the tie-breaker (see the module docstring); so
        does the minimum time with a jerk limit: once more with nodes at the jerk's switches."""
        free_time = w["time"] > 0
        x0 = guess if guess is not None else self.initial_guess(1.2 * self.base.duration if free_time else self.duration)
        scales = (self.t_ref, self.e_ref, self.j_ref)
        sol, stats = self.solve(w, scales, x0)
        j1 = float(np.asarray(sol["jerk"]).ravel()[0])
        if objective == "energy" and stats["success"]:
            e1 = float(np.asarray(sol["energy"]).ravel()[0])
            if e1 > 0 and j1 > 0:
                sol2, stats2 = self.solve({"time": 0.0, "energy": 1.0, "jerk": ENERGY_SLACK}, (self.t_ref, e1, j1), sol)
                if stats2["success"]:
                    sol, stats = sol2, stats2
        if self.jerk_max is not None and objective == "time":
            # the optimum switches the jerk between its bounds at instants of its own; inside an
            # interval they blur the acceleration's peak by up to jerk_max * h / 2: move the nearest
            # node to each switch (the grid is a parameter) and solve again
            for _ in range(SWITCH_ROUNDS):
                if not stats["success"] or not self.move_nodes_to_switches(sol, w):
                    break
                sol2, stats2 = self.solve(w, scales, sol)
                if not stats2["success"]:
                    break
                sol, stats = sol2, stats2
        return sol, stats

    def move_nodes_to_switches(self, sol, w) -> bool:
        """Move the node nearest to each instant where the solution's jerk switches inside an
        interval onto it (self.frac changes); False if there is none to move."""
        J = np.asarray(sol["J"], dtype=float).ravel()
        T = float(sol["T"]) if w["time"] > 0 else float(self.duration)
        t = T * np.concatenate([[0.0], np.cumsum(self.frac)])
        moved = False
        for k in range(1, self.N - 1):
            ja, jk, jb = J[k - 1], J[k], J[k + 1]
            if abs(ja - jb) <= 1e-6 * self.jerk_max or not (min(ja, jb) < jk < max(ja, jb)):
                continue
            h = t[k + 1] - t[k]
            tau = h * (jk - jb) / (ja - jb)  # ja over [0, tau], jb after: the same change of acceleration
            ts = t[k] + tau
            i = k if tau < 0.5 * h else k + 1
            if 0 < i < self.N and t[i - 1] < ts < t[i + 1] and abs(t[i] - ts) > 1e-9 * T:
                t[i] = ts
                moved = True
        if moved:
            self.frac = np.diff(t) / T
        return moved

    def solve(self, w, scales, x0):
        """One solve (for the equivalent model, the rounds of linearization)."""
        free_time = w["time"] > 0
        with_energy = w["energy"] > 0
        table = isinstance(self.moment, tuple)
        jl = self.jerk_max is not None
        p = self._common(w, scales)
        if self.model == "multibody":
            mp = self._multibody_params()
            solver = _solver(self.hand, "multibody", self.N, free_time, with_energy, table, jerk_limited=jl,
                             runs=mp["model"].shape[1])
            return _call(solver, x0, {**p, **mp})
        cold = _solver(None, "equivalent", self.N, free_time, with_energy, False, jerk_limited=jl)
        warm = _solver(None, "equivalent", self.N, free_time, with_energy, False, warm=True, jerk_limited=jl)
        s_ref = self.points(x0)
        coef = self.linearized(s_ref)
        sol, stats = x0, {"success": False, "return_status": "not solved"}
        for _ in range(LINEAR_ROUNDS):
            # from a solution of the same structure: warm-started with its multipliers
            solver = warm if "lam" in sol and np.size(sol["lam"]) == warm.size1_in("lam0") else cold
            sol, stats = _call(solver, sol, {**p, "coef": coef})
            if not stats["success"] and solver is warm:
                sol, stats = _call(cold, sol, {**p, "coef": coef})
            if not stats["success"]:
                break
            # the linearization's error at the solution's trajectory (a posteriori): done where the
            # coefficients there differ from their linearization by less than LINEAR_TOLERANCE
            s_new = self.points(sol)
            coef_new = self.linearized(s_new)
            ds = s_new - coef[6]
            err = 0.0
            for i in (0, 2, 4):
                lin = coef[i] + coef[i + 1] * ds
                err = max(err, float(np.max(np.abs(coef_new[i] - lin))) / max(float(np.max(np.abs(coef_new[i]))), 1e-300))
            coef = coef_new
            # done at the fixed point, polished by a warm start (the cold solve stops at a looser tolerance)
            if err <= LINEAR_TOLERANCE and solver is warm:
                break
        return sol, stats

    def initial_guess(self, T):
        """A rest-to-rest move of duration T: the quintic (the least-jerk move without limits) if its
        peak speed, 1.875 D/T, is within the speed limit; else a cruise at 95 % of the speed limit,
        reached and left by smoothstep speed ramps (3u^2 - 2u^3) of equal length."""
        tau = cosine_nodes(self.N)
        D = self.s_to - self.s_from
        sg = 1.0 if D > 0 else -1.0
        vcap = self.limits.speed_max if sg > 0 else -self.limits.speed_min
        t = T * tau
        if 1.875 * abs(D) / T <= GUESS_SPEED * vcap:
            s = self.s_from + D * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
            v = D * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
            a = D * (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
        else:
            # ramps of ta each way, cruise at vc: D = vc * (T - ta)
            ta = min(max(T - abs(D) / (GUESS_SPEED * vcap), 1e-3 * T), 0.5 * T)
            vc = abs(D) / (T - ta)

            def ramp(tt):
                u = np.clip(tt / ta, 0.0, 1.0)
                dist = np.where(tt <= ta, vc * ta * (u**3 - 0.5 * u**4), vc * (0.5 * ta + (tt - ta)))
                return dist, vc * (3 * u**2 - 2 * u**3), np.where(tt <= ta, 6 * vc * (u - u**2) / ta, 0.0)

            up, down = ramp(t), ramp(T - t)
            first = t <= 0.5 * T
            s = self.s_from + sg * np.where(first, up[0], abs(D) - down[0])
            v = sg * np.where(first, up[1], down[1])
            a = sg * np.where(first, up[2], -down[2])
        J = np.diff(a) / np.diff(t)
        return {"X": np.vstack([s, v, a]), "J": J, "T": T}

    def move(self, objective, sol, stats, w, t0) -> OptimalMove:
        status, message = ("optimal", "solved") if stats["success"] else \
            ("failed", solver_failure(stats.get("return_status", "?")))
        X = np.asarray(sol["X"])
        J = np.asarray(sol["J"]).ravel()
        T = float(sol["T"]) if w["time"] > 0 else float(self.duration)
        t = T * np.concatenate([[0.0], np.cumsum(self.frac)])
        t[-1] = T
        s = np.clip(X[0], *self.hand.stroke)
        st = self.hand.state(s, X[1], X[2], moment_values(self.hand, self.moment, s), model=self.model,
                             friction=self.friction, tilt_deg=self.tilt)
        move = OptimalMove(self.hand.name, objective, status, message, T, math.nan, t, X[0], X[1], X[2],
                           np.asarray(st.force, dtype=float), _time.perf_counter() - t0, self.limits, {}, self.hand,
                           self.moment, self.model, self.friction, J, jerk_max=self.jerk_max, tilt_deg=self.tilt)
        terms = {"time": T, "jerk": float(np.sum(J**2 * np.diff(t)))}
        if objective in ("energy", "mix"):
            terms["energy"] = move_energy(move, ENERGY_REFINE)
        if objective == "mix":
            value = w["time"] * T / self.base.duration + w["energy"] * terms["energy"] / self.e_ref \
                + w["jerk"] * terms["jerk"] / self.j_ref
        else:
            value = terms[objective]
        return OptimalMove(**{**move.__dict__, "objective_value": float(value), "solve_time": _time.perf_counter() - t0})


def move_energy(move: OptimalMove, refine: int = ENERGY_REFINE) -> float:
    """The hydraulic energy (J) of ``move``: the integral of F*sdot where positive, by the trapezoid
    on the simulator's samples, ``refine`` sub-intervals in every interval, each interval on its
    own (the force jumps at a node where the acceleration does)."""
    t, s, v, a = move.sample_intervals(refine)
    c = move.simulate_samples(t.ravel(), s.ravel(), v.ravel(), a.ravel()).columns()
    p = np.maximum(c["force"] * c["sdot"], 0.0).reshape(t.shape)
    return float(np.sum(0.5 * (p[:, 1:] + p[:, :-1]) * np.diff(t, axis=1)))


def _call(solver: ca.Function, x0: dict, p: dict):
    X0 = np.asarray(x0["X"], dtype=float)
    n_e = solver.size_in("e0")[0]
    e0 = np.asarray(x0.get("e", np.zeros(0)), dtype=float).ravel()
    if e0.size != n_e:
        e0 = np.full(n_e, 1e-3)
    T0 = x0.get("T")
    args = {"X0": X0, "T0": float(T0) if T0 is not None else 1.0, "e0": e0, **p}
    if "lam0" in solver.name_in():
        args["lam0"] = np.asarray(x0["lam"], dtype=float).ravel()
    args = {k: v for k, v in args.items() if k in solver.name_in()}
    res = solver(**args)
    stats = dict(solver.stats())
    stats["success"] = bool(stats.get("success", False))
    out = {k: np.asarray(v) for k, v in res.items()}
    out["T"] = float(np.asarray(res["T"]).ravel()[0])
    return out, stats


_SOLVERS: dict = {}


def _solver(hand, model: str, N: int, free_time: bool, with_energy: bool, moment_table: bool,
            warm: bool = False, jerk_limited: bool = True, runs: int = 1) -> ca.Function:
    """The time-domain NLP of this structure as a reusable CasADi Function (built once): the
    equivalent model's (coefficients linearized, as parameters; any hand) or the multibody model's
    of the hand's loop type; ``warm``: the variant that starts from a solution and its multipliers
    (``lam0``), for the rounds of linearization; ``jerk_limited``: with the jerk's bounds.

    The unknowns are s, sdot, sddot at the nodes (the jerk of an interval is the change of sddot
    over it divided by its length, so it is no unknown of its own), the duration if free, and the
    epigraph of the positive power; bounds on single unknowns are IPOPT's variable bounds. ``runs``: the
    multibody model's parameter vectors (columns of ``model``: the claws' under a heel), whose forces'
    mean is the hand's."""
    key = (model, N, free_time, with_energy, warm, jerk_limited) + (
        (hand.loop.name, hand.loop.digest, moment_table, runs) if model == "multibody" else ())
    if key in _SOLVERS:
        return _SOLVERS[key]
    opti = ca.Opti()
    X = opti.variable(3, N + 1)  # s, sdot, sddot at the nodes
    dims = [("stroke", 2), ("ends", 5), ("limits", 6), ("frac", N), ("duration", 1), ("tbounds", 2), ("weights", 3),
            ("scales", 3)]
    if model == "multibody":
        from ..functions import multibody_function

        mb, names = multibody_function(hand.loop)
        dims += [("model", (len(names), runs)), ("moment", MOMENT_GRID if moment_table else 1)]
    else:
        dims += [("coef", (7, 3 * N + 1))]
    P = {k: opti.parameter(*(n if isinstance(n, tuple) else (n,))) for k, n in dims}
    T = opti.variable() if free_time else P["duration"]
    fmin, fmax, vmin, vmax, amax, jmax = (P["limits"][i] for i in range(6))
    h = T * P["frac"]
    hT = h.T
    S, V, A = X[0, :], X[1, :], X[2, :]
    dA = A[1:] - A[:-1]
    J = (dA / hT).T  # the jerk of every interval
    # exact integration of a constant-jerk interval
    opti.subject_to(S[1:] == S[:-1] + V[:-1] * hT + hT**2 * (2 * A[:-1] + A[1:]) / 6)
    opti.subject_to(V[1:] == V[:-1] + hT * (A[:-1] + A[1:]) / 2)
    s_from, s_to, v_end = P["ends"][0], P["ends"][1], P["ends"][2]
    opti.subject_to(X[0, 0] == s_from)
    opti.subject_to(X[1, 0] == P["ends"][3])  # the start's speed and acceleration
    opti.subject_to(X[2, 0] == P["ends"][4])
    opti.subject_to(X[0, N] == s_to)
    opti.subject_to(opti.bounded(-v_end, X[1, N], v_end))
    opti.subject_to(X[2, N] == 0)
    opti.subject_to(opti.bounded(P["stroke"][0], S, P["stroke"][1]))
    opti.subject_to(opti.bounded(vmin, V, vmax))
    opti.subject_to(opti.bounded(-amax, A, amax))
    if jerk_limited:
        opti.subject_to(opti.bounded(-jmax, J, jmax))
    # the nodes, then the two Gauss-Lobatto points of every interval
    pts = [(S, V, A)]
    for tau in LOBATTO:
        pts.append((S[:-1] + V[:-1] * tau * hT + hT**2 * (A[:-1] * tau**2 / 2 + dA * tau**3 / 6),
                    V[:-1] + hT * (A[:-1] * tau + dA * tau**2 / 2),
                    A[:-1] + dA * tau))
    if model == "multibody" and moment_table:
        table = ca.interpolant("moment", "linear", [np.linspace(0.0, 1.0, MOMENT_GRID)], 1, {})

    def force_at(i, sv, vv, av):
        if model == "multibody":
            if moment_table:
                u = (sv - P["stroke"][0]) / (P["stroke"][1] - P["stroke"][0])
                Mv = ca.horzcat(*[table(u[j], P["moment"]) for j in range(sv.numel())])
            else:
                Mv = P["moment"][0]
            f = [mb(s=sv, sdot=vv, sddot=av, moment=Mv, params=P["model"][:, k])["force_multibody"] for k in range(runs)]
            return f[0] if runs == 1 else sum(f) / runs
        lo, hi = (0, N + 1) if i == 0 else (N + 1 + (i - 1) * N, N + 1 + i * N)
        C = P["coef"][:, lo:hi]
        ds = sv - C[6, :]
        return (C[0, :] + C[1, :] * ds) * av + (C[2, :] + C[3, :] * ds) * vv**2 + C[4, :] + C[5, :] * ds

    forces = []
    for i, (sv, vv, av) in enumerate(pts):
        if i > 0:
            opti.subject_to(opti.bounded(vmin, vv, vmax))
        f = force_at(i, sv, vv, av)
        forces.append(f)
        opti.subject_to(opti.bounded(fmin, f, fmax))
    jerk_cost = ca.sum2(dA**2 / hT)
    wt, we, wj = P["weights"][0], P["weights"][1], P["weights"][2]
    t_ref, e_ref, j_ref = P["scales"][0], P["scales"][1], P["scales"][2]
    obj = wt * T / t_ref + wj * jerk_cost / j_ref
    e = opti.variable(3 * N + 1 if with_energy else 1)
    energy = ca.MX(0)
    if with_energy:
        # epigraph of the positive power at the nodes (e[0..N]) and the two interior points
        segs = (e[: N + 1], e[N + 1: 2 * N + 1], e[2 * N + 1:])
        for seg, f, (_, vv, _) in zip(segs, forces, pts):
            opti.subject_to(seg >= 0)
            opti.subject_to(seg - (f * vv).T >= 0)
        w0, w1, w2, w3 = LOBATTO_WEIGHTS
        energy = ca.dot(h, w0 * segs[0][:-1] + w1 * segs[1] + w2 * segs[2] + w3 * segs[0][1:])
        obj = obj + we * energy / e_ref
    else:
        opti.subject_to(e == 0)  # a placeholder: one variable, so that every structure has the same inputs
    if free_time:
        opti.subject_to(opti.bounded(P["tbounds"][0], T, P["tbounds"][1]))
    opti.minimize(obj)
    ipopt = dict(IPOPT_OPTIONS)
    if warm:
        ipopt.update(IPOPT_WARM)
    elif model == "equivalent":
        ipopt.update(IPOPT_FIRST_ROUND)
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False, "detect_simple_bounds": True},
                ipopt)
    names = [k for k, _ in dims]
    T_out = T if free_time else P["duration"]
    ins = [X, e] + ([T] if free_time else []) + ([opti.lam_g] if warm else []) + [P[k] for k in names]
    in_names = ["X0", "e0"] + (["T0"] if free_time else []) + (["lam0"] if warm else []) + names
    f = opti.to_function(f"time_domain_{model}_{N}{'_warm' if warm else ''}", ins,
                         [X, J, e, T_out, energy, jerk_cost, opti.lam_g], in_names,
                         ["X", "J", "e", "T", "energy", "jerk", "lam"])
    _SOLVERS[key] = f
    return f
