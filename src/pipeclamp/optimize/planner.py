"""The compiled minimum-time planners (``pipeclamp_<hand>_min_time`` and the jerk-limited
``pipeclamp_<hand>_min_time_jerk`` of the generated C library) through ctypes: ``method="reachability"``.

The reference hands run their specialized planner, any other hand its loop type's parametric one
(``pipeclamp_<loop>_min_time_parametric``), from the same library as ``hand.state`` (see
:mod:`pipeclamp.compiled`). The planner solves the minimum-time problem over the stroke with the
equivalent model and a constant moment by phase-plane reachability: the same discretization as
:mod:`.stroke` (cosine-clustered nodes, constant acceleration per interval, the limits at both
ends of every interval), solved exactly in O(n) instead of by IPOPT.
"""

from __future__ import annotations

import ctypes
import math
import time as _time

import numpy as np

from .checks import with_violations
from .limits import Limits
from .move import coefficients, cosine_nodes, end_speed
from .result import OptimalMove, failed
from .stroke import check_feasible

_dbl = ctypes.c_double
_pdbl = ctypes.POINTER(ctypes.c_double)

#: The planner's return codes (pipeclamp.h).
CODES = {0: "ok", -1: "PIPECLAMP_E_NOT_FINITE", -2: "PIPECLAMP_E_STROKE", -3: "PIPECLAMP_E_NO_CLOSURE",
         -4: "PIPECLAMP_E_PARAM", -5: "PIPECLAMP_E_RANGE", -6: "PIPECLAMP_E_SOLVER", -7: "PIPECLAMP_E_INFEASIBLE",
         -8: "PIPECLAMP_E_LIMITS"}
E_INFEASIBLE = -7
E_NO_CLOSURE = -3


class CLimits(ctypes.Structure):
    """``pipeclamp_limits`` of pipeclamp.h."""

    _fields_ = [(k, _dbl) for k in ("force_max", "force_min", "speed_max", "speed_min", "accel_max", "moment",
                                     "start_speed", "end_speed", "jerk_max", "start_accel")]


def c_limits(limits: Limits, moment: float = 0.0, start_speed: float = 0.0, end_speed: float = 0.0,
             jerk_max: float | None = None, start_accel: float = 0.0) -> CLimits:
    """A :class:`Limits` (and the move's moment, start and end) as ``pipeclamp_limits``."""
    return CLimits(limits.force_max, limits.force_min, limits.speed_max, limits.speed_min,
                   math.inf if limits.accel_max is None else limits.accel_max, moment, start_speed, end_speed,
                   math.inf if jerk_max is None else jerk_max, start_accel)


class Planner:
    """One hand's compiled planner: call with (s0, s1, limits, n) for the arrays (t, s, sdot, sddot, force)."""

    def __init__(self, compiled, hand):
        lead = []
        if compiled.parametric:
            fn = getattr(compiled.lib, f"pipeclamp_{hand.loop.name}_min_time_parametric")
            lead = [_pdbl]
            self._lead = (compiled._lead[0],)
        else:
            fn = getattr(compiled.lib, f"pipeclamp_{hand.name}_min_time")
            self._lead = ()
        fn.argtypes = lead + [_dbl, _dbl, ctypes.POINTER(CLimits), ctypes.c_size_t, _pdbl, _pdbl, _pdbl, _pdbl, _pdbl,
                              _pdbl]
        fn.restype = ctypes.c_int
        self._fn = fn
        self.parametric = compiled.parametric

    def __call__(self, s0: float, s1: float, limits: Limits, n: int, moment: float = 0.0, start_speed: float = 0.0,
                 end_speed: float = 0.0):
        """(return code, duration, t, s, sdot, sddot, force)."""
        lim = c_limits(limits, moment, start_speed, end_speed)
        out = np.zeros((5, n + 1))
        dur = _dbl(math.nan)
        ptr = [out[i].ctypes.data_as(_pdbl) for i in range(5)]
        rc = self._fn(*self._lead, s0, s1, ctypes.byref(lim), n, ctypes.byref(dur), *ptr)
        return rc, dur.value, *out


class JerkPlanner:
    """One hand's compiled jerk-limited planner (``pipeclamp_<hand>_min_time_jerk``): call with
    (s0, s1, limits, n, jerk_max, ...) for the arrays (t, s, sdot, sddot, jerk, force)."""

    def __init__(self, compiled, hand):
        lead = []
        if compiled.parametric:
            fn = getattr(compiled.lib, f"pipeclamp_{hand.loop.name}_min_time_jerk_parametric")
            lead = [_pdbl]
            self._lead = (compiled._lead[0],)
        else:
            fn = getattr(compiled.lib, f"pipeclamp_{hand.name}_min_time_jerk")
            self._lead = ()
        fn.argtypes = lead + [_dbl, _dbl, ctypes.POINTER(CLimits), ctypes.c_size_t, _pdbl] + [_pdbl] * 6
        fn.restype = ctypes.c_int
        self._fn = fn
        self.parametric = compiled.parametric

    def __call__(self, s0: float, s1: float, limits: Limits, n: int, jerk_max: float | None, moment: float = 0.0,
                 start_speed: float = 0.0, start_accel: float = 0.0, end_speed: float = 0.0, force: bool = True):
        """(return code, duration, t, s, sdot, sddot, jerk, force): jerk[k] the jerk after node k;
        force None unless asked for."""
        lim = c_limits(limits, moment, start_speed, end_speed, jerk_max, start_accel)
        out = np.zeros((6, n + 1))
        dur = _dbl(math.nan)
        ptr = [out[i].ctypes.data_as(_pdbl) for i in range(6)]
        if not force:
            ptr[5] = None
        rc = self._fn(*self._lead, s0, s1, ctypes.byref(lim), n, ctypes.byref(dur), *ptr)
        return rc, dur.value, *out[:5], (out[5] if force else None)


_PLANNERS: dict = {}
_JERK_PLANNERS: dict = {}


def jerk_planner(hand) -> tuple[JerkPlanner | None, str]:
    """The hand's compiled jerk-limited planner, or (None, the reason it is unavailable)."""
    from ..compiled import compiled_hand

    compiled = compiled_hand(hand)
    if compiled is None:
        return None, "the compiled C library is unavailable (PIPECLAMP_BACKEND=casadi or no C compiler)"
    key = (hand.digest, str(compiled.path))
    if key not in _JERK_PLANNERS:
        try:
            _JERK_PLANNERS[key] = JerkPlanner(compiled, hand)
        except AttributeError:
            return None, f"the compiled library {compiled.path} has no jerk-limited planner (generated before it)"
    return _JERK_PLANNERS[key], ""


def planner(hand) -> tuple[Planner | None, str]:
    """The hand's compiled planner, or (None, the reason it is unavailable)."""
    from ..compiled import compiled_hand

    compiled = compiled_hand(hand)
    if compiled is None:
        return None, "the compiled C library is unavailable (PIPECLAMP_BACKEND=casadi or no C compiler)"
    key = (hand.digest, str(compiled.path))
    if key not in _PLANNERS:
        try:
            _PLANNERS[key] = Planner(compiled, hand)
        except AttributeError:
            return None, f"the compiled library {compiled.path} has no planner (generated before it)"
    return _PLANNERS[key], ""


def reachability_move(plan: Planner, hand, s_from: float, s_to: float, sigma: float, limits: Limits, moment: float,
                      intervals: int, end_arm_speed: float | None) -> OptimalMove:
    """The minimum-time move by the compiled planner (arguments checked by the caller)."""
    t0 = _time.perf_counter()
    v_end = end_speed(hand, s_to, end_arm_speed)
    rc, duration, t, s, sdot, sddot, force = plan(s_from, s_to, limits, intervals, moment, 0.0, v_end)
    solve_time = _time.perf_counter() - t0
    if rc == E_INFEASIBLE:
        xi = abs(s_to - s_from) * cosine_nodes(intervals)
        sn = s_from + sigma * xi
        m, c, d = (np.asarray(v) for v in coefficients(hand, sn, moment))
        reason = check_feasible(limits, sigma, m, c, d, sn) or "the limits cannot make the move"
        return failed(hand, "infeasible", reason, limits, t0, moment, method="reachability")
    if rc != 0:
        return failed(hand, "failed", f"the planner returned {CODES.get(rc, rc)}", limits, t0, moment,
                      method="reachability")
    move = OptimalMove(hand.name, "time", "optimal", "solved", duration, duration, t, s, sdot, sddot, force,
                       solve_time, limits, {}, hand, moment, method="reachability")
    return with_violations(move)


def reachability_jerk_move(plan: JerkPlanner, hand, s_from: float, s_to: float, sigma: float, limits: Limits,
                           moment: float, intervals: int, end_arm_speed: float | None, jerk_max: float,
                           start_speed: float = 0.0, start_accel: float = 0.0) -> OptimalMove:
    """The jerk-limited minimum-time move by the compiled planner (arguments checked by the caller):
    from (s_from, start_speed, start_accel) to s_to, arriving at the end speed of
    ``end_arm_speed`` (at rest if None) with no acceleration. Either direction, the start moving
    toward s_to or away from it: the move turns back where it must, within the stroke."""
    t0 = _time.perf_counter()
    v_end = end_speed(hand, s_to, end_arm_speed)
    rc, duration, t, s, sdot, sddot, jerk, force = plan(s_from, s_to, limits, intervals, jerk_max, moment,
                                                        start_speed, start_accel, v_end)
    solve_time = _time.perf_counter() - t0
    extra = dict(method="reachability", jerk_max=jerk_max)
    if rc == E_INFEASIBLE:
        # the speed where the start's acceleration can first be zero (the jerk at its limit against it)
        w_rest = start_speed + start_accel * abs(start_accel) / (2.0 * jerk_max)
        if not limits.speed_min <= w_rest <= limits.speed_max:
            reason = (f"the start cannot keep within the speed limits: at the jerk limit its acceleration first "
                      f"reaches zero at {w_rest:.6g} m/s, beyond [{limits.speed_min:g}, {limits.speed_max:g}] m/s")
        else:
            reason = ("the limits cannot make the move: the force limits cannot hold the rod somewhere on it, the "
                      "start is beyond a limit, or the move (turning back where it must) would leave the stroke")
        return failed(hand, "infeasible", reason, limits, t0, moment, **extra)
    lo, hi = hand.stroke
    span = 1e-12 * (hi - lo)
    if (rc == E_NO_CLOSURE and plan.parametric) or (rc == 0 and (s.min() < lo - span or s.max() > hi + span)):
        # the loop type's planner knows no stroke (its params hold none): a move that turns back beyond it
        return failed(hand, "infeasible", "the limits cannot make the move within the stroke: turning back where it "
                      f"must, it would leave [{lo:g}, {hi:g}] m", limits, t0, moment, **extra)
    if rc != 0:
        return failed(hand, "failed", f"the planner returned {CODES.get(rc, rc)}", limits, t0, moment, **extra)
    move = OptimalMove(hand.name, "time", "optimal", "solved", duration, duration, t, s, sdot, sddot, force,
                       solve_time, limits, {}, hand, moment, jerk=jerk[:-1].copy(), **extra)
    return with_violations(move)
