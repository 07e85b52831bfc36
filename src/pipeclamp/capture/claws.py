"""Contact between one hand's claws and the stand: normal forces, friction, their generalized forces.

The hand's plane is horizontal at its height h below the elevator; a point (X, Y) of the world's
horizontal plane (:mod:`.stand`) is the point pipe_center + X u + Y n of the hand's loop frame,
u the unit direction of the symmetry line (the rod pin's motion as s grows) and n = perp(u). The
pipe's centre there is the stand's axis point c(h). Claw 1 sees the pipe at C; claw 2, the mirror
image of claw 1 about the symmetry line, is treated as claw 1 seeing the mirrored pipe
m(C) = pin0 + 2((C - pin0).u) u - (C - pin0), its forces and velocities mapped back by the
same reflection.

Per contact face (:func:`pipeclamp.contact.features.faces`: both faces of a V, a roller, a pad)
with gap g(q, s), overlap delta = -g:

* normal force, the unilateral compliant law of :mod:`pipeclamp.contact.dynamics` (ADAMS IMPACT,
  exponent 1): N = max(0, k delta + STEP(delta, 0, 0, d, c) delta') where delta > 0, else 0;
  its generalized forces are N dg/d(q, s) (CasADi's exact gradients of the gap);
* tangential force, Coulomb friction regularized at the slip velocity v_eps:
  F_t = -mu N v_t / sqrt(v_t^2 + v_eps^2) along t = perp(normal), v_t the slip velocity of the
  pipe's surface point S = C - r normal (Omega x S, :func:`.stand.point_velocity`) against the
  claw's point T (theta' perp(T - O)); mu is the design's grip friction for pads and V faces;
  a roller rolls, and its bearing's friction torque mu_b r_b N opposes the roller's turning,
  a tangential force mu_b (r_b / rho) N at the contact (``ROLLER_BEARING_FRACTION`` = r_b/rho,
  mu_b the design's dynamic joint friction), so a roller gives no torque about the pipe's axis
  beyond that. F_t acts on the pipe at S (generalized force F_t t . dv_S/dq') and its reaction
  on the claw at T (on s: -F_t t . dv_T/ds').

The power of these forces is -(loss) exactly: the contact's spring energy k delta^2/2, its loss
(N - k delta) delta' >= 0 and the friction's mu N v_t^2 / sqrt(v_t^2 + v_eps^2) >= 0 close the
energy balance. The friction's axial (vertical) part is left out: the hands do not move along
the pipe.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from ..contact import features
from ..contact.kinematics import claw_kinematics
from ..contact.linkage import casadi_ops
from . import stand as _stand

#: Slip velocity at which the regularized Coulomb friction reaches 1/sqrt(2) of mu N, m/s.
SLIP_VELOCITY = 1e-3
#: A roller's bearing radius over its radius.
ROLLER_BEARING_FRACTION = 0.4


@dataclass(frozen=True)
class HandPlane:
    """A hand in the capture: the hand, its height below the elevator (m), the loop frame's map."""

    hand: object
    height: float

    @property
    def frame(self):
        return claw_kinematics(self.hand).frame

    def axes(self):
        e = self.frame.rod_direction
        h = math.hypot(*e)
        u = (e[0] / h, e[1] / h)
        return u, (-u[1], u[0])

    def to_loop(self, X, Y):
        """The world's horizontal point (X, Y) in the loop frame (numbers or expressions)."""
        (ux, uy), (nx, ny) = self.axes()
        c = self.hand.pipe_center
        return (c[0] + X * ux + Y * nx, c[1] + X * uy + Y * ny)


def _mirror(p, pin0, u):
    dx, dy = p[0] - pin0[0], p[1] - pin0[1]
    d = dx * u[0] + dy * u[1]
    return (pin0[0] + 2 * d * u[0] - dx, pin0[1] + 2 * d * u[1] - dy)


def _mirror_vec(v, u):
    d = v[0] * u[0] + v[1] * u[1]
    return (2 * d * u[0] - v[0], 2 * d * u[1] - v[1])


def contact_terms(plane: HandPlane, q, qd, s, sdot, radius: float, friction: bool = True) -> dict:
    """CasADi expressions of the claws' contact with the stand (module docstring): ``Qq`` (3), ``Qs``,
    ``claw_normal`` (per claw, the sum of its faces' normal forces, N), ``energy`` (J), ``contact_loss``
    and ``friction_loss`` (W), ``gaps`` (per claw and face, m)."""
    hand = plane.hand
    st = hand.contact_settings
    k, c, dd = st.stiffness, st.damping, st.damping_depth
    claw = hand.claw
    if claw.kind == "roller":
        mu = (hand.friction.dynamic if hand.friction is not None else 0.3) * ROLLER_BEARING_FRACTION
    else:
        mu = st.friction
    ops = casadi_ops()
    kin = claw_kinematics(hand)
    theta, dtheta_ds, _, _, pivot = kin.symbolic(s)
    fr = kin.frame
    u, n = plane.axes()
    c3 = _stand.axis_point(q, plane.height)
    C = plane.to_loop(c3[0], c3[1])
    coords = ca.vertcat(q, s)
    rates = ca.vertcat(qd, sdot)
    Qq = ca.SX.zeros(3)
    Qs = 0
    energy = closs = floss = 0
    claw_normal, gaps = [], []
    theta_dot = dtheta_ds * sdot
    for j in (0, 1):
        Cm = C if j == 0 else _mirror(C, fr.pin0, u)
        fs = features.faces(claw, pivot, theta, Cm, radius, ops)
        total = 0
        gj = []
        for f in fs:
            g = f["gap"]
            delta = -g
            ddelta = -ca.jtimes(g, coords, rates)
            xi = ca.fmin(ca.fmax(delta / dd, 0), 1)
            N = ca.if_else(delta > 0, ca.fmax(k * delta + c * xi * xi * (3 - 2 * xi) * ddelta, 0), 0)
            spring = ca.if_else(delta > 0, k * delta, 0)
            grad = ca.gradient(g, coords)
            Qq = Qq + N * grad[:3]
            Qs = Qs + N * grad[3]
            energy = energy + 0.5 * spring * ca.fmax(delta, 0)
            closs = closs + (N - spring) * ddelta
            total = total + N
            gj.append(g)
            if friction and mu > 0:
                nx_, ny_ = f["normal"]
                tx_, ty_ = -ny_, nx_
                # the pipe's surface point at the contact, in the claw's (mirrored) frame, then in the world
                Sm = (Cm[0] - radius * nx_, Cm[1] - radius * ny_)
                S = Sm if j == 0 else _mirror(Sm, fr.pin0, u)
                pc = hand.pipe_center
                S3 = ca.vertcat((S[0] - pc[0]) * u[0] + (S[1] - pc[1]) * u[1],
                                (S[0] - pc[0]) * n[0] + (S[1] - pc[1]) * n[1], c3[2])
                v3 = _stand.point_velocity(q, qd, S3)
                vl = (v3[0] * u[0] + v3[1] * n[0], v3[0] * u[1] + v3[1] * n[1])  # loop frame
                vm = vl if j == 0 else _mirror_vec(vl, u)
                T = f["point"]
                vT = (-theta_dot * (T[1] - pivot[1]), theta_dot * (T[0] - pivot[0]))
                vt = (vm[0] - vT[0]) * tx_ + (vm[1] - vT[1]) * ty_
                Ft = -mu * N * vt / ca.sqrt(vt * vt + SLIP_VELOCITY ** 2)
                fm = (Ft * tx_, Ft * ty_)
                fl = fm if j == 0 else _mirror_vec(fm, u)
                f3 = ca.vertcat(fl[0] * u[0] + fl[1] * u[1], fl[0] * n[0] + fl[1] * n[1], 0)
                Qq = Qq + ca.mtimes(ca.jacobian(v3, qd).T, f3)
                dvT = (-dtheta_ds * (T[1] - pivot[1]), dtheta_ds * (T[0] - pivot[0]))
                Qs = Qs - (fm[0] * dvT[0] + fm[1] * dvT[1])
                floss = floss + mu * N * vt * vt / ca.sqrt(vt * vt + SLIP_VELOCITY ** 2)
        claw_normal.append(total)
        gaps.append(gj)
    return {"Qq": Qq, "Qs": Qs, "claw_normal": claw_normal, "energy": energy, "contact_loss": closs,
            "friction_loss": floss, "gaps": gaps, "center": C}
