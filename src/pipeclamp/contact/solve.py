"""The contact stroke: where the claws first touch a pipe as the hand closes, and the hand's reach.

The claws are open at ``stroke[0]`` and close as the rod extends. The clearance c(s) (the largest
pipe radius that fits, :meth:`~.kinematics.Configuration.clearance`) is evaluated on a grid over
the stroke through the generated position and ratio functions; a pipe of radius r = D/2 first
touches where c(s) falls to r. That crossing is bracketed on the grid and solved by Newton's
method on c(s) - r with the exact derivative c'(s) (the active face's gap rate, from the contact
point's Jacobian), kept inside the bracket by bisection, to 1e-14 m.

A pipe reaches the claws if it fits the open claws (D/2 <= c(stroke[0])) and c falls to D/2
within the stroke: the reachable outside diameters run from 2 * min c to 2 * c(stroke[0]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import pipes as _pipes
from ..errors import InfeasibleError
from .kinematics import claw_kinematics

#: Grid points over the stroke on which the first crossing is bracketed.
GRID = 401
#: Faces whose gap at the contact stroke is within this (m) of zero are in contact.
ACTIVE_TOLERANCE = 1e-9
#: Newton/bisection stops when the bracket is this narrow, m.
S_TOLERANCE = 1e-14
#: The rod travel a clamped pipe should leave before the stroke end (wear of the claws and the pipe's
#: out-of-roundness take it up; the cylinder's end cushioning sits there): the larger of these, m and
#: share of the stroke (:func:`stroke_reserve`).
STROKE_RESERVE_MIN, STROKE_RESERVE_SHARE = 2e-3, 0.05


def stroke_reserve(hand) -> float:
    """The rod travel (m) a contact should leave before the stroke end: the larger of
    :data:`STROKE_RESERVE_MIN` and :data:`STROKE_RESERVE_SHARE` of the stroke."""
    return max(STROKE_RESERVE_MIN, STROKE_RESERVE_SHARE * (hand.stroke[1] - hand.stroke[0]))


@dataclass(frozen=True)
class Reach:
    """The outside diameters (m) a hand clamps within its stroke: ``od_min`` (touching at the
    clearance's minimum, usually the stroke end) to ``od_max`` (touching at the open position);
    ``pipes`` the catalogue sizes in that range."""

    hand: str
    od_min: float
    od_max: float
    pipes: tuple[str, ...]

    def describe(self) -> str:
        return (f"it reaches outside diameters {self.od_min:.6g} to {self.od_max:.6g} m "
                f"({self.od_min / 0.0254:.3f} to {self.od_max / 0.0254:.3f} in)")

    def as_dict(self) -> dict:
        return {"od_min_m": self.od_min, "od_max_m": self.od_max, "pipes": list(self.pipes)}


@dataclass(frozen=True)
class Contact:
    """Where a hand's claws first touch a pipe (SI; points in the loop frame, claw 1).

    ``s_contact`` (m), ``phi1_contact`` (rad); ``faces``: per contact face of one claw, its
    ``gap`` (m, 0 where it touches), ``active`` (in contact), ``point`` (m), ``normal`` (unit,
    the direction in which the claw pushes the pipe) and ``rate`` (d gap/ds, m/m: negative as the
    claws close); ``dtheta_ds`` the arm's turning rate (rad/m); ``transmission_angle`` (rad, the acute angle
    between arm and coupler, pi/2 best); ``stroke_left`` (m) the rod travel from the contact to the
    stroke end and ``stroke_reserve`` (m) what it should be at least (:func:`stroke_reserve`);
    ``warnings``: in words, a contact closer to the stroke end than that.
    """

    hand: str
    pipe: _pipes.Pipe
    s_contact: float
    phi1_contact: float
    faces: tuple[dict, ...]
    dtheta_ds: float
    transmission_angle: float
    reach: Reach
    stroke_left: float = math.inf
    stroke_reserve: float = 0.0

    @property
    def warnings(self) -> tuple[str, ...]:
        if self.stroke_left >= self.stroke_reserve:
            return ()
        return (f"hand '{self.hand}': pipe {self.pipe.name} is touched {self.stroke_left * 1e3:.3g} mm before the "
                f"stroke end, less than the {self.stroke_reserve * 1e3:.3g} mm reserve (the larger of "
                f"{STROKE_RESERVE_MIN * 1e3:g} mm and {100 * STROKE_RESERVE_SHARE:g} % of the stroke): claw wear or "
                "an oval pipe leaves the clamp on the stroke end",)

    @property
    def arm_speed_ratio(self) -> float:
        """|dphi1/ds| at contact, rad/m: the arm's speed per piston speed."""
        return abs(self.dtheta_ds)

    def as_dict(self) -> dict:
        return {
            "hand": self.hand,
            "pipe": self.pipe.name,
            "pipe_od": self.pipe.od,
            "s_contact": self.s_contact,
            "phi1_contact": self.phi1_contact,
            "transmission_angle": math.degrees(self.transmission_angle),
            "stroke_left_m": self.stroke_left,
            "stroke_reserve_m": self.stroke_reserve,
            "warnings": list(self.warnings),
            "faces": [{"active": bool(f["active"]), "gap": f["gap"], "point": list(f["point"]),
                       "normal": list(f["normal"]), "gap_rate": f["rate"]} for f in self.faces],
        }


def _grid(hand):
    kin = claw_kinematics(hand)
    s = np.linspace(hand.stroke[0], hand.stroke[1], GRID)
    c, _ = kin.at(s).clearance(hand.claw, hand.pipe_center)
    return kin, s, c


def _clearance_at(kin, hand, s: float):
    c, rate = kin.at(np.array([s])).clearance(hand.claw, hand.pipe_center)
    return float(c[0]), float(rate[0])


def _solve(f, a: float, b: float, fa: float, fb: float) -> float:
    """A root of f (returning value, derivative) in [a, b] with f(a) > 0 >= f(b)."""
    x = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
    for _ in range(200):
        if not a < x < b:
            x = 0.5 * (a + b)
        v, d = f(x)
        if v > 0:
            a = x
        else:
            b = x
        if v == 0 or b - a <= S_TOLERANCE:
            return x if v == 0 else b
        x = x - v / d if d != 0 and math.isfinite(d) else 0.5 * (a + b)
    return b


def reach(hand) -> Reach:
    """The outside diameters ``hand`` clamps within its stroke (see the module docstring)."""
    kin, s, c = _grid(hand)
    k = int(np.argmin(c))
    cmin = float(c[k])
    if 0 < k < len(s) - 1:  # an interior minimum: golden-section search around the grid's
        lo, hi = float(s[k - 1]), float(s[k + 1])
        g = (math.sqrt(5) - 1) / 2
        for _ in range(80):
            x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
            if _clearance_at(kin, hand, x1)[0] < _clearance_at(kin, hand, x2)[0]:
                hi = x2
            else:
                lo = x1
        cmin = min(cmin, _clearance_at(kin, hand, 0.5 * (lo + hi))[0])
    od_min, od_max = max(0.0, 2 * cmin), 2 * float(c[0])
    names = tuple(p.name for p in _pipes.CATALOGUE if od_min <= p.od <= od_max)
    return Reach(hand.name, od_min, od_max, names)


def _faces_at(cfg, claw, centre, radius: float) -> tuple[dict, ...]:
    """The faces of ``claw`` on a pipe of ``radius`` centred at ``centre`` in the one-point
    configuration ``cfg``, as a :class:`Contact` holds them (gap m, active, point m, normal, rate)."""
    return tuple({
        "gap": float(f["gap"][0]),
        "active": bool(float(f["gap"][0]) <= ACTIVE_TOLERANCE),
        "point": (float(f["point"][0][0]), float(f["point"][1][0])),
        "normal": (float(f["normal"][0][0]), float(f["normal"][1][0])),
        "rate": float(f["rate"][0]),
    } for f in cfg.faces(claw, centre, radius))


def contact(hand, pipe) -> Contact:
    """Where ``hand``'s claws first touch ``pipe`` as the hand closes (see the module docstring).

    InfeasibleError (one line, with the hand's reach) where the pipe does not fit the open claws
    or the claws do not reach it within the stroke.
    """
    pipe = _pipes.get(pipe)
    kin, s, c = _grid(hand)
    r = pipe.radius
    below = np.nonzero(c <= r)[0]
    if len(below) == 0 or below[0] == 0:
        rc = reach(hand)
        why = "does not fit the open claws" if len(below) and below[0] == 0 else "is too small for the claws to reach"
        raise InfeasibleError(f"hand '{hand.name}': pipe {pipe.name} (outside diameter {pipe.od:.6g} m) {why}; "
                              f"{rc.describe()}")
    j = int(below[0])
    if c[j] == r:
        sc = float(s[j])
    else:
        sc = _solve(lambda x: (lambda v: (v[0] - r, v[1]))(_clearance_at(kin, hand, x)),
                    float(s[j - 1]), float(s[j]), float(c[j - 1] - r), float(c[j] - r))
    cfg = kin.at(np.array([sc]))
    faces = _faces_at(cfg, hand.claw, hand.pipe_center, r)
    return Contact(hand.name, pipe, sc, float(cfg.phi1[0]), faces, float(cfg.dtheta_ds[0]),
                   float(cfg.transmission_angle()[0]), reach(hand), float(hand.stroke[1] - sc), stroke_reserve(hand))


def _seat_offset(hand, kin, s, radius):
    """(cross-line offset (m), its rate d/ds (m/m), along-line position (m)) of a V-block's seat
    point at strokes ``s`` (array): the point R / sin(half_angle) from the apex along the bisector,
    where a pipe of ``radius`` touches both faces, measured from ``pipe_center`` across and along the
    symmetry line (unit u along the rod's direction; across: u turned by +90 deg)."""
    cfg = kin.at(np.asarray(s, dtype=float))
    claw = hand.claw
    ox, oy = cfg.pivot
    th = np.asarray(cfg.theta, dtype=float)
    c, si = np.cos(th), np.sin(th)
    qx = ox + c * claw.point[0] - si * claw.point[1]
    qy = oy + si * claw.point[0] + c * claw.point[1]
    reach_v = radius / math.sin(math.radians(claw.half_angle_deg))
    phi = th + math.radians(claw.bisector_deg)
    px, py = qx + reach_v * np.cos(phi), qy + reach_v * np.sin(phi)
    e = kin.frame.rod_direction
    he = math.hypot(*e)
    ux, uy = e[0] / he, e[1] / he
    wx, wy = hand.pipe_center[0], hand.pipe_center[1]
    across = (px - wx) * -uy + (py - wy) * ux
    # the seat point is fixed in the arm: dP/ds = theta' perp(P - O), perp(v) = (-v_y, v_x)
    w = np.asarray(cfg.dtheta_ds, dtype=float)
    rate = w * (-(py - oy) * -uy + (px - ox) * ux)
    along = (px - wx) * ux + (py - wy) * uy
    return across, rate, along


def seated_contact(hand, pipe) -> tuple[Contact, float]:
    """Where ``hand``'s claws first hold ``pipe`` with its centre free along the symmetry line:
    (the :class:`Contact` at the shifted centre, the shift d (m) of the centre from ``pipe_center``
    along the line, positive in the rod pin's direction of motion as s grows).

    A V-block holds a pipe free along the line only where it touches both faces (frictionless, the
    two normal forces' components along the line cancel): its centre at R / sin(half_angle) from
    the apex along the bisector, on the line. That seat point's offset across the line is solved for
    the stroke s (bracketed on the contact grid, the root nearest the fixed-centre contact stroke,
    safeguarded Newton to :data:`S_TOLERANCE`); d is the seat point's position along the line.
    A pad or roller has no such seat: InfeasibleError naming the direction the pipe is pushed.
    InfeasibleError also where the fixed-centre contact is out of reach (:func:`contact`) or the
    seat point does not cross the line within the stroke.
    """
    pipe = _pipes.get(pipe)
    fixed = contact(hand, pipe)
    if hand.claw.kind != "v_block":
        f = fixed.faces[0]
        kin = claw_kinematics(hand)
        e = kin.frame.rod_direction
        nu = (f["normal"][0] * e[0] + f["normal"][1] * e[1]) / math.hypot(*e)
        way = "in the rod pin's direction of motion" if nu > 0 else "against the rod pin's direction of motion"
        raise InfeasibleError(f"hand '{hand.name}': a {hand.claw.kind} claw has no seat for pipe {pipe.name} with its "
                              f"centre free along the symmetry line: the claws push it out along the line, {way} "
                              f"(a share {abs(nu):.3g} of each normal force); the seated clamp needs a v_block claw")
    kin = claw_kinematics(hand)
    r = pipe.radius
    s = np.linspace(hand.stroke[0], hand.stroke[1], GRID)
    h, _, _ = _seat_offset(hand, kin, s, r)
    change = np.nonzero(np.sign(h[:-1]) * np.sign(h[1:]) <= 0)[0]
    if not len(change):
        raise InfeasibleError(f"hand '{hand.name}': pipe {pipe.name} finds no seat in the V-blocks within the stroke "
                              "(the point where it would touch both faces does not reach the symmetry line)")
    j = int(change[np.argmin(np.abs(s[change] - fixed.s_contact))])

    def at(x):
        v, d, _ = _seat_offset(hand, kin, np.array([x]), r)
        return float(v[0]), float(d[0])

    a, b = float(s[j]), float(s[j + 1])
    fa, fb = float(h[j]), float(h[j + 1])
    if fa == 0:
        sc = a
    elif fb == 0:
        sc = b
    else:
        sign = 1.0 if fa > 0 else -1.0  # _solve wants f(a) > 0 >= f(b)
        sc = _solve(lambda x: tuple(sign * v for v in at(x)), a, b, sign * fa, sign * fb)
    shift = float(_seat_offset(hand, kin, np.array([sc]), r)[2][0])
    e = kin.frame.rod_direction
    he = math.hypot(*e)
    centre = (hand.pipe_center[0] + shift * e[0] / he, hand.pipe_center[1] + shift * e[1] / he)
    cfg = kin.at(np.array([sc]))
    faces = _faces_at(cfg, hand.claw, centre, r)
    if not all(f["active"] for f in faces):
        raise InfeasibleError(f"hand '{hand.name}': pipe {pipe.name}'s seat in the V-blocks lies beyond a face's end "
                              "(it does not touch both faces there)")
    ct = Contact(hand.name, pipe, sc, float(cfg.phi1[0]), faces, float(cfg.dtheta_ds[0]),
                 float(cfg.transmission_angle()[0]), fixed.reach, float(hand.stroke[1] - sc), stroke_reserve(hand))
    return ct, shift
