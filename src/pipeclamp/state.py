"""Results of an evaluation: the state of one hand at given piston motion."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Every field of a HandState after ``hand``: (unit, meaning), in order.
FIELDS: dict[str, tuple[str, str]] = {
    "s": ("m", "piston-rod coordinate"),
    "sdot": ("m/s", "piston-rod speed"),
    "sddot": ("m/s^2", "piston-rod acceleration"),
    "moment": ("N*m", "moment M per arm, generalized force -M on phi1 (Eq. 9)"),
    "phi1": ("rad", "arm angle"),
    "phi2": ("rad", "coupler angle"),
    "dphi1": ("rad/s", "arm angular velocity"),
    "dphi2": ("rad/s", "coupler angular velocity"),
    "ddphi1": ("rad/s^2", "arm angular acceleration"),
    "ddphi2": ("rad/s^2", "coupler angular acceleration"),
    "force": ("N", "cylinder force of the whole hand (2 claws), > 0 pushing toward increasing s"),
    "force_paper": ("N", "the paper's unilateral driving force F (Eq. 9-11)"),
    "dphi1_ds": ("rad/m", "velocity ratio dphi1/ds"),
    "d2phi1_ds2": ("rad/m^2", "derivative of the velocity ratio, d2phi1/ds2"),
}
#: The fields of ``pipeclamp eval --json`` (after ``hand``) with their units, in order.
STATE_FIELDS: dict[str, str] = {k: FIELDS[k][0] for k in list(FIELDS)[:12]}


class HandState(NamedTuple):
    """Kinematics and equivalent-model force of one hand (floats, or arrays of one shape).

    Attributes (SI): ``s`` piston coordinate (m), ``sdot`` (m/s), ``sddot``
    (m/s^2), ``moment`` the moment M on each arm (N*m, a generalized force -M on phi1 as in
    Eq. 9: M > 0 assists the extension where phi1 falls as s grows); ``phi1`` arm angle and
    ``phi2`` coupler angle (rad, as the loop defines them), their rates
    ``dphi1``, ``dphi2`` (rad/s) and accelerations ``ddphi1``, ``ddphi2``
    (rad/s^2); ``dphi1_ds`` velocity ratio (rad/m) and ``d2phi1_ds2`` its
    derivative (rad/m^2); ``force``: cylinder force of the whole hand, two
    claws, rod mass once (N, positive pushing toward increasing s);
    ``force_paper``: the paper's unilateral F, Eq. 9-11 (N).
    """

    hand: str
    s: object
    sdot: object
    sddot: object
    moment: object
    phi1: object
    phi2: object
    dphi1: object
    dphi2: object
    ddphi1: object
    ddphi2: object
    force: object
    force_paper: object
    dphi1_ds: object
    d2phi1_ds2: object

    def as_dict(self) -> dict:
        """JSON-ready dict: ``hand`` and every field of :data:`STATE_FIELDS` (floats or lists)."""
        out: dict = {"hand": self.hand}
        for name in STATE_FIELDS:
            v = getattr(self, name)
            # + 0.0 turns a negative zero (a zero rate times a negative ratio) into 0.0
            out[name] = (v + 0.0).tolist() if isinstance(v, np.ndarray) else float(v) + 0.0
        return out


class Reactions(NamedTuple):
    """Joint reaction forces per claw, magnitudes in N (floats or arrays)."""

    pivot: object
    arm_coupler: object
    coupler_rod: object
    rod_guide: object


class MultibodyState(NamedTuple):
    """The state of the multibody model: the HandState fields (``force`` from the multibody model)
    plus ``reactions`` (per claw, N), ``friction_power`` (W, whole hand, never positive),
    ``force_equivalent`` (N, the equivalent model's force for comparison) and ``residual`` (N*m,
    how well the friction equations were solved)."""

    hand: str
    s: object
    sdot: object
    sddot: object
    moment: object
    phi1: object
    phi2: object
    dphi1: object
    dphi2: object
    ddphi1: object
    ddphi2: object
    force: object
    force_paper: object
    dphi1_ds: object
    d2phi1_ds2: object
    reactions: Reactions
    friction_power: object
    force_equivalent: object
    residual: object

    def as_dict(self) -> dict:
        """JSON-ready: the keys of HandState.as_dict, then ``reactions`` (N) and ``friction_power`` (W)."""
        out = HandState.as_dict(self)  # type: ignore[arg-type]

        def plain(v):
            return (v + 0.0).tolist() if isinstance(v, np.ndarray) else float(v) + 0.0

        out["reactions"] = {k: plain(getattr(self.reactions, k)) for k in Reactions._fields}
        out["friction_power"] = plain(self.friction_power)
        return out
