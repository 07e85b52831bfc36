"""The static clamp: normal forces on the pipe at the contact stroke, two ways, with joint friction.

At the contact stroke the cylinder force F (whole hand, positive extending) holds the claws
against the pipe, whose centre stays at ``pipe_center``. Each claw takes F/claws.

**Virtual work** on the contact point's Jacobian (:mod:`.features`): a virtual rod displacement
ds turns each arm by theta' ds and moves the claw's material point at contact face j by
dT_j = theta' perp(T_j - O) ds, closing the face's gap by r_j ds, r_j = normal_j . dT_j/ds
(= -d gap_j/ds, the derived velocity ratio times the lever of the normal about the pivot). With
normal forces N_j, per claw

    F/claws + P_friction = sum_j N_j r_j

where P_friction (<= 0) is the power of the joint friction per unit rod speed. One face in
contact: N = (F/claws + P_friction) / r. Two faces at once (a pipe that seats the V): the split
follows their compliance, N_j proportional to r_j (equal contact stiffness: the penetrations are
r_j ds), N_j = lambda * r_j.

**Newton-Euler**, independently, from the positions alone: the balance of forces and moments of
the arm (pivot reaction R_P, coupler force, the contact forces -N_j * normal_j at T_j, the joint
friction torques), the coupler (R_A at the tip, R_B at the rod pin) and the half rod (its share
of F along the rod's line, R_B, the guide's normal force N_g): eight linear equations in
R_P, R_A, R_B, N_g and the normal forces as extra unknowns (with one compatibility row
N_i r_j = N_j r_i per extra face).

**Seated** (``seated=True``): the pipe's centre is free along the symmetry line (unit u; across it
the mirror claws hold it on the line). A V-block then holds the pipe only where it touches both
faces (:func:`.solve.seated_contact`: the centre at R / sin(half_angle) from the apex along the
bisector, shifted d from ``pipe_center``), and with frictionless faces the pipe's balance along the
line fixes the split instead of the compliance: with the virtual rod displacement ds and the pipe's
virtual displacement dd along u each face's gap changes by -r_j ds + (n_j . u) dd, so per claw

    F/claws + P_friction = sum_j N_j r_j,        0 = sum_j N_j (n_j . u)

(two equations for the two faces' N_j; the line force is zero by construction). Newton-Euler takes
the second equation in place of the compatibility row.

Joint friction (``friction=True``) follows the multibody model (:mod:`pipeclamp_derive.multibody`):
a revolute joint resists its relative rotation with mu * pin_radius * |R|, the guide the rod's
sliding with mu * |N_g|; here mu is the design's static coefficient (the friction law's largest
value, reached as the claws come to rest on the pipe: the worst case), each joint resisting the
closing motion. Friction and reactions are solved together by fixed-point iteration from the
frictionless solution (the friction terms are small against the reactions' moments).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from .. import pipes as _pipes
from ..errors import InfeasibleError, InputError
from ..numeric import MAX_FORCE
from .kinematics import claw_kinematics
from .solve import Contact, contact as solve_contact, seated_contact

#: Fixed-point iterations of the friction solution, and its relative tolerance.
FRICTION_ITERATIONS = 200
FRICTION_TOLERANCE = 1e-14


def _cross(a, b) -> float:
    return a[0] * b[1] - a[1] * b[0]


@dataclass(frozen=True)
class Balance:
    """A Newton-Euler solution per claw: reactions (vectors, N), the guide's normal force N_g (N),
    the normal forces (N, per contact) or the cylinder force share (N), and the friction terms."""

    pivot: tuple[float, float]
    arm_coupler: tuple[float, float]
    coupler_rod: tuple[float, float]
    rod_guide: float
    normal_forces: tuple[float, ...]
    force_half: float
    friction_power: float  # W per unit rod speed (m/s), per claw: <= 0
    iterations: int

    def reaction_magnitudes(self) -> dict:
        return {"pivot": math.hypot(*self.pivot), "arm_coupler": math.hypot(*self.arm_coupler),
                "coupler_rod": math.hypot(*self.coupler_rod), "rod_guide": abs(self.rod_guide)}


def newton_euler(hand, cfg, frame, contacts=(), force_half: float | None = None, moment: float = 0.0,
                 mu: float = 0.0, line=None) -> Balance:
    """Solve the static balance of one claw at configuration ``cfg`` (a one-point Configuration).

    ``contacts``: (point, normal, rate) of each face in contact; with contacts, ``force_half``
    (N, the claw's share of the cylinder force) is given and the normal forces are unknowns;
    without, the arm carries ``moment`` (N*m, a generalized force -moment on phi1, as in Eq. 9) and
    the force share is the unknown. ``mu``: joint friction coefficient (0: none). ``line``: a unit
    vector u along the symmetry line: two faces split by the pipe's balance along it (a pipe free along
    the line, sum_j N_j (n_j . u) = 0) instead of by their compliance.
    """
    O = frame.pivot
    A = (float(cfg.tip[0][0]), float(cfg.tip[1][0]))
    B = (float(cfg.pin[0][0]), float(cfg.pin[1][0]))
    e = frame.rod_direction
    he = math.hypot(*e)
    ng = (-e[1] / he, e[0] / he)
    a = (A[0] - O[0], A[1] - O[1])
    b = (B[0] - A[0], B[1] - A[1])
    m = len(contacts)
    n_unknown = 7 + (m if m else 1)
    M = np.zeros((max(8, 8 + m - 1), n_unknown))
    rhs = np.zeros(M.shape[0])
    RP, RA, RB, NG, X = 0, 2, 4, 6, 7
    # arm: forces, then moments about its pivot
    M[0, RP], M[0, RA] = 1.0, -1.0
    M[1, RP + 1], M[1, RA + 1] = 1.0, -1.0
    M[2, RA], M[2, RA + 1] = a[1], -a[0]  # (A - O) x (-R_A)
    for j, (t, n, _) in enumerate(contacts):
        M[0, X + j] = -n[0]
        M[1, X + j] = -n[1]
        M[2, X + j] = -_cross((t[0] - O[0], t[1] - O[1]), n)
    arm_p1 = claw_kinematics(hand).mount.arm_p1
    rhs[2] = moment * arm_p1  # the torque -moment*arm_p1 moved to the right-hand side
    # coupler: forces, then moments about the tip
    M[3, RA], M[3, RB] = 1.0, -1.0
    M[4, RA + 1], M[4, RB + 1] = 1.0, -1.0
    M[5, RB], M[5, RB + 1] = b[1], -b[0]  # (B - A) x (-R_B)
    # half rod: along its line (s), and across it (the guide)
    M[6, RB], M[6, RB + 1] = e[0], e[1]
    M[7, RB], M[7, RB + 1], M[7, NG] = ng[0], ng[1], 1.0
    if m:
        rhs[6] = -force_half
        if line is not None and m == 2:  # the pipe free along the line: sum_j N_j (n_j . u) = 0
            for j, (_, n, _) in enumerate(contacts):
                M[8, X + j] = n[0] * line[0] + n[1] * line[1]
        else:
            for j in range(1, m):  # compatibility: N_j r_0 - N_0 r_j = 0
                M[7 + j, X + j] = contacts[0][2]
                M[7 + j, X] = -contacts[j][2]
    else:
        M[6, X] = 1.0
    w1 = float(cfg.dtheta_ds[0])
    w2 = float(cfg.dcoupler_ds[0])
    sig = (np.sign(w1), np.sign(w2 - w1), np.sign(w2))
    pins = hand.pin_radius

    def friction_terms(z):
        TP = -mu * sig[0] * pins.pivot * math.hypot(z[RP], z[RP + 1])
        TA = -mu * sig[1] * pins.arm_coupler * math.hypot(z[RA], z[RA + 1])
        TB = -mu * sig[2] * pins.coupler_rod * math.hypot(z[RB], z[RB + 1])
        fg = -mu * abs(z[NG])  # the rod slides toward increasing s as the claws close
        f = np.zeros(M.shape[0])
        f[2] = TP - TA
        f[5] = TA + TB
        f[6] = fg
        return f, TP * w1 + TA * (w2 - w1) + TB * w2 + fg

    z = np.linalg.solve(M, rhs)
    it = 0
    power = 0.0
    if mu > 0:
        for it in range(1, FRICTION_ITERATIONS + 1):
            f, power = friction_terms(z)
            z_new = np.linalg.solve(M, rhs - f)
            done = np.max(np.abs(z_new - z)) <= FRICTION_TOLERANCE * max(1.0, float(np.max(np.abs(z_new))))
            z = z_new
            if done:
                break
        else:
            raise InfeasibleError(f"hand '{hand.name}': the joint friction locks the mechanism at s = "
                                  f"{float(cfg.s[0]):.6g} m (the friction solution does not converge)")
        f, power = friction_terms(z)
    z = [float(v) for v in z]
    pairs = ((z[RP], z[RP + 1]), (z[RA], z[RA + 1]), (z[RB], z[RB + 1]), z[NG])
    if m:
        return Balance(*pairs, tuple(z[X:X + m]), float(force_half), float(power), it)
    return Balance(*pairs, (), z[X], float(power), it)


def virtual_work(rates, force_half: float, friction_power: float = 0.0) -> tuple[float, ...]:
    """Normal forces (N) of the faces in contact from virtual work (module docstring)."""
    r = np.asarray(rates, dtype=float)
    lam = (force_half + friction_power) / float(np.sum(r * r))
    return tuple(float(x) for x in lam * r)


def seated_forces(rates, lines, force_half: float, friction_power: float = 0.0) -> tuple[float, float]:
    """Normal forces (N) of a V-block's two faces holding a pipe free along the symmetry line (module
    docstring, seated): sum_j N_j r_j = force_half + friction_power, sum_j N_j (n_j . u) = 0;
    ``lines`` the n_j . u."""
    (r1, r2), (c1, c2) = rates, lines
    det = r1 * c2 - r2 * c1
    if det == 0:
        raise InfeasibleError("the V-block's faces are both normal to the symmetry line: the seated split is undefined")
    q = force_half + friction_power
    return q * c2 / det, -q * c1 / det


def cylinder_force(hand, pressure: float | None = None, force: float | None = None) -> tuple[float, float | None]:
    """(cylinder force N, supply pressure Pa or None): ``force`` as given, or ``pressure`` (default the
    hand's supply's: its compensator's setting, else the design's ``supply_pressure``) on the bore less the return pressure on the annulus. InputError unless it closes
    the claws (> 0: they close as the rod extends)."""
    if pressure is not None and force is not None:
        raise InputError("give a pressure (Pa) or a force (N), not both")
    if force is not None:
        if isinstance(force, bool) or not isinstance(force, numbers.Real) or not math.isfinite(force) or force <= 0:
            raise InputError(f"force: must be a finite number > 0 N (the claws close as the rod extends), got {force!r}")
        if force > MAX_FORCE:
            raise InputError(f"force: must be at most {MAX_FORCE:g} N, got {float(force):g} N")
        return float(force), None
    ret = hand.hydraulics.return_pressure if hand.hydraulics is not None else 0.0
    if pressure is None:
        if hand.hydraulics is None:
            raise InputError(f"hand '{hand.name}': no hydraulics in the design; give a pressure (Pa) or a force (N)")
        from ..supply.model import hand_supply

        pressure = hand_supply(hand).pressure
    if isinstance(pressure, bool) or not isinstance(pressure, numbers.Real) or not math.isfinite(pressure):
        raise InputError(f"pressure: must be a finite number in Pa, got {pressure!r}")
    from ..design.schema import RANGES

    top = RANGES["pressure"][1]
    if pressure > top:  # the design file's range of a supply pressure (1e308 Pa gave 1e302 MPa and 1e305 kN)
        raise InputError(f"pressure: must be at most {top:g} Pa (a supply pressure's range in a design file), got "
                         f"{float(pressure):g} Pa")
    cyl = hand.cylinder
    f = float(pressure) * cyl.bore_area - ret * cyl.annulus_area
    if f <= 0:
        low = ret * cyl.annulus_area / cyl.bore_area
        raise InputError(f"pressure: must exceed {low:g} Pa (the return pressure {ret:g} Pa on the annulus) to close "
                         f"the claws, got {float(pressure):g} Pa")
    return f, float(pressure)


def pressure_for_force(hand, force: float) -> float:
    """The supply pressure (Pa) that gives the cylinder force ``force`` (N) on the bore, the return
    pressure acting on the annulus."""
    ret = hand.hydraulics.return_pressure if hand.hydraulics is not None else 0.0
    cyl = hand.cylinder
    return (force + ret * cyl.annulus_area) / cyl.bore_area


@dataclass(frozen=True)
class Clamp:
    """The static clamp of a hand on a pipe (SI units; per claw where it says so).

    ``normal_forces``: per claw, per contact face (face order of :class:`~.claw.Claw`), N;
    ``clamp_force``: their sum over both claws (each acts along a radius of the pipe), N;
    ``mechanical_advantage``: clamp_force / force; ``newton_euler``: the same normal forces from
    the Newton-Euler balance; ``friction_reduction``: the share of the frictionless clamping force
    that joint friction takes (with ``joint_friction``); ``hold_axial`` (N) and ``hold_torque``
    (N*m): the grip's friction capacity along and about the pipe's axis; ``arm_moment``: the pipe's
    reaction on each arm as the moment M of Eq. 9 (generalized force -M on phi1), N*m;
    ``line_force``: the claws' resultant on the pipe, N, along the symmetry line (positive in the
    rod pin's direction of motion as s grows; across the line the mirror claws cancel), which
    whatever holds the pipe's centre takes; ``seated``: the pipe's centre free along the line
    (module docstring), ``pipe_shift`` (m) its shift from ``pipe_center`` along the line (positive
    in the line force's direction), 0 with the centre held.
    """

    contact: Contact
    force: float
    pressure: float | None
    joint_friction: bool
    normal_forces: tuple[tuple[float, ...], ...]
    newton_euler: tuple[tuple[float, ...], ...]
    clamp_force: float
    frictionless_clamp_force: float
    reactions: dict
    grip_friction: float
    hold_axial: float
    hold_torque: float
    arm_moment: float
    toggle_distance: float | None
    line_force: float = 0.0
    pipe_shift: float = 0.0
    seated: bool = False
    _hand: object = field(default=None, repr=False, compare=False)

    @property
    def mechanical_advantage(self) -> float:
        return self.clamp_force / self.force

    @property
    def friction_reduction(self) -> float:
        return 1.0 - self.clamp_force / self.frictionless_clamp_force

    def holding(self, stand_length: float = _pipes.STAND_LENGTH, safety_factor: float = 2.0) -> dict:
        """The grip against the pipe's weight (a stand of ``stand_length`` m held by this hand alone):
        ``pipe_weight`` (N), ``holding_margin`` (hold_axial / weight) and the supply pressure (Pa)
        that gives ``safety_factor`` (None without a catalogue weight), and whether that pressure is
        within the hand's supply pressure and its relief pressure (``within_supply``, ``within_relief``)."""
        stand_length = _pipes.check_stand_length(stand_length)
        x = safety_factor
        if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x) or x <= 0:
            raise InputError(f"safety_factor: must be a finite number > 0, got {x!r}")
        w = self.contact.pipe.weight(stand_length)
        out = {"stand_length": float(stand_length), "pipe_weight": w, "holding_margin": None,
               "safety_factor": float(safety_factor), "pressure_for_safety_factor": None,
               "within_supply": None, "within_relief": None}
        if w is not None:
            out["holding_margin"] = self.hold_axial / w
            force = safety_factor * w / (self.grip_friction * self.mechanical_advantage)
            p = out["pressure_for_safety_factor"] = pressure_for_force(self._hand, force)
            if self._hand.hydraulics is not None:  # the hand's supply and relief pressures (as sea-state flags them)
                from ..supply import hand_supply

                sup = hand_supply(self._hand)
                out["within_supply"] = bool(p <= sup.pressure)
                out["within_relief"] = bool(p <= sup.relief_pressure)
        return out

    def as_dict(self) -> dict:
        c = self.contact
        return {
            "hand": c.hand,
            "pipe": c.pipe.name,
            "pipe_od": c.pipe.od,
            "s_contact": c.s_contact,
            "phi1_contact": c.phi1_contact,
            "force": self.force,
            "pressure": self.pressure,
            "normal_forces": [list(n) for n in self.normal_forces],
            "clamp_force": self.clamp_force,
            "mechanical_advantage": self.mechanical_advantage,
            "transmission_angle": math.degrees(c.transmission_angle),
            "hold_axial": self.hold_axial,
            "hold_torque": self.hold_torque,
            "grip_friction": self.grip_friction,
            "joint_friction": self.joint_friction,
            "friction_reduction": self.friction_reduction if self.joint_friction else None,
            "clamp_force_newton_euler": sum(sum(n) for n in self.newton_euler),
            "arm_moment": self.arm_moment,
            "reactions": self.reactions,
            "toggle_distance": self.toggle_distance,
            "line_force": self.line_force,
            "seated": self.seated,
            "pipe_shift_m": self.pipe_shift,
            "stroke_left_m": c.stroke_left,
            "stroke_reserve_m": c.stroke_reserve,
            "warnings": list(c.warnings),
            "faces": c.as_dict()["faces"],
        }


def clamp(hand, pipe, pressure: float | None = None, force: float | None = None, friction: bool = False,
          seated: bool = False) -> Clamp:
    """The static clamp of ``hand`` on ``pipe`` (module docstring): from ``force`` (N) or ``pressure``
    (Pa, default the hand's supply's pressure, :func:`cylinder_force`); ``friction``: with the joint friction;
    ``seated``: the pipe's centre free along the symmetry line (module docstring, a V-block claw only)."""
    F, p = cylinder_force(hand, pressure, force)
    shift = 0.0
    if seated:
        ct, shift = seated_contact(hand, _pipes.get(pipe))
    else:
        ct = solve_contact(hand, _pipes.get(pipe))
    kin = claw_kinematics(hand)
    cfg = kin.at(np.array([ct.s_contact]))
    frame = kin.frame
    active = [f for f in ct.faces if f["active"]]
    rates = [-f["rate"] for f in active]
    if min(rates) <= 0:
        raise InfeasibleError(f"hand '{hand.name}': at the contact with {ct.pipe.name} the cylinder cannot press the "
                              "claws on the pipe (a face in contact does not close as the rod extends)")
    contacts = [(f["point"], f["normal"], r) for f, r in zip(active, rates)]
    half = F / hand.claws
    mu = 0.0
    if friction:
        if hand.friction is None:
            raise InputError(f"hand '{hand.name}' has no friction data (it comes from the design's [friction])")
        mu = hand.friction.static
    e = frame.rod_direction
    u = (e[0] / math.hypot(*e), e[1] / math.hypot(*e))
    line = u if seated else None
    lines = [n[0] * u[0] + n[1] * u[1] for _, n, _ in contacts]

    def split(power=0.0):
        return seated_forces(rates, lines, half, power) if seated else virtual_work(rates, half, power)

    free = newton_euler(hand, cfg, frame, contacts, half, line=line)
    bal = newton_euler(hand, cfg, frame, contacts, half, mu=mu, line=line) if mu > 0 else free
    vw = split(bal.friction_power)
    if seated and min(vw) <= 0:
        raise InfeasibleError(f"hand '{hand.name}': pipe {ct.pipe.name} seated in the V-blocks is not held (a face's "
                              "normal force would pull: the pipe rolls off along the symmetry line)")
    if min(vw) <= 0:
        raise InfeasibleError(f"hand '{hand.name}': the joint friction takes the whole cylinder force at the contact "
                              f"with {ct.pipe.name}: no clamping force")

    def per_face(values):
        it = iter(values)
        return tuple(next(it) if f["active"] else 0.0 for f in ct.faces)

    normal = tuple(per_face(vw) for _ in range(hand.claws))
    ne = tuple(per_face(bal.normal_forces) for _ in range(hand.claws))
    total = float(sum(sum(n) for n in normal))
    settings = hand.contact_settings
    torsion = ct.pipe.radius * sum(sum(n) for n in normal) if hand.claw.grips_torsion else 0.0
    torque = sum(_cross((t[0] - frame.pivot[0], t[1] - frame.pivot[1]), (-n[0] * N, -n[1] * N))
                 for (t, n, _), N in zip(contacts, vw))
    from .mechanism import toggle_ahead

    along = sum(N * (n[0] * e[0] + n[1] * e[1]) for (_, n, _), N in zip(contacts, vw)) / math.hypot(*e)
    return Clamp(ct, F, p, bool(friction), normal, ne, total, float(hand.claws * sum(split())),
                 bal.reaction_magnitudes(), settings.friction, settings.friction * total, settings.friction * torsion,
                 -torque * kin.mount.arm_p1, toggle_ahead(hand, ct.s_contact), float(hand.claws * along),
                 float(shift), bool(seated), _hand=hand)
