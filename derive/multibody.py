"""The multibody model: every link with its mass and inertia, joint reactions, joint friction.

Per claw, the paper's unilateral arrangement (Fig. 13): the arm (mass m1, centre of mass c1 from
the pivot on the line pivot->tip, inertia J1 about the pivot), the coupler (m2, J2 about its
centre, the centre at mid-length), and half the rod (m_rod / claws) sliding in its guide, driven
by its share of the cylinder force. Newton-Euler equations, written from the loop's geometry (the
loop's vectors named ``arm``, ``coupler`` and ``rod``), give per claw the reactions

* ``pivot``: frame on arm, R_P;   * ``arm_coupler``: arm on coupler, R_A;
* ``coupler_rod``: coupler on rod, R_B;   * ``rod_guide``: the guide's normal force on the rod, N;

and the cylinder force. Elimination leaves two moment equations (arm about its pivot, coupler
about its centre) in the two components of R_B; without friction they are linear and solved in
closed form.

Joint friction as ADAMS models it: a revolute joint resists the relative rotation w with a torque
``mu(w) * pin_radius * |R|``, the guide resists sliding with ``mu(sdot) * |N|``; ``mu`` is
signed with the relative speed: it rises smoothly (a STEP) from -mu_s to mu_s as the speed passes
through +-v_s, then blends (a STEP) from mu_s to mu_d between v_s and 1.5 v_s, and stays mu_d
beyond. Friction torques depend on the reactions and the reactions on them: the two moment
equations are solved together by Newton's method from the frictionless solution, a fixed number of
steps unrolled into the function (its ``residual`` output says how well they converged).

Gravity: the parameters ``gravity_x``, ``gravity_y`` (m/s^2) are gravity's component in the hands'
plane as this claw sees it (0 on a level deck, as in the paper; with a heeled deck the runtime
evaluates the mirror claw with gravity mirrored about the symmetry line, :mod:`pipeclamp.gravity`):
each link's weight enters its Newton-Euler equations, the arm's about its pivot at its centre of mass,
and the half rod's along and across its guide.
"""

from __future__ import annotations

import sympy as sp

from pipeclamp.loop import LoopSpec

from .equivalent_model import add_equivalent_model
from .program import Program
from .symbolic_loop import SymbolicLoop

#: Newton steps unrolled for the friction solution.
NEWTON_STEPS = 6
#: Regularization of reaction magnitudes inside the friction law, N (far below any load here).
EPS_FORCE = sp.Float(1e-9)
ROLES = ("arm", "coupler", "rod")
REACTIONS = ("pivot", "arm_coupler", "coupler_rod", "rod_guide")


class MultibodyError(ValueError):
    pass


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _perp(u):
    return (-u[1], u[0])


def _step(x, x0, h0, x1, h1):
    """ADAMS STEP: cubic from h0 at x0 to h1 at x1, constant outside."""
    xi = (x - x0) / (x1 - x0)
    inner = h0 + (h1 - h0) * xi**2 * (3 - 2 * xi)
    return sp.Piecewise((h0, x <= x0), (h1, x >= x1), (inner, True))


def friction_coefficient(v, mu_s, mu_d, vs):
    """Signed friction coefficient at relative speed v (see the module docstring)."""
    av = sp.Abs(v)
    inner = _step(v, -vs, -mu_s, vs, mu_s)
    blend = sp.sign(v) * _step(av, vs, mu_s, 1.5 * vs, mu_d)
    return sp.Piecewise((inner, av <= vs), (blend, av < 1.5 * vs), (sp.sign(v) * mu_d, True))


def _topology(spec: LoopSpec):
    names = [v.name for v in spec.vectors]
    for r in ROLES:
        if names.count(r) != 1:
            raise MultibodyError(
                f"loop {spec.name}: the multibody model needs exactly one vector named '{r}' "
                f"(vectors: {', '.join(names)})"
            )
    n = len(names)
    i_arm, i_cpl, i_rod = (names.index(r) for r in ROLES)
    ia, ib = spec.unknown_vectors
    if {ia, ib} != {i_arm, i_cpl}:
        raise MultibodyError(f"loop {spec.name}: the unknown angles must be those of the arm and the coupler")
    if (i_cpl - i_arm) % n == 1 and (i_rod - i_cpl) % n == 1:
        forward = True
    elif (i_arm - i_cpl) % n == 1 and (i_cpl - i_rod) % n == 1:
        forward = False
    else:
        raise MultibodyError(f"loop {spec.name}: the vectors arm, coupler, rod must follow each other in the loop")
    for i in (i_arm, i_cpl):
        if "s" in spec.vectors[i].length.coef:
            raise MultibodyError(f"loop {spec.name}: the arm and coupler lengths must not depend on s")
    if any(spec.vectors[i_rod].angle.coef.get(u, 0.0) for u in ("p1", "p2")):
        raise MultibodyError(f"loop {spec.name}: the rod must slide along a fixed direction")
    t = spec.unknown_matrix
    k_arm = 0 if ia == i_arm else 1
    if t[0][1 - k_arm] != 0:
        raise MultibodyError(f"loop {spec.name}: phi1 must be the arm's angle (up to sign and offset)")
    return i_arm, i_cpl, i_rod, forward, k_arm, t[0][k_arm]


def multibody_program(spec: LoopSpec, claws: int = 2, friction: bool = True) -> Program:
    """State program of the multibody model: kinematics, equivalent force, multibody force, reactions."""
    i_arm, i_cpl, i_rod, forward, k_arm, sigma = _topology(spec)
    sl = SymbolicLoop(spec)
    prog = add_equivalent_model(sl.kinematics_program(f"{spec.name}_multibody"), claws)
    sym = {str(s): s for s, _ in prog.steps}
    inp = {str(s): s for s, _, _ in prog.inputs}
    s, sdot, sddot, moment = (inp[k] for k in ("s", "sdot", "sddot", "moment"))

    m1, c1, m2, J2 = sp.symbols("m1 c1 m2 J2", positive=True)
    rP, rA, rB = sp.symbols("r_pivot r_arm_coupler r_coupler_rod", positive=True)
    mu_s, mu_d, vs = sp.symbols("mu_static mu_dynamic v_stiction", positive=True)
    gx, gy = sp.symbols("gravity_x gravity_y", real=True)
    J1 = next(p for p, _, _ in prog.params if str(p) == "J1")
    m_rod = next(p for p, _, _ in prog.params if str(p) == "m_rod")
    prog.params += [
        (m1, "kg", "arm mass"),
        (c1, "m", "arm centre of mass from its pivot, on the line pivot->tip"),
        (m2, "kg", "coupler mass"),
        (J2, "kg*m^2", "coupler inertia about its centre of mass (at mid-length)"),
        (rP, "m", "pin radius of the pivot (arm to frame)"),
        (rA, "m", "pin radius of the arm-coupler joint"),
        (rB, "m", "pin radius of the coupler-rod joint"),
        (mu_s, "1", "static friction coefficient"),
        (mu_d, "1", "dynamic friction coefficient"),
        (vs, "rad/s or m/s", "stiction transition speed"),
        (gx, "m/s^2", "gravity's in-plane component along the loop frame's x, as this claw sees it (0: level)"),
        (gy, "m/s^2", "gravity's in-plane component along the loop frame's y, as this claw sees it (0: level)"),
    ]

    # unit vectors along the arm (pivot -> tip) and the coupler (arm tip -> rod pin)
    # the link vectors of the loop are sign * L * (cA, sA) (A: first unknown vector); walking the
    # loop forward, arm then coupler then rod; backward, the vectors point the other way
    links = {}
    for role, i in (("arm", i_arm), ("coupler", i_cpl)):
        v = spec.vectors[i]
        k = 0 if i == spec.unknown_vectors[0] else 1
        c, si = (sym["cA"], sym["sA"]) if k == 0 else (sym["cB"], sym["sB"])
        orient = v.sign * (1 if forward else -1)
        length = sl.linear(v.length, {**sl.params})
        rate = sym["dpsiA_ds" if k == 0 else "dpsiB_ds"]
        rate2 = sym["d2psiA_ds2" if k == 0 else "d2psiB_ds2"]
        links[role] = (orient * c, orient * si, length, rate, rate2)
    ux, uy, L1, g_arm, h_arm = links["arm"]
    vx, vy, L2, g_cpl, h_cpl = links["coupler"]
    u1 = (prog.let("u1x", ux), prog.let("u1y", uy))
    u2 = (prog.let("u2x", vx), prog.let("u2y", vy))
    w1 = prog.let("w1", g_arm * sdot)
    w2 = prog.let("w2", g_cpl * sdot)
    al1 = prog.let("al1", h_arm * sdot**2 + g_arm * sddot)
    al2 = prog.let("al2", h_cpl * sdot**2 + g_cpl * sddot)
    # rod direction: the pin moves by e per unit s (frame side of the loop, angles fixed)
    rod = spec.vectors[i_rod]
    ang = sl.linear(rod.angle, {**sl.params})
    dl = sp.nsimplify(rod.length.coef.get("s", 0.0))
    orient_rod = rod.sign * (1 if forward else -1)  # the rod vector points from the pin onward
    e = (sp.simplify(-orient_rod * dl * sp.cos(ang)), sp.simplify(-orient_rod * dl * sp.sin(ang)))
    n = _perp(e)
    # positions relative to the pivot, accelerations (the pivot is fixed)
    A = (L1 * u1[0], L1 * u1[1])
    G2 = (A[0] + L2 / 2 * u2[0], A[1] + L2 / 2 * u2[1])
    B = (A[0] + L2 * u2[0], A[1] + L2 * u2[1])
    p1, p2 = _perp(u1), _perp(u2)
    aA = (L1 * (-(w1**2) * u1[0] + al1 * p1[0]), L1 * (-(w1**2) * u1[1] + al1 * p1[1]))
    aG1 = (c1 * (-(w1**2) * u1[0] + al1 * p1[0]), c1 * (-(w1**2) * u1[1] + al1 * p1[1]))
    aG2 = tuple(prog.let(f"aG2{c}", aA[k] + L2 / 2 * (-(w2**2) * u2[k] + al2 * p2[k])) for k, c in enumerate("xy"))
    aG1 = tuple(prog.let(f"aG1{c}", aG1[k]) for k, c in enumerate("xy"))
    # the arm's torque from the moment: generalized force -M on phi1, phi1 = sigma * psi_arm + const
    tauM = prog.let("tauM", -moment * sigma)
    m_half = m_rod / claws
    J1c = J1  # about the pivot

    def equations(Rb, fric):
        """Moment residuals (arm about pivot, coupler about its centre) and the derived forces."""
        # each link's weight: m (a - g) = the joint forces on it
        Ra = (m2 * (aG2[0] - gx) + Rb[0], m2 * (aG2[1] - gy) + Rb[1])
        Rp = (m1 * (aG1[0] - gx) + Ra[0], m1 * (aG1[1] - gy) + Ra[1])
        N = -(Rb[0] * n[0] + Rb[1] * n[1]) - m_half * (gx * n[0] + gy * n[1])
        if fric:
            # |R| regularized by 1e-9 N so that Newton's Jacobian stays finite where a reaction vanishes
            mag = lambda R: sp.sqrt(R[0] ** 2 + R[1] ** 2 + EPS_FORCE**2)  # noqa: E731
            TP = -friction_coefficient(w1, mu_s, mu_d, vs) * rP * mag(Rp)
            TA = -friction_coefficient(w2 - w1, mu_s, mu_d, vs) * rA * mag(Ra)
            TB = -friction_coefficient(w2, mu_s, mu_d, vs) * rB * mag(Rb)
            fg = -friction_coefficient(sdot, mu_s, mu_d, vs) * sp.Abs(N)
        else:
            TP = TA = TB = fg = sp.Integer(0)
        # arm about the pivot: J1 al1 = tauM + TP - TA + A x (-Ra) + G1 x (m1 g), G1 = c1 u1
        e1 = J1c * al1 - tauM - TP + TA + _cross(A, Ra) - m1 * c1 * _cross(u1, (gx, gy))
        # coupler about its centre: J2 al2 = TA + TB + (A - G2) x Ra + (B - G2) x (-Rb)
        rA_ = (A[0] - G2[0], A[1] - G2[1])
        rB_ = (B[0] - G2[0], B[1] - G2[1])
        e2 = J2 * al2 - TA - TB - _cross(rA_, Ra) + _cross(rB_, Rb)
        return (e1, e2), dict(Ra=Ra, Rp=Rp, N=N, TP=TP, TA=TA, TB=TB, fg=fg)

    # frictionless: linear in Rb -> closed form
    x, y = sp.symbols("_Rbx _Rby", real=True)
    (e1, e2), _ = equations((x, y), False)
    M = sp.Matrix([[sp.diff(e1, x), sp.diff(e1, y)], [sp.diff(e2, x), sp.diff(e2, y)]])
    r0 = sp.Matrix([e1.subs({x: 0, y: 0}), e2.subs({x: 0, y: 0})])
    m11, m12, m21, m22 = (prog.let(f"K{k}", sp.expand(M[i])) for k, i in zip(("11", "12", "21", "22"), range(4)))
    q1, q2 = prog.let("q1", sp.expand(r0[0])), prog.let("q2", sp.expand(r0[1]))
    detK = prog.let("detK", m11 * m22 - m12 * m21)
    Rbx = prog.let("Rb0x", -(m22 * q1 - m12 * q2) / detK)
    Rby = prog.let("Rb0y", -(-m21 * q1 + m11 * q2) / detK)
    Rb = (Rbx, Rby)
    if friction:
        for it in range(NEWTON_STEPS):
            (f1, f2), _ = equations((x, y), True)
            Jm = sp.Matrix([[sp.diff(f1, x), sp.diff(f1, y)], [sp.diff(f2, x), sp.diff(f2, y)]])
            rep = {x: Rb[0], y: Rb[1]}
            F1, F2 = prog.let(f"F1_{it}", f1.subs(rep)), prog.let(f"F2_{it}", f2.subs(rep))
            a11, a12, a21, a22 = (prog.let(f"N{it}_{k}", Jm[i].subs(rep)) for k, i in zip("abcd", range(4)))
            dj = prog.let(f"detN{it}", a11 * a22 - a12 * a21)
            Rb = (prog.let(f"Rb{it + 1}x", Rb[0] - (a22 * F1 - a12 * F2) / dj),
                  prog.let(f"Rb{it + 1}y", Rb[1] - (-a21 * F1 + a11 * F2) / dj))
    (r1, r2), parts = equations(Rb, friction)
    N = prog.let("N_guide", parts["N"])
    fg = prog.let("f_guide", parts["fg"])
    # rod, axial: m_half sddot = F_half + Rb.e + fg + m_half g.e  (Rb: coupler on rod)
    F_half = prog.let("F_half", m_half * sddot - (Rb[0] * e[0] + Rb[1] * e[1]) - fg - m_half * (gx * e[0] + gy * e[1]))
    prog.output("force_multibody", claws * F_half, "N",
                "cylinder force of the whole hand, multibody model, positive pushing toward increasing s")
    mag = lambda R: sp.sqrt(R[0] ** 2 + R[1] ** 2)  # noqa: E731
    prog.output("reaction_pivot", mag(parts["Rp"]), "N", "per claw: force of the frame on the arm at the pivot")
    prog.output("reaction_arm_coupler", mag(parts["Ra"]), "N", "per claw: force between arm and coupler")
    prog.output("reaction_coupler_rod", mag(Rb), "N", "per claw: force between coupler and rod")
    prog.output("reaction_rod_guide", sp.Abs(N), "N", "per claw: normal force of the guide on the rod")
    power = parts["TP"] * w1 + parts["TA"] * (w2 - w1) + parts["TB"] * w2 + fg * sdot
    prog.output("friction_power", claws * power, "W", "power of all joint friction, whole hand (never positive)")
    prog.output("residual", sp.sqrt(r1**2 + r2**2), "N*m", "moment residual of the friction solution")
    return prog
