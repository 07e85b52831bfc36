"""An independent geometric solution of the built-in hands and their claws, for the tests.

Plain numpy geometry written for the tests: the arm tip as the intersection of two circles (the
paper's Fig. 4 and 5), the claw's feature turned with the arm, the clearance to the pipe's centre
by elementary distances, and the first crossing by a dense scan and bisection. None of it goes
through the loop description, the generated functions or pipeclamp.contact.
"""

import math

import numpy as np


def _tip(h, s):
    """Arm pivot and tip (loop frame) for the built-in loops, from two circles; the branch nearest
    the design's start angle at stroke[0], then the nearest to the previous solution."""
    g = h.geometry
    l1, l2, l3 = g["l1"], g["l2"], g["l3"]
    if h.loop.name == "eq1":
        O, B = np.array([0.0, 0.0]), np.array([s, l3])
    else:
        O, B = np.array([0.0, l3]), np.array([s, 0.0])
    d = np.linalg.norm(B - O)
    a = (l1**2 - l2**2 + d**2) / (2 * d)
    hh = math.sqrt(l1**2 - a**2)
    u = (B - O) / d
    perp = np.array([-u[1], u[0]])
    return O, [O + a * u + hh * perp, O + a * u - hh * perp], B


def _arm_angles(h, s_grid):
    ref = math.radians(h.p1_start_deg)
    start = (math.cos(ref), math.sin(ref)) if h.loop.name == "eq1" else (math.cos(ref), -math.sin(ref))
    prev = np.array(start) * h.geometry["l1"]
    out = []
    for s in s_grid:
        O, cands, _ = _tip(h, s)
        A = min(cands, key=lambda c: np.linalg.norm(c - O - prev))
        prev = A - O
        out.append(math.atan2(prev[1], prev[0]))
    return O, np.array(out)


def face_distances(claw, O, theta, C):
    """Distance from C to each contact face of the claw (the pad's or roller's surface, each face of
    a V, a ray from the apex), m."""
    c, s = math.cos(theta), math.sin(theta)
    P = O + np.array([c * claw.point[0] - s * claw.point[1], s * claw.point[0] + c * claw.point[1]])
    if claw.kind != "v_block":
        return [np.linalg.norm(C - P) - claw.radius]
    dists = []
    for sign in (1, -1):
        ang = theta + math.radians(claw.bisector_deg + sign * claw.half_angle_deg)
        u = np.array([math.cos(ang), math.sin(ang)])
        t = max(0.0, float(np.dot(C - P, u)))
        dists.append(np.linalg.norm(C - (P + t * u)))
    return dists


def _clearance(claw, O, theta, C):
    return min(face_distances(claw, O, theta, C))


def independent_contact(h, od, n=4001):
    """(s where the claw first comes within od/2 of the pipe's centre, or None), by scan and bisection."""
    s = np.linspace(*h.stroke, n)
    O, th = _arm_angles(h, s)
    C = np.array(h.pipe_center)
    c = np.array([_clearance(h.claw, O, t, C) for t in th])
    k = np.nonzero(c <= od / 2)[0]
    if len(k) == 0 or k[0] == 0:
        return None
    lo, hi = s[k[0] - 1], s[k[0]]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        O2, th2 = _arm_angles(h, np.array([lo, mid]))
        if _clearance(h.claw, O2, th2[1], C) <= od / 2:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)
