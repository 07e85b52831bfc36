"""The points of a hand's linkage from its loop: the arm's pivot and tip, the rod pin, the rod's line.

The loop's vectors named ``arm``, ``coupler`` and ``rod`` (in a loop whose vectors have none of
these names: the vector carrying p1, the one carrying p2, and the one whose length depends on s)
must follow each other around the loop (either way round), as the multibody model requires: walking the loop, the arm runs from its
pivot (on the frame) to its tip, the coupler from the tip to the rod pin, and the rod pin slides
along a fixed line as s changes. The points are partial sums of the loop's vectors at a solved
configuration (s, phi1, phi2), so they hold for numpy arrays and for CasADi expressions alike
(``ops``). The arm's direction angle (pivot to tip, counter-clockwise from the loop's x axis) is
``theta = arm_p1 * phi1 + const``, with ``arm_p1`` = +1 or -1 (loop ``eq1``: theta = phi1; loop
``eq3``: theta = -phi1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..loop import DRIVE, LoopSpec

ROLES = ("arm", "coupler", "rod")


class LinkageError(ValueError):
    """The loop has no arm pivoted on the frame driven through a coupler by a sliding rod."""


class NumpyOps:
    cos, sin, sqrt, arctan2, fmax, fmin, abs = np.cos, np.sin, np.sqrt, np.arctan2, np.fmax, np.fmin, np.abs

    @staticmethod
    def where(c, a, b):
        return np.where(c, a, b)

    @staticmethod
    def either(a, b):
        return np.logical_or(a, b)


def casadi_ops():
    import casadi as ca

    class CasadiOps:
        cos, sin, sqrt, arctan2, fmax, fmin, abs = ca.cos, ca.sin, ca.sqrt, ca.atan2, ca.fmax, ca.fmin, ca.fabs

        @staticmethod
        def where(c, a, b):
            return ca.if_else(c, a, b)

        @staticmethod
        def either(a, b):
            return ca.logic_or(a, b)

    return CasadiOps


@dataclass(frozen=True)
class Mounting:
    """Where the arm, coupler and rod sit in the loop's list of vectors.

    ``forward``: the list runs arm, coupler, rod (else rod, coupler, arm); ``arm_flip`` (+1/-1):
    the arm from pivot to tip is ``arm_flip`` times the loop's arm term; ``arm_p1``: the
    coefficient (+1/-1) of phi1 in the arm's angle; ``coupler_rates``: the coefficients of
    (phi1, phi2) in the coupler's angle.
    """

    arm: int
    coupler: int
    rod: int
    forward: bool
    arm_flip: int
    arm_p1: int
    coupler_rates: tuple[float, float]
    coupler_flip: int


def _roles(loop: LoopSpec) -> tuple[int, int, int]:
    """Indices of the arm, coupler and rod: by name, else (no vector named so) by structure: the
    arm carries p1, the coupler p2, the rod is the one vector whose length depends on s."""
    names = [v.name for v in loop.vectors]
    if any(r in names for r in ROLES):
        for r in ROLES:
            if names.count(r) != 1:
                raise LinkageError(f"the loop '{loop.name}' needs exactly one vector named '{r}' for claws "
                                   f"(its vectors: {', '.join(names)})")
        return tuple(names.index(r) for r in ROLES)  # type: ignore[return-value]
    ia, ib = loop.unknown_vectors
    p1 = [i for i in (ia, ib) if loop.vectors[i].angle.coef.get("p1", 0.0)
          and not loop.vectors[i].angle.coef.get("p2", 0.0)]
    rods = [i for i, v in enumerate(loop.vectors) if DRIVE in v.length.coef]
    if len(p1) != 1 or len(rods) != 1:
        raise LinkageError(f"the loop '{loop.name}': name its vectors arm, coupler and rod for claws")
    arm = p1[0]
    return arm, (ib if arm == ia else ia), rods[0]


def mounting(loop: LoopSpec) -> Mounting:
    """The arm/coupler/rod structure of ``loop``; LinkageError (one line) where it has none."""
    names = [v.name for v in loop.vectors]
    n = len(names)
    i_arm, i_cpl, i_rod = _roles(loop)
    if {i_arm, i_cpl} != set(loop.unknown_vectors):
        raise LinkageError(f"the loop '{loop.name}': the unknown angles must be those of the arm and the coupler")
    if (i_cpl - i_arm) % n == 1 and (i_rod - i_cpl) % n == 1:
        forward = True
    elif (i_arm - i_cpl) % n == 1 and (i_cpl - i_rod) % n == 1:
        forward = False
    else:
        raise LinkageError(f"the loop '{loop.name}': the vectors arm, coupler, rod must follow each other in the loop")
    arm, cpl, rod = loop.vectors[i_arm], loop.vectors[i_cpl], loop.vectors[i_rod]
    for v in (arm, cpl):
        if DRIVE in v.length.coef:
            raise LinkageError(f"the loop '{loop.name}': the arm and coupler lengths must not depend on s")
    if any(rod.angle.coef.get(u, 0.0) for u in ("p1", "p2")):
        raise LinkageError(f"the loop '{loop.name}': the rod must slide along a fixed direction")
    c1, c2 = arm.angle.coef.get("p1", 0.0), arm.angle.coef.get("p2", 0.0)
    if c2 != 0.0 or abs(c1) != 1.0:
        raise LinkageError(f"the loop '{loop.name}': the arm's angle must be +-phi1 plus a constant, got {arm.angle_text!r}")
    walk = 1 if forward else -1
    return Mounting(i_arm, i_cpl, i_rod, forward, walk * arm.sign, int(c1),
                    (cpl.angle.coef.get("p1", 0.0), cpl.angle.coef.get("p2", 0.0)), walk * cpl.sign)


def _vectors(loop: LoopSpec, geometry, s, p1, p2, ops):
    vals = {**geometry, "s": s, "p1": p1, "p2": p2}
    out = []
    for v in loop.vectors:
        length = v.length.evaluate(vals)
        ang = v.angle.evaluate(vals)
        out.append((v.sign * length * ops.cos(ang), v.sign * length * ops.sin(ang)))
    return out


def points(loop: LoopSpec, m: Mounting, geometry, s, p1, p2, ops=NumpyOps) -> dict:
    """The pivot, tip and rod pin (each a pair x, y in m, loop frame) at a solved configuration."""
    vec = _vectors(loop, geometry, s, p1, p2, ops)
    n = len(vec)
    partial = [(0.0 * s, 0.0 * s)]
    for vx, vy in vec[:-1]:
        px, py = partial[-1]
        partial.append((px + vx, py + vy))

    def at(k):
        return partial[k % n]

    if m.forward:  # pivot -> (arm) -> tip -> (coupler) -> pin -> (rod) ...
        pivot, tip, pin = at(m.arm), at(m.arm + 1), at(m.coupler + 1)
    else:  # ... (rod) -> pin -> (coupler) -> tip -> (arm) -> pivot
        pin, tip, pivot = at(m.coupler), at(m.arm), at(m.arm + 1)
    return {"pivot": pivot, "tip": tip, "pin": pin}


def arm_angle(loop: LoopSpec, m: Mounting, geometry, p1, ops=NumpyOps):
    """The arm's direction angle, pivot to tip, rad (counter-clockwise from the loop's x axis)."""
    v = loop.vectors[m.arm]
    ang = v.angle.evaluate({**geometry, "p1": p1, "p2": 0.0 * p1})
    return ang + (0.0 if m.arm_flip > 0 else math.pi)


@dataclass(frozen=True)
class Frame:
    """Fixed points of a hand's linkage (m, loop frame): the arm's ``pivot``; the symmetry line
    through ``pin0`` (the rod pin at the stroke start) along ``rod_direction`` (the rod pin's
    displacement per unit s)."""

    pivot: tuple[float, float]
    pin0: tuple[float, float]
    rod_direction: tuple[float, float]

    @property
    def line_normal(self) -> tuple[float, float]:
        ex, ey = self.rod_direction
        h = math.hypot(ex, ey)
        return (-ey / h, ex / h)

    def offset(self, point) -> float:
        """Signed distance of ``point`` from the symmetry line, m."""
        nx, ny = self.line_normal
        return (point[0] - self.pin0[0]) * nx + (point[1] - self.pin0[1]) * ny

    def describe_line(self) -> str:
        ex, ey = self.rod_direction
        if abs(ey) <= 1e-12 * abs(ex):
            return f"the line y = {self.pin0[1]:.6g} m"
        if abs(ex) <= 1e-12 * abs(ey):
            return f"the line x = {self.pin0[0]:.6g} m"
        return f"the line through ({self.pin0[0]:.6g}, {self.pin0[1]:.6g}) m along ({ex:.6g}, {ey:.6g})"


def frame(loop: LoopSpec, m: Mounting, geometry, stroke, solve) -> Frame:
    """The fixed points from two solved configurations (``solve(s) -> (p1, p2)`` arrays).

    LinkageError if the arm's pivot moves with s or the rod pin does not move along a line.
    """
    s = np.array([stroke[0], 0.5 * (stroke[0] + stroke[1]), stroke[1]])
    p1, p2 = solve(s)
    pts = points(loop, m, geometry, s, p1, p2)
    px, py = (np.asarray(c, dtype=float) for c in pts["pivot"])
    bx, by = (np.asarray(c, dtype=float) for c in pts["pin"])
    scale = max(1.0, float(np.max(np.abs(np.concatenate([px, py, bx, by])))))
    if max(np.ptp(px), np.ptp(py)) > 1e-9 * scale:
        raise LinkageError(f"the loop '{loop.name}': the arm's pivot moves with s; claws need an arm pivoted on the frame")
    e = ((bx[2] - bx[0]) / (s[2] - s[0]), (by[2] - by[0]) / (s[2] - s[0]))
    mid = (0.5 * (bx[0] + bx[2]), 0.5 * (by[0] + by[2]))
    if math.hypot(e[0], e[1]) == 0 or math.hypot(mid[0] - bx[1], mid[1] - by[1]) > 1e-9 * scale:
        raise LinkageError(f"the loop '{loop.name}': the rod pin must move along a straight line as s changes")
    return Frame((float(px[0]), float(py[0])), (float(bx[0]), float(by[0])), (float(e[0]), float(e[1])))
