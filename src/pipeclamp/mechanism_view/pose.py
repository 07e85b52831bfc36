"""The joint coordinates of a hand at a stroke position: both claws, the rod and the cylinder body.

Claw 1's points are the loop's solution at s (the generated ``position`` function's phi1, phi2 and
the partial sums of the loop's vectors, :mod:`pipeclamp.contact.linkage`): the arm's ``pivot`` on
the frame, its ``tip`` (the arm-coupler joint) and the rod ``pin`` (the coupler-rod joint). Claw 2
is claw 1's mirror image about the hand's symmetry line (the rod pin's line through ``pin0`` along
``rod_direction``, :class:`~pipeclamp.contact.linkage.Frame`): a point p maps to
pin0 + 2 ((p - pin0) . e) e - (p - pin0), e the line's unit direction; both claws share the pin.

The claw's feature (:class:`~pipeclamp.contact.claw.Claw`, arm frame) is placed by the arm's
direction angle theta: a point (x, y) of the arm frame is pivot + R(theta) (x, y). A V's faces are
drawn from its apex along theta + bisector +- half_angle. The contact point is the point of the
face nearest the pipe's centre (:func:`pipeclamp.contact.features.faces`).

The cylinder (drawn, not part of the loop's equations, which end at the pin): the rod runs from the
pin back along the symmetry line by the stroke length plus half the bore to the piston; the body
(the barrel, as wide as the bore) is fixed, from just behind the piston at the stroke start to just
in front of it at the stroke end, so that the piston stays inside it over the whole stroke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import pipes as _pipes
from ..contact import features
from ..contact.kinematics import claw_kinematics, require_claw
from ..errors import InputError

#: A V's faces are drawn this many pipe radii long (at least :data:`MIN_FACE` m).
FACE_RADII = 1.4
MIN_FACE = 0.03


def _pt(x, y) -> tuple[float, float]:
    return (float(np.ravel(x)[0]), float(np.ravel(y)[0]))


def mirror(point, pin0, e) -> tuple[float, float]:
    """``point`` reflected about the line through ``pin0`` along ``e`` (module docstring)."""
    h = math.hypot(*e)
    ux, uy = e[0] / h, e[1] / h
    dx, dy = point[0] - pin0[0], point[1] - pin0[1]
    d = dx * ux + dy * uy
    return (pin0[0] + 2 * d * ux - dx, pin0[1] + 2 * d * uy - dy)


def _rot(theta: float, p) -> tuple[float, float]:
    c, s = math.cos(theta), math.sin(theta)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


@dataclass(frozen=True)
class ClawPose:
    """One claw (m, loop frame): joints, the arm's direction ``theta`` (rad), the feature's outline
    (``kind``, ``point``: apex / roller centre / pad point, ``radius``, ``faces``: for a V the far
    ends of its two faces) and the ``contact_point`` (None without a pipe)."""

    pivot: tuple[float, float]
    tip: tuple[float, float]
    pin: tuple[float, float]
    theta: float
    kind: str
    point: tuple[float, float]
    radius: float
    faces: tuple[tuple[float, float], ...] = ()
    contact_point: tuple[float, float] | None = None


@dataclass(frozen=True)
class Pose:
    """A hand at piston coordinate ``s`` (m): ``claws`` (two :class:`ClawPose`), the ``piston`` and the
    barrel's ``barrel_back``/``barrel_front`` centre points and ``bore`` (m), the pipe's ``center``
    and ``radius`` (None without a pipe), the symmetry line (``pin0``, ``rod_direction``)."""

    hand: str
    s: float
    claws: tuple[ClawPose, ClawPose]
    piston: tuple[float, float]
    barrel_back: tuple[float, float]
    barrel_front: tuple[float, float]
    bore: float
    rod_diameter: float
    pipe_center: tuple[float, float] | None
    pipe_radius: float | None
    pin0: tuple[float, float]
    rod_direction: tuple[float, float]
    extra: dict = field(default_factory=dict)

    def joints(self) -> dict:
        """{"claw1": {"pivot", "tip", "pin"}, "claw2": {...}} (m, loop frame)."""
        return {f"claw{k + 1}": {"pivot": c.pivot, "tip": c.tip, "pin": c.pin} for k, c in enumerate(self.claws)}


def check_s(hand, s) -> float:
    """``s`` (m) within the hand's stroke (default its start)."""
    lo, hi = hand.stroke
    if s is None:
        return float(lo)
    if isinstance(s, bool) or not isinstance(s, (int, float)) or not math.isfinite(s) or not lo <= s <= hi:
        raise InputError(f"s: must be a number in the stroke [{lo:g}, {hi:g}] m, got {s!r}")
    return float(s)


def _claw1(hand, kin, s: float, center, radius):
    cfg = kin.at(np.array([s]))
    pivot = _pt(*cfg.pivot) if not isinstance(cfg.pivot[0], float) else cfg.pivot
    tip, pin = _pt(*cfg.tip), _pt(*cfg.pin)
    theta = float(np.ravel(cfg.theta)[0])
    claw = hand.claw
    off = _rot(theta, claw.point)
    point = (pivot[0] + off[0], pivot[1] + off[1])
    ends: tuple = ()
    if claw.kind == "v_block":
        length = max(MIN_FACE, FACE_RADII * (radius if radius else 0.05))
        b, a = math.radians(claw.bisector_deg), math.radians(claw.half_angle_deg)
        ends = tuple((point[0] + length * math.cos(theta + b + sd * a), point[1] + length * math.sin(theta + b + sd * a))
                     for sd in (1.0, -1.0))
    contact = None
    if center is not None:
        fs = features.faces(claw, pivot, np.array([theta]), center, radius)
        k = int(np.argmin([float(np.ravel(f["gap"])[0]) for f in fs]))
        contact = _pt(*fs[k]["point"])
    return ClawPose(pivot, tip, pin, theta, claw.kind, point, float(claw.radius), ends, contact)


def _mirrored(c: ClawPose, pin0, e) -> ClawPose:
    m = lambda p: None if p is None else mirror(p, pin0, e)  # noqa: E731
    ang = math.atan2(e[1], e[0])
    return ClawPose(m(c.pivot), m(c.tip), c.pin, 2 * ang - c.theta, c.kind, m(c.point), c.radius,
                    tuple(m(p) for p in c.faces), m(c.contact_point))


def pose(hand, s=None, pipe=None, center=None) -> Pose:
    """The :class:`Pose` of ``hand`` at ``s`` (m, default the stroke start) with ``pipe`` (a catalogue
    name, an outside diameter in m, a Pipe, or None) centred at ``center`` (m, loop frame; default the
    design's ``pipe_center``); InputError for a hand without a claw or an s outside the stroke."""
    require_claw(hand)
    s = check_s(hand, s)
    kin = claw_kinematics(hand)
    fr = kin.frame
    p = _pipes.get(pipe) if pipe is not None else None
    if p is None:
        center = None
    else:
        center = tuple(hand.pipe_center) if center is None else (float(center[0]), float(center[1]))
    c1 = _claw1(hand, kin, s, center, p.radius if p is not None else 0.0)
    c2 = _mirrored(c1, fr.pin0, fr.rod_direction)
    e = fr.rod_direction
    h = math.hypot(*e)
    ux, uy = e[0] / h, e[1] / h
    lo, hi = hand.stroke
    bore = hand.cylinder.bore
    rod_len = (hi - lo) + 0.5 * bore
    piston = (c1.pin[0] - rod_len * ux, c1.pin[1] - rod_len * uy)
    # the pin at the stroke ends lies (s - lo) / h along e from pin0 (e is the pin's displacement per unit s)
    start = (fr.pin0[0] - rod_len * ux, fr.pin0[1] - rod_len * uy)
    travel = (hi - lo) * h
    margin = 0.1 * bore
    back = (start[0] - margin * ux, start[1] - margin * uy)
    front = (start[0] + (travel + margin) * ux, start[1] + (travel + margin) * uy)
    return Pose(hand.name, s, (c1, c2), piston, back, front, bore, hand.cylinder.rod, center,
                p.radius if p is not None else None, fr.pin0, e)
