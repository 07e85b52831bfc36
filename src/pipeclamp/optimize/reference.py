"""An independent reference for the minimum-time optimizers: the phase-plane method.

:func:`phase_plane_minimum_time` integrates (RK4 in the distance travelled) the maximum-acceleration
curve forward from the start and the maximum-deceleration curve backward from the end, on a uniform
grid, and takes the lower envelope of the two and of the speed limit: a different method, a different
grid and a different interpolation from the optimizers' (:mod:`.stroke`, :mod:`.planner`).
"""

from __future__ import annotations

import numpy as np

from .limits import Limits, resolve_limits
from .move import coefficients, end_speed, move_geometry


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
