"""What a move is: its end points, the moment on the arms (Eq. 9's M, a generalized force -M on
phi1: M > 0 assists the extension where phi1 falls as s grows), the end speed, and the equivalent model's
coefficients along it.

The equivalent model (paper Eq. 9-11, whole hand) is linear in the acceleration and in the
speed squared:

    F = m_eq(s) * sddot + c(s) * sdot**2 + d(s),
    m_eq = claws*J1*g**2 + m_rod,  c = claws*J1*g*g',  d = claws*M*g,  g = dphi1/ds,

so that over the stroke, with x = sdot**2 a function of the distance travelled, the force is
linear in x and dx/ds. The moment M (N*m per arm) is a constant or a table against phi1.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import InputError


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


def coefficients(hand, s, moment):
    """m_eq (kg), c (kg/m), d (N) at piston coordinates s: F = m_eq*sddot + c*sdot^2 + d."""
    st = hand.state(s)
    g, g1 = st.dphi1_ds, st.d2phi1_ds2
    M = moment_values(hand, moment, s)
    return hand.claws * hand.J1 * g * g + hand.m_rod, hand.claws * hand.J1 * g * g1, hand.claws * M * g


def end_speed(hand, s_to, end_arm_speed) -> float:
    """The piston speed (m/s, >= 0) at which the arm turns at ``end_arm_speed`` (rad/s) at s_to; 0 if None."""
    if end_arm_speed is None:
        return 0.0
    if isinstance(end_arm_speed, bool) or not isinstance(end_arm_speed, numbers.Real) or not math.isfinite(end_arm_speed) \
            or end_arm_speed < 0:
        raise InputError(f"end_arm_speed: must be a finite number >= 0 rad/s, got {end_arm_speed!r}")
    return float(end_arm_speed) / abs(float(hand.state(float(s_to)).dphi1_ds))


def move_geometry(hand, s_from, s_to):
    """(s_from, s_to, sigma): the end points (m; default the stroke's ends) and the direction (+1, -1)."""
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


#: Most intervals of a problem (its time and memory budget): over the stroke, over time, multibody,
#: hydraulic.
MAX_INTERVALS = {"stroke": 20_000, "time": 1_000, "multibody": 400, "hydraulic": 400}


def check_intervals(intervals, kind: str = "stroke") -> int:
    """``intervals`` checked: a whole number from 2 to the budget of the problem ``kind``
    (:data:`MAX_INTERVALS`), before any work starts."""
    top = MAX_INTERVALS[kind]
    if isinstance(intervals, bool) or not isinstance(intervals, numbers.Integral) or not 2 <= intervals <= top:
        raise InputError(f"intervals: must be a whole number from 2 to {top} for this problem, got {intervals!r}")
    return int(intervals)


def cosine_nodes(n: int) -> np.ndarray:
    """n + 1 nodes on [0, 1] clustered toward both ends (cosine spacing), where the motion changes fastest."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n + 1) / n))
