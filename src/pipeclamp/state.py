"""Results of an evaluation: the state of one hand at given piston motion."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Output fields with their units, in the order of ``pipeclamp eval --json``.
STATE_FIELDS: dict[str, str] = {
    "s": "m",
    "sdot": "m/s",
    "sddot": "m/s^2",
    "moment": "N*m",
    "phi1": "rad",
    "phi2": "rad",
    "dphi1": "rad/s",
    "dphi2": "rad/s",
    "ddphi1": "rad/s^2",
    "ddphi2": "rad/s^2",
    "force": "N",
    "force_paper": "N",
}


class HandState(NamedTuple):
    """Kinematics and equivalent-model force of one hand (floats, or arrays of one shape).

    Attributes (SI): ``s`` piston coordinate (m), ``sdot`` (m/s), ``sddot``
    (m/s^2), ``moment`` resisting moment per arm (N*m); ``phi1`` arm angle and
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
