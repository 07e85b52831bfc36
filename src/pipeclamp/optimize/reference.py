"""Independent references for the optimizers: the phase-plane minimum time, and the least energy of
a move of given duration posed over the stroke on a fine grid.

:func:`phase_plane_minimum_time` integrates (RK4 in the distance travelled) the maximum-acceleration
curve forward from the start and the maximum-deceleration curve backward from the end, on a uniform
grid, and takes the lower envelope of the two and of the speed limit: a different method, a different
grid and a different interpolation from the optimizers'.

:func:`least_energy_reference` poses the energy problem over the stroke instead of over time: with
x = sdot**2 linear in the distance in each interval, the force is linear in x and dx/ds and the time
2*h/(sqrt(x_i) + sqrt(x_i+1)) is convex, so the least hydraulic energy (the integral of F*ds where it
is positive) under the force and speed limits and a duration bound is a convex problem, solved by
IPOPT on a fine grid, without the time-domain solution's interpolation or any regularization.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .limits import Limits, resolve_limits
from .move import coefficients, cosine_nodes, end_speed, move_geometry


def accel_bounds(limits: Limits, sigma: float, m, c, d, x):
    """Bounds (up, down) on the acceleration along the move at speed^2 x, from the force limits
    (and the acceleration limit)."""
    a1 = sigma * (limits.force_max - c * x - d) / m
    a2 = sigma * (limits.force_min - c * x - d) / m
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
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    limits = resolve_limits(hand, limits, {})
    D = abs(s_to - s_from)
    xi = np.linspace(0.0, D, points)
    s = s_from + sigma * xi
    m, c, d = (np.asarray(v) for v in coefficients(hand, s, moment))
    cap = (limits.speed_max if sigma > 0 else -limits.speed_min) ** 2
    mid = s_from + sigma * 0.5 * (xi[1:] + xi[:-1])
    mm, cm, dm = (np.asarray(v) for v in coefficients(hand, mid, moment))
    h = xi[1] - xi[0]

    def bound(k, x, half, which):
        if half:
            return 2 * accel_bounds(limits, sigma, mm[k], cm[k], dm[k], x)[which]
        return 2 * accel_bounds(limits, sigma, m[k], c[k], d[k], x)[which]

    xf = np.zeros(points)
    for k in range(points - 1):  # forward, maximum acceleration
        x = xf[k]
        k1 = bound(k, x, False, 0)
        k2 = bound(k, x + 0.5 * h * k1, True, 0)
        k3 = bound(k, x + 0.5 * h * k2, True, 0)
        k4 = bound(k + 1, x + h * k3, False, 0)
        xf[k + 1] = min(cap, max(0.0, x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)))
    xb = np.zeros(points)
    xb[-1] = min(cap, end_speed(hand, s_to, end_arm_speed) ** 2)
    for k in range(points - 1, 0, -1):  # backward from the end, maximum deceleration
        x = xb[k]
        k1 = bound(k, x, False, 1)
        k2 = bound(k - 1, x - 0.5 * h * k1, True, 1)
        k3 = bound(k - 1, x - 0.5 * h * k2, True, 1)
        k4 = bound(k - 1, x - h * k3, False, 1)
        xb[k - 1] = min(cap, max(0.0, x - h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)))
    x = np.minimum(xf, xb)
    w = np.sqrt(x)
    with np.errstate(divide="ignore"):
        dt = 2 * h / (w[1:] + w[:-1])
    return float(np.sum(dt)), s, sigma * w


def least_energy_reference(hand, duration: float, s_from=None, s_to=None, limits: Limits | None = None,
                           moment=0.0, intervals: int = 2000) -> float:
    """The least hydraulic energy (J) of a rest-to-rest move within ``duration`` (s), posed over the
    stroke (see the module docstring) on ``intervals`` cosine-clustered intervals.

    The force is evaluated at both ends of every interval (with the interval's acceleration), and
    the positive part of F*ds integrated by the trapezoid: exact where the force keeps its sign over
    an interval, an upper bound in the one or two intervals where it changes sign. Cost: a few
    seconds at 2,000 intervals (it is a test reference, not a solver).
    """
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    limits = resolve_limits(hand, limits, {})
    N = int(intervals)
    D = abs(s_to - s_from)
    xi = D * cosine_nodes(N)
    h = np.diff(xi)
    s = s_from + sigma * xi
    m, c, d = (np.asarray(v) for v in coefficients(hand, s, moment))
    cap = (limits.speed_max if sigma > 0 else -limits.speed_min)
    opti = ca.Opti()
    b = opti.variable(N + 1)  # speed along the move
    x = b**2
    acc = (x[1:] - x[:-1]) / (2 * ca.DM(h))
    # the force (times sigma: positive where the cylinder drives the move) at both ends of each interval
    fa = sigma * (sigma * ca.DM(m[:-1]) * acc + ca.DM(c[:-1]) * x[:-1] + ca.DM(d[:-1]))
    fb = sigma * (sigma * ca.DM(m[1:]) * acc + ca.DM(c[1:]) * x[1:] + ca.DM(d[1:]))
    for f in (fa, fb):
        opti.subject_to(opti.bounded(min(sigma * limits.force_min, sigma * limits.force_max), f,
                                     max(sigma * limits.force_min, sigma * limits.force_max)))
    if limits.accel_max is not None:
        opti.subject_to(opti.bounded(-limits.accel_max, acc, limits.accel_max))
    opti.subject_to(opti.bounded(0, b, cap))
    opti.subject_to(b[0] == 0)
    opti.subject_to(b[N] == 0)
    opti.subject_to(ca.sum1(2 * ca.DM(h) / (b[1:] + b[:-1] + 1e-300)) <= duration)
    # the energy: the positive part of sigma*F at both ends of each interval, by the trapezoid (an
    # upper bound of its integral that is exact wherever the force keeps its sign over an interval)
    ea = opti.variable(N)
    eb = opti.variable(N)
    opti.subject_to(ea >= 0)
    opti.subject_to(eb >= 0)
    opti.subject_to(ea >= fa)
    opti.subject_to(eb >= fb)
    energy = ca.dot(ca.DM(h) / 2, ea + eb)
    opti.minimize(energy)
    T0 = duration
    v0 = 2.0 * D / T0
    opti.set_initial(b, np.minimum(cap, v0 * np.sin(np.pi * xi / D) ** 0.5))
    opti.set_initial(ea, 1.0)
    opti.set_initial(eb, 1.0)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-12, "max_iter": 5000})
    sol = opti.solve()
    return float(sol.value(energy))
