"""Optimal cylinder motion: the minimum-time point-to-point move of one hand.

The move goes from s0 to s1 (m), at rest at both ends, under the limits :class:`Limits`: the
cylinder force within [force_min, force_max] (N; by default the supply pressure on the bore, or
on the annulus when retracting, less the return pressure on the other side), the piston speed
within the pump-flow limits (flow / bore area extending, flow / annulus area retracting), an
optional acceleration limit, the stroke, and a moment M on the arms (Eq. 9's: a generalized force
-M on phi1; in the reference hands M < 0 resists the closing).

Formulation, and why. The move is monotone, so it is posed over the stroke instead of over time
(:func:`minimum_time`): with w = |sdot| and x = w**2 as the unknown function of the distance
travelled xi, the equivalent model's force is linear in x and dx/dxi,

    F = sigma * m_eq(s) * x'/2 + c(s) * x + claws * M * g(s),   s = s0 + sigma * xi,

with m_eq = claws*J1*g**2 + m_rod, c = claws*J1*g*g', g = dphi1/ds (known numbers at each node,
since s is the independent variable), and the time is T = integral dxi / sqrt(x). On N intervals
(nodes clustered toward both ends, where the speed changes fastest) with x linear in xi (constant
acceleration in each interval) the time of an interval is exactly
2*dxi / (sqrt(x_i) + sqrt(x_i+1)): convex in x, under linear constraints, so IPOPT (through
CasADi's Opti) finds the global optimum. It is solved in b = sqrt(x) (b >= 0), which keeps the
objective smooth at the rest ends, warm-started from a trapezoidal profile; the problem is built
once per number of intervals as a CasADi Function with the model's coefficients as parameters
(``expand=True``) and reused, so repeated solves (a sequence, a sweep) pay only the solve.

Every result is checked by the simulator on a grid ten times finer (``violation``: the largest
relative violation of each limit); one that violates a limit by more than 0.5 % is not
``optimal``. :func:`phase_plane_minimum_time` is an independent time-optimal method (maximum
acceleration forward from the start, maximum deceleration backward from the end, the lower
envelope of the two and of the speed limit) against which the tests compare.

The energy and jerk objectives, any move with a jerk limit and the multibody model are posed over
time instead (:func:`time_domain`): N intervals of constant jerk (their lengths clustered toward
both ends), exact integration of s, sdot, sddot across
each, the force at every node from the generated velocity ratio, the duration fixed (energy, jerk)
or free (time). The energy is the hydraulic energy the pump delivers, the integral of F*sdot where
it is positive: a cylinder does not give energy back to the supply when the load drives it (the
valve throttles it), so the negative part is lost, not credited; a small jerk term (relative weight
1e-6) makes the otherwise flat optimum unique.

The moment may be a constant or a table against phi1. :func:`sequence` composes the three hands'
minimum-time moves into the clamping sequence. ``end_arm_speed`` bounds the arm's angular speed at
the end of a move (a gentle contact with the pipe) instead of bringing it to rest; ``pipe`` (a
catalogue name or an outside diameter in m) ends the move where the claws touch that pipe (its
contact stroke, :func:`pipeclamp.contact.contact`) and reports the arm's speed there.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from dataclasses import asdict, dataclass, field

import casadi as ca
import numpy as np

from .errors import InputError

#: A result violating a limit by more than this (relative) is not optimal.
VIOLATION_TOLERANCE = 5e-3
#: Most intervals of a problem (its time and memory budget): over the stroke, over time, multibody.
MAX_INTERVALS = {"stroke": 20_000, "time": 1_000, "multibody": 400}


#: IPOPT's return statuses, in the user's words: what happened and what to try.
_SOLVER_STATUS = {
    "Infeasible_Problem_Detected": "the solver found no move within the limits on this grid; loosen a limit or give "
                                   "more --intervals",
    "Maximum_Iterations_Exceeded": "the solver did not converge within its iteration limit; try other --intervals "
                                   "or looser limits",
    "Restoration_Failed": "the solver lost feasibility; try other --intervals or looser limits",
    "Search_Direction_Becomes_Too_Small": "the solver stalled; try other --intervals",
    "Error_In_Step_Computation": "the solver stalled on a singular step; try other --intervals",
    "Diverging_Iterates": "the solver diverged; check that the limits are consistent",
    "Invalid_Number_Detected": "the model gave a number that is not finite along the way; check the limits and moment",
}


def solver_failure(status: str) -> str:
    """One line for the user from IPOPT's return status: what happened and what to try."""
    return _SOLVER_STATUS.get(status, f"the solver stopped without a solution ({status}); try other --intervals "
                                      "or looser limits")


def _return_status(exc: Exception) -> str:
    text = str(exc)
    marker = "return_status is '"
    if marker in text:
        return text.split(marker, 1)[1].split("'", 1)[0]
    return "unknown"


def _intervals(intervals, kind: str) -> int:
    """``intervals`` checked: a whole number from 2 to the budget of the problem ``kind``."""
    top = MAX_INTERVALS[kind]
    if isinstance(intervals, bool) or not isinstance(intervals, numbers.Integral) or not 2 <= intervals <= top:
        raise InputError(f"intervals: must be a whole number from 2 to {top} for this problem, got {intervals!r}")
    return int(intervals)


@dataclass(frozen=True)
class Limits:
    """Limits of a move, SI: force_max (N, > 0, extending), force_min (N, < 0, retracting),
    speed_max (m/s, > 0), speed_min (m/s, < 0), accel_max (m/s^2, > 0, or None)."""

    force_max: float
    force_min: float
    speed_max: float
    speed_min: float
    accel_max: float | None = None

    def as_dict(self) -> dict:
        d = asdict(self)
        units = {"force_max": "N", "force_min": "N", "speed_max": "m/s", "speed_min": "m/s", "accel_max": "m/s^2"}
        return {k: {"value": v, "unit": units[k]} for k, v in d.items()}


def default_limits(hand, design_hydraulics) -> Limits:
    """Force limits from the supply and return pressures and the cylinder's areas; speed limits from
    the pump flow."""
    ps, pr = design_hydraulics.supply_pressure, design_hydraulics.return_pressure
    cyl = hand.cylinder
    fmax = ps * cyl.bore_area - pr * cyl.annulus_area
    fmin = -(ps * cyl.annulus_area - pr * cyl.bore_area)
    q = hand.flow
    if q is None:
        raise InputError(f"hands.{hand.name}: no pump_flow and no table1 to infer it from; give pump_flow (m^3/s)")
    return Limits(fmax, fmin, q / cyl.bore_area, -q / cyl.annulus_area)


def limits_with(base: Limits, **overrides) -> Limits:
    """``base`` with the given fields replaced; each checked for sign and finiteness."""
    vals = asdict(base)
    for k, v in overrides.items():
        if v is not None:
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise InputError(f"{k}: must be a number, got {v!r}")
            vals[k] = float(v)
    checks = {"force_max": 1, "force_min": -1, "speed_max": 1, "speed_min": -1, "accel_max": 1}
    units = {"force_max": "N", "force_min": "N", "speed_max": "m/s", "speed_min": "m/s", "accel_max": "m/s^2"}
    for k, sign in checks.items():
        v = vals[k]
        if v is None:
            continue
        if not math.isfinite(v) or v * sign <= 0:
            rel = "> 0" if sign > 0 else "< 0"
            raise InputError(f"{k}: must be a finite number {rel} {units[k]}, got {v:g}")
    return Limits(**vals)


@dataclass(frozen=True)
class OptimalMove:
    """The result of an optimal-motion problem (SI units; arrays on the solution's nodes)."""

    hand: str
    objective: str
    status: str  # "optimal", "infeasible", "failed"
    message: str
    duration: float  # s
    objective_value: float
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    force: np.ndarray
    solve_time: float  # s
    limits: Limits
    violation: dict = field(default_factory=dict)
    _hand_obj: object = field(default=None, repr=False, compare=False)
    _moment: object = 0.0
    model: str = "equivalent"
    friction: bool = True
    #: jerk in each interval (m/s^3) for time-domain solutions; None where the acceleration is
    #: constant in each interval (the over-the-stroke minimum-time solution)
    jerk: np.ndarray | None = None
    #: with a pipe: where the move meets it (pipe, pipe_od, s_contact in m, the arm's and the
    #: piston's speed there in rad/s and m/s)
    contact: dict | None = None

    def sample(self, refine: int = 10):
        """(t, s, sdot, sddot) on a grid ``refine`` times finer, exact for constant acceleration per interval."""
        ts, ss, vs, as_ = [], [], [], []
        for i in range(len(self.t) - 1):
            tau = np.linspace(0.0, self.t[i + 1] - self.t[i], refine, endpoint=False)
            a = self.sddot[i]
            j = 0.0 if self.jerk is None else self.jerk[i]
            ts.append(self.t[i] + tau)
            ss.append(self.s[i] + self.sdot[i] * tau + 0.5 * a * tau**2 + j * tau**3 / 6)
            vs.append(self.sdot[i] + a * tau + 0.5 * j * tau**2)
            as_.append(a + j * tau)
        ts.append([self.t[-1]])
        ss.append([self.s[-1]])
        vs.append([self.sdot[-1]])
        as_.append([self.sddot[-1]])
        return tuple(np.concatenate(x) for x in (ts, ss, vs, as_))

    def simulate(self, refine: int = 10):
        """The move through the simulator (inverse dynamics) on a grid ``refine`` times finer."""
        from .profiles import Profile
        from .simulate import simulate

        t, s, v, a = self.sample(refine)
        h = self._hand_obj
        s = np.clip(s, *h.stroke)
        return simulate(h, Profile(f"optimal-{self.objective}", t, s, v, a), model=self.model,
                        friction=self.friction, moment=moment_values(h, self._moment, s))

    def as_dict(self) -> dict:
        def num(x):
            return None if not math.isfinite(x) else x

        return {
            "hand": self.hand,
            "status": self.status,
            "message": self.message,
            "objective_name": self.objective,
            "objective": num(self.objective_value),
            "duration": num(self.duration),
            "t": self.t.tolist(),
            "s": self.s.tolist(),
            "sdot": self.sdot.tolist(),
            "sddot": self.sddot.tolist(),
            "force": self.force.tolist(),
            "solve_time": self.solve_time,
            "limits": self.limits.as_dict(),
            "violation": self.violation,
            "contact": self.contact,
        }


def check_moment(moment):
    """A constant moment (N*m) or a table (phi1 values in rad, increasing; moments in N*m)."""
    if isinstance(moment, tuple):
        phi, m = (np.asarray(x, dtype=float) for x in moment)
        if phi.ndim != 1 or phi.shape != m.shape or len(phi) < 2:
            raise InputError("moment table: needs matching phi1 (rad) and moment (N*m) columns with at least 2 rows")
        if not (np.all(np.isfinite(phi)) and np.all(np.isfinite(m))):
            raise InputError("moment table: every phi1 and moment must be a finite number")
        if np.any(np.diff(phi) <= 0):
            raise InputError("moment table: phi1 must increase strictly from row to row")
        return (phi, m)
    if isinstance(moment, bool) or not isinstance(moment, numbers.Real) or not math.isfinite(moment):
        raise InputError(f"moment: must be a finite number in N*m, got {moment!r}")
    return float(moment)


def moment_values(hand, moment, s):
    """The moment (N*m per arm) at piston coordinates s: constant, or the table interpolated at phi1(s)
    (linearly, held at its end values beyond it)."""
    if isinstance(moment, tuple):
        phi, m = moment
        return np.interp(hand.state(np.asarray(s, dtype=float)).phi1, phi, m)
    return np.full(np.shape(s), float(moment))


def _coefficients(hand, s, moment):
    """m_eq, c, moment term at piston coordinates s (the equivalent model: F = m_eq*sddot + c*sdot^2 + d)."""
    st = hand.state(s)
    g, g1 = st.dphi1_ds, st.d2phi1_ds2
    M = moment_values(hand, moment, s)
    return hand.claws * hand.J1 * g * g + hand.m_rod, hand.claws * hand.J1 * g * g1, hand.claws * M * g


def _end_speed(hand, s_to, end_arm_speed) -> float:
    """The piston speed (m/s, >= 0) at which the arm turns at ``end_arm_speed`` (rad/s) at s_to; 0 if None."""
    if end_arm_speed is None:
        return 0.0
    if isinstance(end_arm_speed, bool) or not isinstance(end_arm_speed, numbers.Real) or not math.isfinite(end_arm_speed) \
            or end_arm_speed < 0:
        raise InputError(f"end_arm_speed: must be a finite number >= 0 rad/s, got {end_arm_speed!r}")
    return float(end_arm_speed) / abs(float(hand.state(float(s_to)).dphi1_ds))


def _move_geometry(hand, s_from, s_to):
    s0, s1 = hand.stroke
    s_from = s0 if s_from is None else s_from
    s_to = s1 if s_to is None else s_to
    for label, x in (("from", s_from), ("to", s_to)):
        if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x):
            raise InputError(f"{label}: must be a finite number in m, got {x!r}")
        if not (s0 - 1e-12 <= x <= s1 + 1e-12):
            raise InputError(f"{label}: {float(x)!r} m is outside the stroke of hand '{hand.name}': valid range [{s0:g}, {s1:g}] m")
    s_from, s_to = min(max(s_from, s0), s1), min(max(s_to, s0), s1)
    if s_to == s_from:
        raise InputError(f"from and to are the same point ({s_from:g} m): nothing to move")
    return float(s_from), float(s_to), (1.0 if s_to > s_from else -1.0)


def _accel_bounds(limits: Limits, sigma: float, m, c, d, x):
    """Bounds on the acceleration along the move (w'' = sigma*sddot) at speed^2 x, from the force limits."""
    lo_f, hi_f = limits.force_min, limits.force_max
    a1 = sigma * (hi_f - c * x - d) / m
    a2 = sigma * (lo_f - c * x - d) / m
    up, down = np.maximum(a1, a2), np.minimum(a1, a2)
    if limits.accel_max is not None:
        up = np.minimum(up, limits.accel_max)
        down = np.maximum(down, -limits.accel_max)
    return up, down


def phase_plane_minimum_time(hand, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                             points: int = 20001, end_arm_speed: float | None = None):
    """Independent minimum time (s) of a rest-to-rest move by the phase-plane method.

    Returns (duration, s, speed) on ``points`` nodes: x = speed^2 is the lower envelope of the
    maximum-acceleration curve from the start, the maximum-deceleration curve from the end
    (RK4 in the distance travelled) and the speed limit. ``end_arm_speed`` (rad/s): the end speed
    may be up to the piston speed that turns the arm that fast (else the move ends at rest).
    """
    s_from, s_to, sigma = _move_geometry(hand, s_from, s_to)
    if limits is None:
        if hand.hydraulics is None:
            raise InputError(f"hand '{hand.name}': no hydraulics for the default limits; give limits")
        limits = default_limits(hand, hand.hydraulics)
    D = abs(s_to - s_from)
    xi = np.linspace(0.0, D, points)
    s = s_from + sigma * xi
    m, c, d = (np.asarray(v) for v in _coefficients(hand, s, moment))
    cap = (limits.speed_max if sigma > 0 else -limits.speed_min) ** 2
    mid = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    mm, cm, dm = (np.asarray(v) for v in _coefficients(hand, mid, moment))
    h = xi[1] - xi[0]

    def up(k, x, half=False):
        if half:
            return 2 * _accel_bounds(limits, sigma, mm[k], cm[k], dm[k], x)[0]
        return 2 * _accel_bounds(limits, sigma, m[k], c[k], d[k], x)[0]

    def down(k, x, half=False):
        if half:
            return 2 * _accel_bounds(limits, sigma, mm[k], cm[k], dm[k], x)[1]
        return 2 * _accel_bounds(limits, sigma, m[k], c[k], d[k], x)[1]

    xf = np.zeros(points)
    for k in range(points - 1):  # forward, maximum acceleration
        x = xf[k]
        k1 = up(k, x)
        k2 = up(k, x + 0.5 * h * k1, True)
        k3 = up(k, x + 0.5 * h * k2, True)
        k4 = up(k + 1, x + h * k3)
        xf[k + 1] = min(cap, max(0.0, x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)))
    xb = np.zeros(points)
    xb[-1] = min(cap, _end_speed(hand, s_to, end_arm_speed) ** 2)
    for k in range(points - 1, 0, -1):  # backward from the end, maximum deceleration
        x = xb[k]
        k1 = down(k, x)
        k2 = down(k - 1, x - 0.5 * h * k1, True)
        k3 = down(k - 1, x - 0.5 * h * k2, True)
        k4 = down(k - 1, x - h * k3)
        xb[k - 1] = min(cap, max(0.0, x - h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)))
    x = np.minimum(xf, xb)
    w = np.sqrt(x)
    with np.errstate(divide="ignore"):
        dt = 2 * h / (w[1:] + w[:-1])
    return float(np.sum(dt)), s, sigma * w


OBJECTIVES = ("time", "energy", "jerk", "mix")


def optimize(hand, objective: str = "time", **options) -> OptimalMove:
    """An optimal move: ``time`` (minimum duration), ``energy`` (minimum hydraulic energy, the
    integral of F*sdot where positive, at a given ``duration``), ``jerk`` (minimum integral of
    jerk^2 at a given ``duration``), or ``mix`` with ``weights={"time": ..., "energy": ...,
    "jerk": ...}`` (each term scaled by its size on the minimum-time move, so that weights of one
    order compare like with like; a time weight frees the duration). ``jerk_max`` (m/s^3) limits
    the jerk of any objective."""
    if objective not in OBJECTIVES:
        raise InputError(f"objective: must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    pipe = options.pop("pipe", None)
    if pipe is not None:
        return _to_contact(hand, objective, pipe, options)
    if objective == "time" and options.get("jerk_max") is None and options.get("model", "equivalent") == "equivalent":
        for k in ("jerk_max", "duration", "model", "friction"):
            options.pop(k, None)
        return minimum_time(hand, **options)
    return time_domain(hand, objective, **options)


def _to_contact(hand, objective, pipe, options) -> OptimalMove:
    """The move from ``s_from`` (default the stroke start) to where the claws touch ``pipe``."""
    from .contact.solve import contact as solve_contact

    if options.get("s_to") is not None:
        raise InputError("to: not with a pipe (the move ends where the claws touch it)")
    ct = solve_contact(hand, pipe)
    move = optimize(hand, objective, **{**options, "s_to": ct.s_contact})
    info = {"pipe": ct.pipe.name, "pipe_od": ct.pipe.od, "s_contact": ct.s_contact,
            "arm_speed_at_contact_rad_s": None, "piston_speed_at_contact_m_s": None}
    if move.sdot.size:
        v = float(move.sdot[-1])
        v = 0.0 if abs(v) <= 1e-12 * max(1.0, float(np.max(np.abs(move.sdot)))) else v  # at rest, to rounding
        info.update(piston_speed_at_contact_m_s=v, arm_speed_at_contact_rad_s=abs(v * float(hand.state(ct.s_contact).dphi1_ds)))
    return OptimalMove(**{**move.__dict__, "contact": info})


def minimum_time(hand, s_from=None, s_to=None, limits: Limits | None = None, moment: float = 0.0,
                 intervals: int = 100, end_arm_speed: float | None = None, **limit_overrides) -> OptimalMove:
    """The minimum-time rest-to-rest move (see the module docstring for the formulation).

    ``s_from``, ``s_to``: m (default: the stroke's start and end); ``limits``: a :class:`Limits`
    (default: from the design's hydraulics and the hand's pump flow), and any of its fields given
    by name (``force_max=...``) override it; ``moment``: N*m per arm; ``intervals``: the number
    of intervals over the stroke; ``end_arm_speed`` (rad/s): a bound on the arm's angular speed at
    the end of the move (a gentle contact with the pipe) instead of arriving at rest.
    """
    if limits is None:
        if hand.hydraulics is None:
            raise InputError(f"hand '{hand.name}': no hydraulics for the default limits; give limits")
        limits = default_limits(hand, hand.hydraulics)
    unknown = set(limit_overrides) - {"force_max", "force_min", "speed_max", "speed_min", "accel_max"}
    if unknown:
        raise InputError(f"unknown option '{sorted(unknown)[0]}'")
    limits = limits_with(limits, **limit_overrides)
    intervals = _intervals(intervals, "stroke")
    moment = check_moment(moment)
    s_from, s_to, sigma = _move_geometry(hand, s_from, s_to)
    D = abs(s_to - s_from)
    N = intervals
    # nodes clustered toward both ends (cosine spacing), where the speed changes fastest
    xi = 0.5 * D * (1.0 - np.cos(np.pi * np.arange(N + 1) / N))
    dxi = np.diff(xi)
    mid = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    m, c, d = (np.asarray(v) for v in _coefficients(hand, mid, moment))
    cap = (limits.speed_max if sigma > 0 else -limits.speed_min) ** 2

    infeasible = _check_feasible(hand, limits, sigma, m, c, d, mid)
    t0 = _time.perf_counter()
    if infeasible:
        return _failed(hand, "infeasible", infeasible, limits, t0, moment)

    mn, cn, dn = (np.asarray(v) for v in _coefficients(hand, s_from + sigma * xi, moment))
    v_end = min(_end_speed(hand, s_to, end_arm_speed), math.sqrt(cap))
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
    xv = bv**2
    with np.errstate(divide="ignore"):
        dts = 2 * dxi / (bv[1:] + bv[:-1])
    t = np.concatenate([[0.0], np.cumsum(dts)])
    accv = (xv[1:] - xv[:-1]) / (2 * dxi)
    s = s_from + sigma * xi
    sdot = sigma * bv
    sddot = sigma * np.concatenate([accv, [accv[-1]]])
    fv = sigma * m * accv + c * 0.5 * (xv[1:] + xv[:-1]) + d
    move = OptimalMove(hand.name, "time", status, message, float(t[-1]), float(t[-1]), t, s, sdot, sddot,
                       np.concatenate([fv, [fv[-1]]]), solve_time, limits, {}, hand, moment)
    return _with_violations(move)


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


def _check_feasible(hand, limits, sigma, m, c, d, mid) -> str:
    """Where even the limits' extreme force cannot start (or stop) the move: a one-line reason."""
    up0, _ = _accel_bounds(limits, sigma, m, c, d, 0.0)
    _, down0 = _accel_bounds(limits, sigma, m, c, d, 0.0)
    if np.any(up0 <= 0):
        k = int(np.argmax(up0 <= 0))
        which = "force_max" if sigma > 0 else "force_min"
        return (f"{which} = {getattr(limits, which):g} N cannot overcome the moment at s = {mid[k]:.6g} m "
                f"(it would need {abs(d[k]):.4g} N there)")
    if np.any(down0 >= 0):
        k = int(np.argmax(down0 >= 0))
        which = "force_min" if sigma > 0 else "force_max"
        return (f"{which} = {getattr(limits, which):g} N cannot stop the rod against the moment at s = {mid[k]:.6g} m "
                f"(it would need {abs(d[k]):.4g} N there)")
    return ""


def _failed(hand, status, message, limits, t0, moment, objective: str = "time") -> OptimalMove:
    e = np.zeros(0)
    return OptimalMove(hand.name, objective, status, message, math.nan, math.nan, e, e, e, e, e,
                       _time.perf_counter() - t0, limits, {}, hand, moment)


def _with_violations(move: OptimalMove, jerk_max: float | None = None) -> OptimalMove:
    """Re-evaluate on a grid ten times finer; record the largest relative violation of each limit."""
    run = move.simulate(10)
    c = run.columns()
    lim = move.limits
    v = {
        "force_max": max(0.0, float(np.max(c["force"]) - lim.force_max) / abs(lim.force_max)),
        "force_min": max(0.0, float(lim.force_min - np.min(c["force"])) / abs(lim.force_min)),
        "speed_max": max(0.0, float(np.max(c["sdot"]) - lim.speed_max) / abs(lim.speed_max)),
        "speed_min": max(0.0, float(lim.speed_min - np.min(c["sdot"])) / abs(lim.speed_min)),
    }
    if lim.accel_max is not None:
        v["accel_max"] = max(0.0, float(np.max(np.abs(c["sddot"])) - lim.accel_max) / lim.accel_max)
    if jerk_max is not None and move.jerk is not None:
        v["jerk_max"] = max(0.0, float(np.max(np.abs(move.jerk)) - jerk_max) / jerk_max)
    status, message = move.status, move.message
    worst = max(v, key=v.get)
    if status == "optimal" and v[worst] > VIOLATION_TOLERANCE:
        status = "failed"
        message = f"the solution violates {worst} by {100 * v[worst]:.2f} % on the fine grid"
    return OptimalMove(**{**move.__dict__, "violation": v, "status": status, "message": message})


#: Relative weights of the jerk regularization in the energy and time objectives.
ENERGY_JERK_WEIGHT = 1e-6
TIME_JERK_WEIGHT = 1e-10


def _objective_weights(objective: str, weights: dict | None) -> dict:
    """The weights of the time, energy and jerk terms (each scaled by its size on a reference move)."""
    if objective == "mix":
        if not isinstance(weights, dict) or not weights:
            raise InputError("weights: the mix objective needs weights, e.g. {'time': 1, 'energy': 0.5, 'jerk': 0.1}")
        bad = set(weights) - {"time", "energy", "jerk"}
        if bad:
            raise InputError(f"weights: unknown term '{sorted(bad)[0]}' (terms: time, energy, jerk)")
        out = {k: float(weights.get(k, 0.0)) for k in ("time", "energy", "jerk")}
        if any(not math.isfinite(v) or v < 0 for v in out.values()) or not any(out.values()):
            raise InputError("weights: must be finite, >= 0 and not all 0")
        return out
    if weights is not None:
        raise InputError(f"weights: only with the mix objective, not {objective!r}")
    return {
        "time": {"time": 1.0, "energy": 0.0, "jerk": TIME_JERK_WEIGHT},
        "energy": {"time": 0.0, "energy": 1.0, "jerk": ENERGY_JERK_WEIGHT},
        "jerk": {"time": 0.0, "energy": 0.0, "jerk": 1.0},
    }[objective]


def time_domain(hand, objective: str, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                intervals: int = 100, duration: float | None = None, jerk_max: float | None = None,
                model: str = "equivalent", friction: bool = True, end_arm_speed: float | None = None,
                weights: dict | None = None, **limit_overrides) -> OptimalMove:
    """A rest-to-rest move (sdot = sddot = 0 at both ends) posed over time, constant jerk per interval.

    ``objective``: ``time`` (free duration), ``energy`` or ``jerk`` (``duration`` in s required);
    ``model``: ``equivalent`` or ``multibody`` (with joint friction unless ``friction=False``).
    """
    moment = check_moment(moment)
    if model not in ("equivalent", "multibody"):
        raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")
    if limits is None:
        if hand.hydraulics is None:
            raise InputError(f"hand '{hand.name}': no hydraulics for the default limits; give limits")
        limits = default_limits(hand, hand.hydraulics)
    limits = limits_with(limits, **limit_overrides)
    intervals = _intervals(intervals, "multibody" if model == "multibody" else "time")
    if jerk_max is not None and (not math.isfinite(jerk_max) or jerk_max <= 0):
        raise InputError(f"jerk_max: must be a finite number > 0 m/s^3, got {jerk_max:g}")
    s_from, s_to, sigma = _move_geometry(hand, s_from, s_to)
    t0 = _time.perf_counter()
    # the minimum time without a jerk limit: the reference, a warm start, and a feasibility test
    base = minimum_time(hand, s_from, s_to, limits, moment, max(intervals, 50), end_arm_speed)
    if base.status == "infeasible":
        return OptimalMove(**{**base.__dict__, "objective": objective})
    weights = _objective_weights(objective, weights)
    if weights["time"] > 0 and duration is not None:
        raise InputError("duration: not with an objective that weighs the time (the duration is what it minimizes)")
    if weights["time"] == 0:
        if isinstance(duration, bool) or not isinstance(duration, numbers.Real) or not math.isfinite(duration) \
                or duration <= 0:
            raise InputError(f"duration: the {objective} objective needs a duration > 0 s, got {duration!r}")
        if duration < base.duration * (1 - 1e-9):
            return _failed(hand, "infeasible",
                           f"duration {duration:g} s is shorter than the minimum time {base.duration:.6g} s under these limits",
                           limits, t0, moment, objective)
    N = intervals
    fns = _loop_functions(hand)
    ratio, p = fns
    free_time = weights["time"] > 0
    opti = ca.Opti()
    X = opti.variable(3, N + 1)  # s, sdot, sddot at the nodes
    J = opti.variable(N)
    T = opti.variable() if free_time else duration
    # interval lengths clustered toward both ends (cosine spacing), where the motion changes fastest
    frac = np.diff(0.5 * (1.0 - np.cos(np.pi * np.arange(N + 1) / N)))
    h = T * ca.DM(frac)
    for k in range(N):
        sk, vk, ak, hk = X[0, k], X[1, k], X[2, k], h[k]
        opti.subject_to(X[0, k + 1] == sk + vk * hk + ak * hk**2 / 2 + J[k] * hk**3 / 6)
        opti.subject_to(X[1, k + 1] == vk + ak * hk + J[k] * hk**2 / 2)
        opti.subject_to(X[2, k + 1] == ak + J[k] * hk)
    opti.subject_to(X[:, 0] == ca.vertcat(s_from, 0, 0))
    v_end = _end_speed(hand, s_to, end_arm_speed)
    if v_end > 0:
        opti.subject_to(X[0, N] == s_to)
        opti.subject_to(opti.bounded(-v_end, X[1, N], v_end))
    else:
        opti.subject_to(X[:, N] == ca.vertcat(s_to, 0, 0))
    opti.subject_to(opti.bounded(hand.stroke[0], X[0, :], hand.stroke[1]))
    opti.subject_to(opti.bounded(limits.speed_min, X[1, :], limits.speed_max))
    # the speed also mid-interval (it is quadratic in time inside an interval)
    v_mid = X[1, :-1] + X[2, :-1] * (h.T / 2) + J.T * (h.T**2 / 8)
    opti.subject_to(opti.bounded(limits.speed_min, v_mid, limits.speed_max))
    if limits.accel_max is not None:
        opti.subject_to(opti.bounded(-limits.accel_max, X[2, :], limits.accel_max))
    if jerk_max is not None:
        opti.subject_to(opti.bounded(-jerk_max, J, jerk_max))
    if model == "multibody":
        from .functions import multibody_function
        from .params import parameter_vector

        mb, names = multibody_function(hand.loop)
        pm = parameter_vector(hand, names)
        if not friction:
            for k in ("mu_static", "mu_dynamic"):
                pm[names.index(("hand", k))] = 0.0
    grid = np.linspace(hand.stroke[0], hand.stroke[1], 401)
    moment_of_s = (ca.interpolant("moment", "linear", [grid], moment_values(hand, moment, grid))
                   if isinstance(moment, tuple) else None)

    def force_at(sv, vv, av):
        Mexpr = moment_of_s(sv) if moment_of_s is not None else moment
        if model == "multibody":
            return mb(s=sv, sdot=vv, sddot=av, moment=Mexpr, params=ca.DM(pm))["force_multibody"]
        r = ratio(s=sv, params=p)
        g, g1 = r["dphi1_ds"], r["d2phi1_ds2"]
        c = hand.claws
        return (c * hand.J1 * g**2 + hand.m_rod) * av + c * hand.J1 * g * g1 * vv**2 + c * Mexpr * g

    F = force_at(X[0, :], X[1, :], X[2, :])
    opti.subject_to(opti.bounded(limits.force_min, F, limits.force_max))
    # the force also mid-interval
    hT = h.T
    s_mid = X[0, :-1] + X[1, :-1] * hT / 2 + X[2, :-1] * hT**2 / 8 + J.T * hT**3 / 48
    a_mid = X[2, :-1] + J.T * hT / 2
    opti.subject_to(opti.bounded(limits.force_min, force_at(s_mid, v_mid, a_mid), limits.force_max))
    jerk_cost = ca.dot(J**2, h)
    e = opti.variable(N + 1)  # e >= F*sdot, e >= 0: the hydraulic power
    opti.subject_to(e >= 0)
    opti.subject_to(e >= F.T * X[1, :].T)
    wq = np.zeros(N + 1)  # trapezoidal weights on the nodes, times T
    wq[:-1] += 0.5 * frac
    wq[1:] += 0.5 * frac
    energy = ca.dot(ca.DM(wq), e) * T
    # each term scaled by its size on a reference move, so that the weights compare like with like
    t_ref = base.duration if free_time else duration
    e_ref = max(1e-9, abs(float(np.sum(np.abs(base.force * base.sdot) * np.gradient(base.t)))))
    j_ref = max(1e-300, _jerk_scale(s_from, s_to, t_ref))
    opti.minimize(weights["time"] * T / t_ref + weights["energy"] * energy / e_ref + weights["jerk"] * jerk_cost / j_ref)
    if free_time:
        opti.subject_to(opti.bounded(0.2 * base.duration, T, 50 * base.duration))
        opti.set_initial(T, 1.2 * base.duration)
        T_guess = 1.2 * base.duration
    else:
        T_guess = duration
    # warm start: a smooth cosine move over the guessed duration
    tg = T_guess * 0.5 * (1.0 - np.cos(np.pi * np.arange(N + 1) / N))
    D = s_to - s_from
    w_ = math.pi / T_guess
    opti.set_initial(X[0, :], s_from + D * (1 - np.cos(w_ * tg)) / 2)
    opti.set_initial(X[1, :], D * w_ * np.sin(w_ * tg) / 2)
    opti.set_initial(X[2, :], D * w_**2 * np.cos(w_ * tg) / 2)
    opti.solver("ipopt", {"expand": True, "print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10,
                                                                  "max_iter": 5000})
    try:
        sol = opti.solve()
        val = sol.value
        status, message = "optimal", "solved"
    except RuntimeError as exc:
        val = opti.debug.value
        status, message = "failed", solver_failure(_return_status(exc))
    solve_time = _time.perf_counter() - t0
    Xv = np.asarray(val(X))
    Jv = np.asarray(val(J)).ravel()
    Tv = float(val(T)) if free_time else float(duration)
    Fv = np.asarray(val(F)).ravel()
    t = Tv * 0.5 * (1.0 - np.cos(np.pi * np.arange(N + 1) / N))
    pw = np.maximum(Fv * Xv[1], 0.0)
    terms = {"time": Tv, "energy": float(np.sum(0.5 * (pw[1:] + pw[:-1]) * np.diff(t))),
             "jerk": float(np.sum(Jv**2 * np.diff(t)))}
    if objective == "mix":
        obj = weights["time"] * terms["time"] / t_ref + weights["energy"] * terms["energy"] / e_ref \
            + weights["jerk"] * terms["jerk"] / j_ref
    else:
        obj = terms[objective]
    move = OptimalMove(hand.name, objective, status, message, Tv, obj, t, Xv[0], Xv[1], Xv[2], Fv, solve_time,
                       limits, {}, hand, moment, model, bool(friction), Jv)
    return _with_violations(move, jerk_max)


def _jerk_scale(s_from, s_to, duration) -> float:
    """The jerk cost of a cosine move of the same length and duration (to scale the regularization)."""
    D = abs(s_to - s_from)
    return (D / 2) ** 2 * (math.pi / duration) ** 6 * duration / 2


def _loop_functions(hand):
    from .functions import loop_functions
    from .params import parameter_vector

    fns = loop_functions(hand.loop)
    return fns.role("ratio"), ca.DM(parameter_vector(hand, fns.params))


@dataclass(frozen=True)
class SequenceResult:
    """The clamping sequence: each hand's move, its start time (s) and the total cycle time (s)."""

    moves: tuple[OptimalMove, ...]
    starts: tuple[float, ...]
    overlap: float
    cycle_time: float
    status: str
    message: str

    def as_dict(self) -> dict:
        return {
            "status": self.status,
            "message": self.message,
            "overlap": self.overlap,
            "cycle_time": self.cycle_time if math.isfinite(self.cycle_time) else None,
            "hands": [{**m.as_dict(), "start": st} for m, st in zip(self.moves, self.starts)],
        }


def sequence(design, overlap: float = 0.0, order=("positioning", "adjusting", "master"), **options) -> SequenceResult:
    """The clamping sequence in the paper's order: each hand closes (extends over its stroke) in its
    minimum time, starting when the one before has finished, or ``overlap`` s (>= 0) before.

    Each hand has its own cylinder and pump flow, so their limits do not couple: the cycle is
    shortest when every hand makes its own minimum-time move, and the sequence composes them.
    ``options`` go to every hand's :func:`optimize` (limits by name, ``intervals``, ``moment``).
    """
    if isinstance(overlap, bool) or not isinstance(overlap, (int, float)) or not math.isfinite(overlap) or overlap < 0:
        raise InputError(f"overlap: must be a finite number >= 0 s, got {overlap!r}")
    missing = [n for n in order if n not in design.hands]
    if missing:
        raise InputError(f"the sequence needs the hands {', '.join(order)}; the design lacks {', '.join(missing)}")
    moves, starts, t = [], [], 0.0
    for k, name in enumerate(order):
        m = optimize(design.hand(name), "time", **options)
        moves.append(m)
        if m.status != "optimal":
            return SequenceResult(tuple(moves), tuple(starts + [t]), float(overlap), math.nan, m.status,
                                  f"{name}: {m.message}")
        if k > 0:
            prev = moves[k - 1]
            if overlap >= min(prev.duration, m.duration):
                raise InputError(f"overlap: must be shorter than the moves it overlaps ({min(prev.duration, m.duration):.6g} s)")
            t = starts[-1] + prev.duration - overlap
        starts.append(t)
    cycle = starts[-1] + moves[-1].duration
    return SequenceResult(tuple(moves), tuple(starts), float(overlap), cycle, "optimal", "solved")
