"""The minimum-time move limited by the hydraulic drive (``model="hydraulic"``, issue 10): the valve's
full opening, its spool's speed and the chamber pressures bound the force, instead of a bare force
limit.

The drive (:mod:`pipeclamp.drive`, derived in ``derive/drive.py``) in steady flow: the critically
centred valve at opening y (0 <= y <= 1, toward the motion) passes A*b through each active edge,
b = |sdot|, so that, moving toward a chamber "in" (the bore when extending),

    g = p_s*A_in - p_t*A_out - (A_in**3 + A_out**3) * b**2 / (K*y)**2,   K = rated_flow / sqrt(rated_drop),

where g is the pressure force along the motion, sigma*(p_bore*A_bore - p_annulus*A_annulus): the
force the motion needs, the equivalent model's (Eq. 9-11) plus the seal friction (the generated
inverse model ``<loop>_drive_feedforward``). The valve fully open gives the most,

    g <= p_s*A_in - p_t*A_out - (A_in**3 + A_out**3) * b**2 / K**2     (the "valve" limit).

Braking, the valve closes toward centre and meters the outflow: the chamber the rod pushes into
rises up to ``pressure_max`` (default the relief pressure), the other is held at tank by its
anti-cavitation check valve, so

    g >= p_t*A_in - pressure_max*A_out                                  (the "pressure" limit),

and the opening is y = A_out*b / (K*sqrt(p_out - p_t)) (:func:`opening` covers both regimes). The
spool is second order: the opening changes at most at its peak speed after a step from centre to
full opening (:func:`spool_rate_limit`), from centre at the start and back to centre at the end.
With a pump flow limit the speed is at most Q_pump/A_in.

The problem is the minimum-time problem over the stroke of :mod:`.stroke` (x = b**2 linear in the
distance travelled in each interval, the time 2*h/(b_k + b_k+1) per interval, the force bounds at
both ends and the middle of every interval) with these bounds. The opening is taken at the start,
the middle and the end of every interval (its acceleration constant, the opening jumps at a node
where the acceleration does); from the middle of one interval to the middle of the next it may
travel, jump included, at most the spool's rate times the time between them, so an acceleration
that zig-zags from interval to interval costs spool travel and the force converges with the grid.
IPOPT solves it from the rigid model's minimum-time move under a fraction of the bounds, and where
that fails from the solution on a grid half as fine.

The model is quasi-static (the oil incompressible); the valve command and the chamber pressures of
the move are those of steady flow (``drive`` in the result). How the dynamic drive (spool dynamics,
compressible oil) follows the move is a separate run: ``pipeclamp simulate HAND --drive valve
--track FILE.json``. A moment table against phi1 (the links' weight under a heel,
:func:`pipeclamp.gravity.heel_moment_table`, added to the moment given) enters the inverse model at
every point where the bounds are taken. The valve and pressure bounds are checked ten times per interval
(``violation``); the spool's rate between the middles of neighbouring intervals. Known limit:
while the rod starts from rest a tiny opening passes any force, so the force zig-zags from node to
node in the first few intervals, within the bounds.
"""

from __future__ import annotations

import math
import numbers
import time as _time

import casadi as ca
import numpy as np

from ..errors import InputError
from .checks import ACTIVE_TOLERANCE, VIOLATION_TOLERANCE, phases
from .limits import Limits
from .move import check_intervals, check_moment, cosine_nodes, end_speed, move_geometry, moment_values
from .result import OptimalMove, failed, solver_failure
from .stroke import stroke_move

#: The warm start: the rigid model's minimum-time move under this fraction of both bounds.
WARM_FRACTION = 0.7
#: The limits' names in the result (``violation``, the phases' binding limits).
VALVE, PRESSURE, SPOOL_RATE = "valve", "pressure_max", "spool_rate"


def _positive(name, value, unit, sign=1):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or sign * value <= 0:
        raise InputError(f"{name}: must be a finite number {'>' if sign > 0 else '<'} 0 {unit}, got {value!r}")
    return float(value)


class Envelope:
    """The drive's steady-flow bounds for one direction of motion ``sigma`` (+1 extending): the pressure
    force along the motion g within [-brake, drive0 - drive2 * sdot**2] (N), and the speed cap (m/s)."""

    def __init__(self, plant, sigma: float, pressure_max: float):
        v = plant.values
        A_in, A_out = (v["A_bore"], v["A_annulus"]) if sigma > 0 else (v["A_annulus"], v["A_bore"])
        K = v["Q_rated"] / math.sqrt(v["dp_rated"])
        self.sigma, self.A_in, self.A_out, self.K = sigma, A_in, A_out, K
        self.p_s, self.p_t, self.p_max = v["p_s"], v["p_t"], pressure_max
        self.drive0 = v["p_s"] * A_in - v["p_t"] * A_out
        self.drive2 = (A_in**3 + A_out**3) / K**2
        self.brake = pressure_max * A_out - v["p_t"] * A_in
        self.speed_cap = math.inf if v["Q_pump"] <= 0 else v["Q_pump"] / A_in
        self.spool_rate = spool_rate_limit(v["bandwidth"], v["zeta"])
        #: the constants of :func:`opening` after g and b
        self.valve = (K, A_in, A_out, v["p_t"], A_in**3 + A_out**3, self.drive0)

    def top(self, x):
        """The valve's largest force along the motion (N) at sdot**2 = x."""
        return self.drive0 - self.drive2 * x

    def steady(self, g, b):
        """Valve opening (1, along the motion) and the pressures (Pa) of the inflow and outflow chambers
        in steady flow at the pressure force g along the motion (N) and the speed b >= 0 (m/s)."""
        g, b = np.broadcast_arrays(np.asarray(g, dtype=float), np.asarray(b, dtype=float))
        y2 = np.maximum((self.drive0 - g) / self.valve[4], 0.0)  # driving: (b / (K * opening))**2
        p_in = self.p_s - self.A_in**2 * y2
        p_out = self.p_t + self.A_out**2 * y2
        # metering out: the inflow chamber at tank (its check valve), the outflow chamber carries the load
        meter = p_in < self.p_t
        p_in = np.where(meter, self.p_t, p_in)
        p_out = np.where(meter, (self.p_t * self.A_in - g) / self.A_out, p_out)
        return np.minimum(opening(g, b, *self.valve), 1.0), p_in, p_out


def spool_rate_limit(bandwidth: float, zeta: float) -> float:
    """The peak speed (1/s) of the second-order spool (natural frequency 2*pi*bandwidth, damping
    zeta) in its response to a step of the command from centre to full opening, from rest: the
    fastest the valve opening of a move may change (a move's opening stays on one side of centre,
    toward the motion, braking included)."""
    w = 2 * math.pi * bandwidth
    t = np.linspace(0.0, 20.0 / (w * max(zeta, 0.05)), 20001)
    if zeta < 1:
        wd = w * math.sqrt(1 - zeta**2)
        rate = w**2 / wd * np.exp(-zeta * w * t) * np.sin(wd * t)
    elif zeta == 1:
        rate = w**2 * t * np.exp(-w * t)
    else:
        r = math.sqrt(zeta**2 - 1)
        rate = w / (2 * r) * (np.exp(-(zeta - r) * w * t) - np.exp(-(zeta + r) * w * t))
    return float(np.max(rate))


def hydraulic_minimum_time(hand, s_from=None, s_to=None, moment=0.0, intervals: int = 100,
                           end_arm_speed: float | None = None, pressure_max: float | None = None,
                           speed_max: float | None = None, speed_min: float | None = None,
                           accel_max: float | None = None) -> OptimalMove:
    """The minimum-time rest-to-rest move of ``hand`` under its drive's steady-flow bounds (see the
    module's text). ``s_from``, ``s_to`` (m), ``moment`` (N*m per arm, a constant or a table against
    phi1: see :func:`.minimum_time`), ``intervals``,
    ``end_arm_speed`` (rad/s) as for :func:`.minimum_time`; ``pressure_max`` (Pa): the highest chamber
    pressure (default the relief pressure; from the supply pressure up to it); ``speed_max`` (m/s,
    > 0), ``speed_min`` (m/s, < 0), ``accel_max`` (m/s^2): optional further limits."""
    from ..drive.plant import Plant

    t0 = _time.perf_counter()
    intervals = check_intervals(intervals, "hydraulic")
    moment = check_moment(moment)
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    plant = Plant(hand)
    v = plant.values
    if pressure_max is None:
        pressure_max = v["p_relief"]
    elif isinstance(pressure_max, bool) or not isinstance(pressure_max, numbers.Real) \
            or not v["p_s"] <= pressure_max <= v["p_relief"]:
        raise InputError(f"pressure_max: must be a pressure from the supply pressure to the relief pressure, "
                         f"[{v['p_s']:.6g}, {v['p_relief']:.6g}] Pa, got {pressure_max!r}")
    speed_max = _positive("speed_max", speed_max, "m/s")
    speed_min = _positive("speed_min", speed_min, "m/s", -1)
    accel_max = _positive("accel_max", accel_max, "m/s^2")
    env = Envelope(plant, sigma, float(pressure_max))
    user_cap = speed_max if sigma > 0 else (None if speed_min is None else -speed_min)
    vcap = min(env.speed_cap, user_cap if user_cap is not None else math.inf)
    # the limits as a Limits, for the record: the stall forces (the envelope's extremes) and the speed
    # caps (given, the pump's, or else the valve's no-load speed)
    up = Envelope(plant, 1.0, float(pressure_max))
    down = Envelope(plant, -1.0, float(pressure_max))

    def cap(given, e):
        return abs(given) if given is not None else min(e.speed_cap, math.sqrt(e.drive0 / e.drive2))

    # what bounds the speed in this direction: a given limit, else the pump's flow or the valve's opening
    this, given = (up, speed_max) if sigma > 0 else (down, speed_min)
    by = "speed_limit" if given is not None else (
        "pump_flow" if this.speed_cap <= math.sqrt(this.drive0 / this.drive2) else "valve_opening")
    limits = Limits(force_max=up.drive0, force_min=-down.drive0, speed_max=cap(speed_max, up),
                    speed_min=-cap(speed_min, down), accel_max=accel_max, speed_limited_by=by)
    v_end = end_speed(hand, s_to, end_arm_speed)
    N = intervals
    D = abs(s_to - s_from)
    xi = D * cosine_nodes(N)
    s_nodes = s_from + sigma * xi
    # at rest, at each end: the valve must hold and start the load, the pressures stop it
    ends = np.array([s_from, s_to])
    ff = plant.feedforward(ends, 0.0, 0.0, moment_values(hand, moment, ends))["force"]
    g_rest = sigma * np.asarray(ff, dtype=float)
    if g_rest[0] >= env.drive0:
        return failed(hand, "infeasible", f"the valve fully open at {v['p_s']:.6g} Pa cannot start the move against "
                      f"the moment at s = {s_from:.6g} m (it would need {g_rest[0]:.6g} N along the motion, the "
                      f"stall force is {env.drive0:.6g} N)", limits, t0, moment, model="hydraulic")
    if g_rest[1] <= -env.brake:
        return failed(hand, "infeasible", f"the chamber pressures up to {pressure_max:.6g} Pa cannot hold the load at "
                      f"s = {s_to:.6g} m", limits, t0, moment, model="hydraulic")
    problem = dict(hand=hand, plant=plant, env=env, s_from=s_from, sigma=sigma, D=D, moment=moment, vcap=vcap,
                   v_end=v_end, accel_max=accel_max)
    b0 = _warm_start(hand, env, s_from, s_to, moment, N, vcap, accel_max)
    b, ok, status = _solve(problem, N, b0)
    if not ok and N >= 2 * COARSE_MIN:
        # from the solution on a grid half as fine (itself solved the same way), interpolated
        coarse = _coarse_start(problem, s_to, N // 2)
        if coarse is not None:
            xc, bc = coarse
            b, ok, status = _solve(problem, N, np.sqrt(np.interp(xi, xc, bc**2)))
    mn, cn, dn = _coefficients(hand, s_nodes, moment)
    if not ok:
        return failed(hand, "failed", solver_failure(status), limits, t0, moment, model="hydraulic")
    move = stroke_move(hand, "time", "optimal", "solved", xi, b, s_from, sigma, mn, cn, dn,
                       _time.perf_counter() - t0, limits, moment, "ipopt", model="hydraulic")
    return _checked(move, plant, env, vcap, t0)


#: The smallest grid of the coarse-grid restart.
COARSE_MIN = 25
#: IPOPT's iteration limit per solve (a converging solve takes 60 to 120).
MAX_ITERATIONS = 400


def _solve(pb: dict, N: int, b0) -> tuple[np.ndarray, bool, str]:
    """(the speed at the nodes, converged, IPOPT's status) of the problem ``pb`` on N intervals from b0."""
    env, sigma = pb["env"], pb["sigma"]
    xi = pb["D"] * cosine_nodes(N)
    solver = _solver(N, pb["plant"].functions.feedforward)
    amax = pb["accel_max"]
    s_nodes, s_mid = pb["s_from"] + sigma * xi, pb["s_from"] + sigma * 0.5 * (xi[1:] + xi[:-1])
    hand, moment = pb["hand"], pb["moment"]
    res = solver(b0=b0, dxi=np.diff(xi), s_nodes=s_nodes, s_mid=s_mid, sigma=sigma,
                 moment_nodes=moment_values(hand, moment, np.clip(s_nodes, *hand.stroke)),
                 moment_mid=moment_values(hand, moment, np.clip(s_mid, *hand.stroke)),
                 params=ca.DM(pb["plant"].params), drive0=env.drive0, drive2=env.drive2, brake=env.brake,
                 vcap=min(pb["vcap"], 1e300), vend=pb["v_end"], amax=1e300 if amax is None else amax,
                 gscale=env.drive0, valve=list(env.valve[:5]),
                 rate=env.spool_rate, at_rest=1.0 if pb["v_end"] == 0 else 0.0)
    st = solver.stats()
    return np.clip(np.asarray(res["b"]).ravel(), 0.0, None), bool(st.get("success", False)), st.get("return_status", "?")


def _coarse_start(pb: dict, s_to: float, N: int):
    """(nodes, speeds) of the problem solved on N intervals (with its own coarse-grid restart), or None."""
    b0 = _warm_start(pb["hand"], pb["env"], pb["s_from"], s_to, pb["moment"], N, pb["vcap"], pb["accel_max"])
    b, ok, _ = _solve(pb, N, b0)
    if not ok and N >= 2 * COARSE_MIN:
        coarse = _coarse_start(pb, s_to, N // 2)
        if coarse is not None:
            b, ok, _ = _solve(pb, N, np.sqrt(np.interp(pb["D"] * cosine_nodes(N), coarse[0], coarse[1] ** 2)))
    return (pb["D"] * cosine_nodes(N), b) if ok else None


def _coefficients(hand, s, moment):
    from .move import coefficients

    return tuple(np.asarray(c, dtype=float) for c in coefficients(hand, s, moment))


def _warm_start(hand, env, s_from, s_to, moment, N, vcap, accel_max) -> np.ndarray:
    """The speed at the nodes of the rigid model's minimum-time move on the same nodes, under
    WARM_FRACTION of the valve's stall force, of its pressure bound, of the no-load speed and of the
    acceleration at which the spool's rate limit opens the valve to that speed."""
    from .dispatch import minimum_time

    v_free = math.sqrt(env.drive0 / env.drive2)  # the valve's no-load speed, seal friction aside
    cap = WARM_FRACTION * min(v_free, vcap)
    drive, brake = WARM_FRACTION * env.drive0, WARM_FRACTION * env.brake
    # the speed follows the opening, which the spool changes at most at its rate limit
    ramp = WARM_FRACTION * env.spool_rate * v_free
    lim = dict(force_max=drive if env.sigma > 0 else brake, force_min=-(brake if env.sigma > 0 else drive),
               speed_max=cap, speed_min=-cap, accel_max=ramp if accel_max is None else min(ramp, accel_max))
    rigid = minimum_time(hand, s_from=s_from, s_to=s_to, moment=moment, intervals=N, **lim)
    if rigid.status != "optimal":
        xi = abs(s_to - s_from) * cosine_nodes(N)
        D = xi[-1]
        return np.minimum(0.5 * cap, np.sqrt(np.maximum(np.minimum(xi, D - xi), 0.0) * cap / max(D, 1e-300)))
    b = np.abs(rigid.sdot)
    b[1:-1] = np.maximum(b[1:-1], 1e-3 * cap)
    return b


_SOLVERS: dict = {}


def _solver(N: int, ff: ca.Function) -> ca.Function:
    """The problem over N intervals for the inverse model ``ff`` of a loop type (built once per pair):
    inputs b0 (the start), dxi (m), s_nodes, s_mid (m), sigma, moment_nodes, moment_mid (N*m, at the
    nodes and the middles), params (the drive's
    parameter vector), drive0 (N), drive2 (N*s^2/m^2), brake (N), vcap, vend (m/s), amax (m/s^2),
    gscale (N, the constraints' scale), valve (K, A_in, A_out, p_t, A_in^3 + A_out^3), rate (1/s, the
    spool's), at_rest (1: the valve back at centre at the end); output b, the speed at the nodes (m/s)."""
    key = (N, ff.name(), ff.serialize())
    if key in _SOLVERS:
        return _SOLVERS[key]
    opti = ca.Opti()
    b = opti.variable(N + 1)
    P = {k: opti.parameter(n) for k, n in (
        ("dxi", N), ("s_nodes", N + 1), ("s_mid", N), ("sigma", 1), ("moment_nodes", N + 1), ("moment_mid", N),
        ("params", ff.size1_in("params")),
        ("drive0", 1), ("drive2", 1), ("brake", 1), ("vcap", 1), ("vend", 1), ("amax", 1), ("gscale", 1),
        ("valve", 5), ("rate", 1), ("at_rest", 1))}
    sg = P["sigma"]
    x = b**2
    acc = (x[1:] - x[:-1]) / (2 * P["dxi"])  # along the move, constant in each interval
    xm = 0.5 * (x[1:] + x[:-1])
    fmap = ff.map(N)
    bm = ca.sqrt(xm)
    mn = P["moment_nodes"]
    points = ((P["s_nodes"][:N], x[:N], b[:N], mn[:N]), (P["s_mid"], xm, bm, P["moment_mid"]),
              (P["s_nodes"][1:], x[1:], b[1:], mn[1:]))
    gs = []
    for s_p, x_p, b_p, m_p in points:
        force = fmap(s=s_p.T, sdot=sg * b_p.T, sddot=sg * acc.T, moment=m_p.T,
                     params=ca.repmat(P["params"], 1, N))["force"]
        g = sg * force.T  # the pressure force along the motion
        opti.subject_to((g - P["drive0"] + P["drive2"] * x_p) / P["gscale"] <= 0)
        opti.subject_to((g + P["brake"]) / P["gscale"] >= 0)
        gs.append(g)
    # the valve opening at the start, the middle and the end of every interval, and how fast it may
    # change: from the middle of one interval to the middle of the next it travels (through its jump
    # at the node, where the acceleration changes) at most what the spool does in that time, so that
    # an acceleration zig-zagging from interval to interval costs the spool's travel
    valve = [P["valve"][i] for i in range(5)] + [P["drive0"]]
    u_start, u, u_end = (opening(g, b_p, *valve) for g, b_p in zip(gs, (b[:N], bm, b[1:])))
    dt = 2 * P["dxi"] / (b[1:] + b[:-1] + 1e-300)
    r = P["rate"]
    opti.subject_to(u[0] <= r * dt[0] / 2)
    pieces = ca.horzcat(u_end[:-1] - u[:-1], u_start[1:] - u_end[:-1], u[1:] - u_start[1:])
    travel = opti.variable(N - 1, 3)
    opti.subject_to(ca.vec(pieces - travel) <= 0)
    opti.subject_to(ca.vec(pieces + travel) >= 0)
    opti.subject_to(ca.sum2(travel) <= r * (dt[1:] + dt[:-1]) / 2)
    opti.subject_to(P["at_rest"] * (u[N - 1] - r * dt[N - 1] / 2) <= 0)
    opti.subject_to(b[0] == 0)
    opti.subject_to(opti.bounded(0, b, P["vcap"]))
    opti.subject_to(b[N] <= P["vend"])
    opti.subject_to(opti.bounded(-P["amax"], acc, P["amax"]))
    opti.minimize(ca.sum1(dt))
    opti.solver("ipopt", {"expand": True, "print_time": False, "error_on_fail": False},
                {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": MAX_ITERATIONS, "mu_strategy": "adaptive"})
    order = list(P)
    f = opti.to_function(f"hydraulic_minimum_time_{N}", [b] + [P[k] for k in order], [b], ["b0", *order], ["b"])
    _SOLVERS[key] = f
    return f


def opening(g, b, K, A_in, A_out, p_t, cube, drive0):
    """The valve's opening toward the motion (1) in steady flow at the pressure force g along the
    motion (N) and the speed b (m/s): driving, both edges pass A*b with the inflow chamber below
    supply; metering out (braking), the inflow chamber at tank (its check valve) and the outflow
    edge throttling the load. The larger of the two flow factors Y (1/sqrt(Pa)... per m^3/s) holds:
    u = b / (K * Y), with Y**2 = (drive0 - g) / cube driving and ((p_t*A_in - g)/A_out - p_t) / A_out**2
    metering; they are equal where the inflow chamber reaches tank pressure. (numpy or CasADi.)"""
    mx = ca.fmax if isinstance(g, (ca.MX, ca.SX)) else np.maximum
    y2 = mx((drive0 - g) / cube, ((p_t * A_in - g) / A_out - p_t) / A_out**2)
    # (g < drive0 wherever the valve limit holds; the floor keeps the iterates of a solver finite)
    return b / (K * mx(y2, 1e-12 * drive0 / cube) ** 0.5)


def _checked(move: OptimalMove, plant, env: Envelope, vcap: float, t0: float, refine: int = 10) -> OptimalMove:
    """``move`` with the steady-flow valve command and pressures at its nodes (``drive``), the largest
    relative violation of each bound ``refine`` times per interval (``violation``) and its phases."""
    t, s, sd, sdd = move.sample(refine)
    sg = env.sigma
    hand = move._hand_obj
    g = sg * np.asarray(plant.feedforward(s, sd, sdd, moment_values(hand, move._moment, s))["force"], dtype=float)
    b = np.abs(sd)
    viol = {VALVE: float(max(0.0, np.max(g - env.top(b**2)) / env.drive0)),
            PRESSURE: float(max(0.0, np.max(-env.brake - g) / env.brake))}
    if math.isfinite(vcap):
        viol["speed"] = float(max(0.0, np.max(b) / vcap - 1))
    if move.limits.accel_max is not None:
        viol["accel_max"] = float(max(0.0, np.max(np.abs(sdd)) / move.limits.accel_max - 1))
    # at the nodes: the acceleration of the interval after the node (the last: before it)
    gn = sg * np.asarray(plant.feedforward(move.s, move.sdot, move.sddot, moment_values(hand, move._moment, move.s))
                         ["force"], dtype=float)
    bn = np.abs(move.sdot)
    x, p_in, p_out = env.steady(gn, bn)
    p_bore, p_annulus = (p_in, p_out) if sg > 0 else (p_out, p_in)
    drive = {"u": (sg * x).tolist(), "p_bore": p_bore.tolist(), "p_annulus": p_annulus.tolist(),
             "pressure_force": (sg * gn).tolist(), "pressure_max": env.p_max,
             "units": {"u": "1", "p_bore": "Pa", "p_annulus": "Pa", "pressure_force": "N", "pressure_max": "Pa"}}
    # the limit active in each interval (at its nodes and samples)
    n = len(move.t) - 1
    gi = g[:-1].reshape(n, refine)
    bi = b[:-1].reshape(n, refine)
    tol = ACTIVE_TOLERANCE
    active = [[] for _ in range(n)]
    for k in range(n):
        if np.any(gi[k] >= env.top(bi[k] ** 2) - tol * env.drive0):
            active[k].append(VALVE)
        if np.any(gi[k] <= -env.brake * (1 - tol)):
            active[k].append(PRESSURE)
        if math.isfinite(vcap) and np.any(bi[k] >= vcap * (1 - tol)):
            active[k].append("speed_max" if sg > 0 else "speed_min")
        if move.limits.accel_max is not None and np.any(np.abs(sdd[:-1].reshape(n, refine)[k])
                                                         >= move.limits.accel_max * (1 - tol)):
            active[k].append("accel_max")
    # the spool's rate limit, as constrained: the openings in the middle of the intervals
    h = np.diff(move.t)
    s_mid = 0.5 * (move.s[1:] + move.s[:-1])  # the middle of each interval's distance, where x is the mean
    b_mid = np.sqrt(0.5 * (move.sdot[1:] ** 2 + move.sdot[:-1] ** 2))
    g_mid = sg * np.asarray(plant.feedforward(s_mid, sg * b_mid, move.sddot[:-1], moment_values(hand, move._moment, s_mid))
                            ["force"], dtype=float)
    u_mid = opening(g_mid, b_mid, *env.valve)
    steps = np.concatenate([[u_mid[0]], np.diff(u_mid), [u_mid[-1] if move.sdot[-1] == 0 else 0.0]])
    reach = env.spool_rate * np.concatenate([[h[0] / 2], (h[1:] + h[:-1]) / 2, [h[-1] / 2]])
    viol[SPOOL_RATE] = float(max(0.0, np.max(np.abs(steps) / reach - 1)))
    near = np.abs(steps) >= reach * (1 - tol)
    for k in range(n):
        if near[k] or near[k + 1]:
            active[k].append(SPOOL_RATE)
    status, message = move.status, move.message
    worst = max(viol, key=viol.get)
    if status == "optimal" and viol[worst] > VIOLATION_TOLERANCE:
        status, message = "failed", f"the solution violates {worst} by {100 * viol[worst]:.2f} % on the fine grid"
    ph = phases(move, active=active)
    return OptimalMove(**{**move.__dict__, "violation": viol, "status": status, "message": message,
                          "phases": tuple(ph), "drive": drive, "solve_time": _time.perf_counter() - t0})
