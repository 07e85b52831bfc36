"""The stand as a rigid body hanging from the elevator: a spherical joint, gravity, three angles.

World frame W (m): origin at the elevator's pin E (the stand's top end, on its axis), Z up; X and Y
horizontal, X along the hands' symmetry lines in the direction the rod pins move as the hands
close (toward the pipe), Y = Z x X. The stand's orientation is R(q) = Rx(a) Ry(b) Rz(psi),
q = (a, b, psi) (rad): a and b swing it (the axis hangs along -R e_z), psi turns it about its axis.
The point of the axis at depth h below E (a hand's height) is

    c(h) = -h R e_z = (-h sin b, h sin a cos b, -h cos a cos b).

The body's angular velocity in its own frame is omega = vee(R^T dR/dt); the kinetic energy
T = omega^T I omega / 2 with the inertia about E of a thick-walled tube of length L, mass m,
outside and inside radii ro, ri: I_t = m (L^2/3 + (ro^2 + ri^2)/4) about a transverse axis through
E, I_a = m (ro^2 + ri^2)/2 about its own axis; the potential V = -m g (L/2) cos a cos b. The
equations of motion are Lagrange's, M(q) q'' = Q + dT/dq - (d/dq (dT/dq')) q' - dV/dq with
M = d^2 T/dq'^2, formed by CasADi's algorithmic differentiation of T and V (exact, no series).
Small swings about the hanging position have omega_0 = sqrt(m g (L/2) / I_t) (the physical
pendulum), which the tests check.

The mass comes from the catalogue's nominal mass per length times the stand's length; the
inside radius from the steel's cross-section, ri^2 = ro^2 - (mass per length) / (pi rho_steel).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from .. import pipes as _pipes
from ..errors import InputError

#: Gravity, m/s^2, and the density of steel, kg/m^3.
GRAVITY = 9.80665
STEEL_DENSITY = 7850.0


@dataclass(frozen=True)
class Stand:
    """The stand: ``pipe`` (catalogue entry), ``length`` (m), ``mass`` (kg), radii ``ro``, ``ri`` (m)."""

    pipe: _pipes.Pipe
    length: float
    mass: float
    ro: float
    ri: float

    @property
    def inertia_transverse(self) -> float:
        """I_t about a transverse axis through the elevator's pin, kg*m^2."""
        return self.mass * (self.length ** 2 / 3 + (self.ro ** 2 + self.ri ** 2) / 4)

    @property
    def inertia_axial(self) -> float:
        """I_a about the stand's axis, kg*m^2."""
        return self.mass * (self.ro ** 2 + self.ri ** 2) / 2

    @property
    def pendulum_frequency(self) -> float:
        """omega_0 = sqrt(m g (L/2) / I_t), rad/s: the small swing without contact."""
        return math.sqrt(self.mass * GRAVITY * 0.5 * self.length / self.inertia_transverse)


def make_stand(pipe, length: float = _pipes.STAND_LENGTH, mass_scale: float = 1.0) -> Stand:
    """The stand of ``pipe`` (a catalogue name) and ``length`` m; ``mass_scale`` multiplies its mass and
    inertias (a test's "much heavier" pipe)."""
    p = _pipes.get(pipe)
    if p.mass_per_length is None:
        raise InputError(f"pipe: {p.name} has no catalogue mass; give a catalogue size (e.g. 5in)")
    length = _pipes.check_stand_length(length)  # the range clamp and sea-state take
    if not (isinstance(mass_scale, (int, float)) and math.isfinite(mass_scale) and mass_scale > 0):
        raise InputError(f"mass_scale: must be a number > 0, got {mass_scale!r}")
    ro = p.radius
    ri2 = ro * ro - p.mass_per_length / (math.pi * STEEL_DENSITY)
    if ri2 <= 0:
        raise InputError(f"pipe: {p.name}'s mass per length is more than a solid bar's")
    return Stand(p, float(length), p.mass_per_length * length * mass_scale, ro, math.sqrt(ri2))


def rotation(q):
    """R(q) = Rx(a) Ry(b) Rz(psi) as a CasADi 3x3 expression."""
    a, b, c = q[0], q[1], q[2]
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)), ca.horzcat(0, ca.sin(a), ca.cos(a)))
    ry = ca.vertcat(ca.horzcat(ca.cos(b), 0, ca.sin(b)), ca.horzcat(0, 1, 0), ca.horzcat(-ca.sin(b), 0, ca.cos(b)))
    rz = ca.vertcat(ca.horzcat(ca.cos(c), -ca.sin(c), 0), ca.horzcat(ca.sin(c), ca.cos(c), 0), ca.horzcat(0, 0, 1))
    return ca.mtimes([rx, ry, rz])




def axis_point(q, h):
    """c(h): the axis point at depth h below the elevator's pin (world, m)."""
    return -h * ca.mtimes(rotation(q), ca.DM([0.0, 0.0, 1.0]))


def energies(stand: Stand, q, qd):
    """(T, V): kinetic and potential energy (J) as CasADi expressions of q, q'."""
    R = rotation(q)
    Rd = ca.SX.zeros(3, 3)
    jac = ca.jacobian(ca.vec(R), q)
    for i in range(3):
        Rd = Rd + ca.reshape(jac[:, i], 3, 3) * qd[i]
    W = ca.mtimes(R.T, Rd)  # skew: body-frame angular velocity
    w = ca.vertcat(W[2, 1], W[0, 2], W[1, 0])
    It, Ia = stand.inertia_transverse, stand.inertia_axial
    T = 0.5 * (It * (w[0] ** 2 + w[1] ** 2) + Ia * w[2] ** 2)
    V = -stand.mass * GRAVITY * 0.5 * stand.length * ca.cos(q[0]) * ca.cos(q[1])
    return T, V


def point_velocity(q, qd, point):
    """The world velocity (m/s) of the stand's material point at ``point`` (world, m): Omega x point,
    Omega = dR/dt R^T."""
    R = rotation(q)
    Rd = ca.SX.zeros(3, 3)
    jac = ca.jacobian(ca.vec(R), q)
    for i in range(3):
        Rd = Rd + ca.reshape(jac[:, i], 3, 3) * qd[i]
    return ca.mtimes(ca.mtimes(Rd, R.T), point)


def equations_of_motion(stand: Stand, q, qd, Q):
    """q'' (3) from Lagrange's equations with the generalized forces ``Q`` (3, N*m)."""
    T, V = energies(stand, q, qd)
    dT_dqd = ca.gradient(T, qd)
    M = ca.jacobian(dT_dqd, qd)
    rhs = Q + ca.gradient(T, q) - ca.mtimes(ca.jacobian(dT_dqd, q), qd) - ca.gradient(V, q)
    return ca.solve(M, rhs)


def initial_angles(offset, velocity, h: float):
    """(q, q') that put the axis point at depth ``h`` at the horizontal ``offset`` (X, Y), m, moving at
    ``velocity`` (VX, VY), m/s (the inverse of :func:`axis_point`'s horizontal part)."""
    X, Y = offset
    VX, VY = velocity
    if abs(X) >= h or abs(Y) >= h:
        raise InputError(f"offset: ({X:g}, {Y:g}) m is beyond the reach of a stand hanging {h:g} m above the hands")
    b = -math.asin(X / h)
    a = math.asin(Y / (h * math.cos(b)))
    bd = -VX / (h * math.cos(b))
    ad = (VY / h + math.sin(a) * math.sin(b) * bd) / (math.cos(a) * math.cos(b))
    return [a, b, 0.0], [ad, bd, 0.0]
