"""The claws pressing on the pipe in a forward simulation: a stiff, damped, unilateral contact.

Each contact face j (per claw; the second claw mirrors the first) pushes on the pipe, whose centre
stays at ``pipe_center``, with the force of ADAMS's IMPACT function (exponent 1)

    N_j = max(0, k * delta_j + STEP(delta_j, 0, 0, d, c) * d(delta_j)/dt)   where delta_j > 0,
    N_j = 0                                                                 elsewhere,

delta_j = -gap_j the overlap (m), k, c and d the design's ``[contact]`` stiffness (N/m), damping
(N*s/m) and damping depth (m): the damping grows (a cubic STEP) from none at first touch to c at
an overlap of d, so that the force does not jump when the claws strike the pipe. The contact forces enter the equivalent model as the generalized force on s

    Q = claws * sum_j N_j * d(gap_j)/ds                 (negative: it resists the closing)

from the contact point's Jacobian (:mod:`.features`), or, in the moment convention of Eq. 9, the
moment M = -Q / (claws * dphi1/ds) on each arm (generalized force -M on phi1). The energy stored in
the contacts is claws * sum_j k * delta_j^2 / 2 and their loss rate claws * sum_j (N_j - k*delta_j)
* d(delta_j)/dt (>= 0: the damping, and the spring force the unilateral contact does not pull
back), so that the cylinder's work equals the kinetic energy plus the contact energy plus the
loss: the energy balance the tests check.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import pipes as _pipes
from . import features
from .kinematics import claw_kinematics
from .linkage import casadi_ops


@dataclass(frozen=True)
class ContactModel:
    """The contact of ``hand`` with ``pipe``: stiffness (N/m), damping (N*s/m) and the overlap (m) at
    which the damping is full, per contact."""

    hand: object
    pipe: _pipes.Pipe
    stiffness: float
    damping: float
    damping_depth: float

    def terms(self, s, sdot):
        """CasADi expressions at the symbolic ``s`` (m) and ``sdot`` (m/s): ``Q`` (N), ``normal``
        (per face, N, one claw), ``gap`` (per face, m), ``energy`` (J), ``loss_rate`` (W), ``moment`` (N*m)."""
        import casadi as ca

        ops = casadi_ops()
        h = self.hand
        kin = claw_kinematics(h)
        theta, dtheta, dphi1_ds, _, pivot = kin.symbolic(s)
        fs = features.faces(h.claw, pivot, theta, h.pipe_center, self.pipe.radius, ops)
        k, c, d = self.stiffness, self.damping, self.damping_depth
        Q = energy = loss = 0
        normals, gaps = [], []
        for f in fs:
            rate = features.gap_rate(f, pivot, dtheta)
            delta = -f["gap"]
            ddelta = -rate * sdot
            xi = ca.fmin(ca.fmax(delta / d, 0), 1)
            N = ca.if_else(delta > 0, ca.fmax(k * delta + c * xi * xi * (3 - 2 * xi) * ddelta, 0), 0)
            spring = ca.if_else(delta > 0, k * delta, 0)
            Q = Q + h.claws * N * rate
            energy = energy + h.claws * 0.5 * spring * ca.fmax(delta, 0)
            loss = loss + h.claws * (N - spring) * ddelta
            normals.append(N)
            gaps.append(f["gap"])
        return {"Q": Q, "normal": normals, "gap": gaps, "energy": energy, "loss_rate": loss,
                "moment": -Q / (h.claws * dphi1_ds)}


def contact_model(hand, pipe) -> ContactModel:
    """The contact model of ``hand`` with ``pipe`` (a name, diameter or Pipe), settings from the design."""
    st = hand.contact_settings
    return ContactModel(hand, _pipes.get(pipe), st.stiffness, st.damping, st.damping_depth)
