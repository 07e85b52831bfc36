"""The claw's contact feature and the design-wide contact settings (immutable descriptions).

A hand's claw carries one contact feature, fixed on the loop vector named ``arm``, in the arm
frame (origin at the arm's pivot, x along the arm from pivot to tip, y 90 deg counter-clockwise
from x):

* ``pad``: a contact point (``radius`` 0) or a rounded pad of ``radius`` that does not turn;
* ``roller``: a roller of ``radius`` whose axis is parallel to the pipe's: it touches when its
  centre is D/2 + radius from the pipe's centre, and rolls, so it gives no torsional grip;
* ``v_block``: a V with its apex at ``point``, opening along ``bisector`` (deg, arm frame), each
  face ``half_angle`` (deg) from the bisector; face 1 lies at bisector + half_angle, face 2 at
  bisector - half_angle.

The second claw of a hand is the mirror image of the first about the hand's symmetry line (the
line along which the rod pin moves); the pipe's centre ``pipe_center`` lies on that line.
"""

from __future__ import annotations

from dataclasses import dataclass

#: The kinds of contact feature.
KINDS = ("pad", "roller", "v_block")
#: Default grip friction coefficient between the claws and the pipe (steel on steel, dry, scaled).
GRIP_FRICTION = 0.2
#: Default stiffness of one contact in the dynamic (penalty) contact model, N/m.
CONTACT_STIFFNESS = 1.0e8
#: Default damping of one contact in the dynamic contact model, N*s/m.
CONTACT_DAMPING = 5.0e3
#: Default overlap at which the contact's damping is full (ADAMS IMPACT's dmax), m.
DAMPING_DEPTH = 1.0e-6


@dataclass(frozen=True)
class Claw:
    """A claw's contact feature; lengths in m in the arm frame, angles in deg (see the module)."""

    kind: str
    point: tuple[float, float]
    radius: float = 0.0
    bisector_deg: float | None = None
    half_angle_deg: float | None = None

    @property
    def faces(self) -> int:
        """Contact faces of one claw: 2 for a V-block, else 1."""
        return 2 if self.kind == "v_block" else 1

    @property
    def grips_torsion(self) -> bool:
        """Whether friction at this feature resists the pipe turning about its axis (a roller rolls)."""
        return self.kind != "roller"

    def to_table(self) -> dict:
        """The claw as a design-file table (``[hands.NAME.claw]``)."""
        t: dict = {"kind": self.kind, "point": list(self.point), "radius": self.radius}
        if self.kind == "v_block":
            t["bisector"] = self.bisector_deg
            t["half_angle"] = self.half_angle_deg
        return t


@dataclass(frozen=True)
class ContactSettings:
    """The design's ``[contact]`` section: ``friction`` the grip friction coefficient between claws
    and pipe (1); ``stiffness`` (N/m), ``damping`` (N*s/m) and ``damping_depth`` (m, the overlap
    at which the damping is full) of each contact in the dynamic model."""

    friction: float = GRIP_FRICTION
    stiffness: float = CONTACT_STIFFNESS
    damping: float = CONTACT_DAMPING
    damping_depth: float = DAMPING_DEPTH
