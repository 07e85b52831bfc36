"""The links' weight in the hands' plane when the deck is heeled (docs/gravity.md).

Convention (SI, angles in deg where the name says so):

* Level deck: the hands' plane (the loop frame x, y) is horizontal and gravity has no component in it.
* A heel ``tilt_deg`` tilts the plane about an in-plane axis; gravity's in-plane component is then
  ``g * sin(tilt)`` along the loop-frame unit vector ``d = (cos beta, sin beta)``, ``beta =
  direction_deg``. The default ``direction_deg = 180`` (:data:`DEFAULT_DIRECTION_DEG`) is the
  vessel's roll axis across the rod axis: gravity pulls along the loop frame's -x, toward the rod's
  retraction in the reference hands. A negative tilt pulls along +x. ``direction_deg = +-90`` pulls
  across the hand's symmetry line, where the two mirrored claws' generalized forces on s cancel.
* Links per claw: the arm (m1 at c1 from the pivot on the line pivot->tip), the coupler (m2 at its
  middle), and once for the whole hand the rod (m_rod, translating with the rod pin). The second
  claw is the first's mirror image about the symmetry line (the rod pin's line, fixed in the frame),
  so its points are ``P0 + R (r - P0)`` with ``R = 2 e e^T - I`` (e the rod's unit direction), and
  its weight's virtual work is the first claw's with gravity mirrored, ``R g``.

The potential ``V(s) = -sum m_i g . r_i(s)`` and the generalized force on s,
``Q_g(s) = -dV/ds = sum m_i g . dr_i/ds``, with dr_i/ds exact from the loop's closed-form velocity
ratios (:meth:`pipeclamp.loop.LoopSpec.solve`). In the force balance of the equivalent model
(Eq. 9-11 written on s) it adds to the cylinder force's side: the cylinder must supply
``force - Q_g``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import InputError
from .pipes import GRAVITY

#: Heels accepted, deg (open interval): by every command's --tilt-deg and sea-state's --static-tilt-deg.
TILT_RANGE_DEG = (-45.0, 45.0)
#: The default direction of gravity's in-plane component, deg from the loop frame's x axis.
DEFAULT_DIRECTION_DEG = 180.0


def check_tilt(tilt_deg, name: str = "tilt_deg") -> float:
    """The heel as a float, deg; InputError outside :data:`TILT_RANGE_DEG` or not a finite number."""
    lo, hi = TILT_RANGE_DEG
    if isinstance(tilt_deg, bool) or not isinstance(tilt_deg, numbers.Real) or not math.isfinite(tilt_deg):
        raise InputError(f"{name}: must be a finite number of deg within ({lo:g}, {hi:g}), got {tilt_deg!r}")
    if not lo < tilt_deg < hi:
        raise InputError(f"{name}: must be within ({lo:g}, {hi:g}) deg, got {float(tilt_deg):g} deg")
    return float(tilt_deg)


def gravity_vector(tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG) -> np.ndarray:
    """Gravity's in-plane component in the loop frame, m/s^2."""
    t = math.radians(check_tilt(tilt_deg))
    b = math.radians(direction_deg)
    return GRAVITY * math.sin(t) * np.array([math.cos(b), math.sin(b)])


def _topology(loop):
    """Indices of the arm, coupler and rod vectors and whether the loop walks arm -> coupler -> rod."""
    names = [v.name for v in loop.vectors]
    for r in ("arm", "coupler", "rod"):
        if names.count(r) != 1:
            raise InputError(f"loop {loop.name}: gravity on the links needs exactly one vector named '{r}'")
    n = len(names)
    ia, ic, ir = (names.index(r) for r in ("arm", "coupler", "rod"))
    if (ic - ia) % n == 1 and (ir - ic) % n == 1:
        return ia, ic, ir, True
    if (ia - ic) % n == 1 and (ic - ir) % n == 1:
        return ia, ic, ir, False
    raise InputError(f"loop {loop.name}: the vectors arm, coupler, rod must follow each other in the loop")


def link_points(hand, s) -> dict:
    """Positions (relative to the arm's pivot, m, loop frame) of the links' centres of mass of the
    first claw and the rod pin, with their s-derivatives (m/m), and the rod's unit direction ``e``:
    keys ``arm``, ``coupler``, ``pin``, each ``(r, dr_ds)`` with arrays of shape (2, ...)."""
    loop = hand.loop
    ia, ic, ir, forward = _topology(loop)
    s = np.asarray(s, dtype=float)
    sol = loop.solve(s, hand.geometry, hand.branch)
    vals = {**hand.geometry, "s": s, "p1": sol.p1, "p2": sol.p2}
    orient = 1.0 if forward else -1.0
    out = {}
    for role, i in (("arm", ia), ("coupler", ic)):
        v = loop.vectors[i]
        L = v.sign * orient * v.length.evaluate(vals)
        ang = v.angle.evaluate(vals)
        rate = v.angle.coef.get("p1", 0.0) * sol.dp1_ds + v.angle.coef.get("p2", 0.0) * sol.dp2_ds
        u = np.array([np.cos(ang), np.sin(ang)])
        du = np.array([-np.sin(ang), np.cos(ang)]) * rate
        out[role] = (L * u, L * du)
    (a, da), (c, dc) = out["arm"], out["coupler"]
    tip = (a, da)
    pin = (a + c, da + dc)
    r1 = float(hand.c1) / np.linalg.norm(a, axis=0)  # c1 along the arm (its length is fixed)
    arm_cm = (a * r1, da * r1)
    cpl_cm = (tip[0] + c / 2, tip[1] + dc / 2)
    rod = loop.vectors[ir]
    ang = rod.angle.evaluate(vals)
    ang = ang + np.zeros_like(s)
    e = np.array([np.cos(ang), np.sin(ang)])
    return {"arm": arm_cm, "coupler": cpl_cm, "pin": pin, "e": e}


def _mirror(e):
    """Reflection matrix about a line along unit e: 2 e e^T - I (arrays of shape (2, 2, ...))."""
    ex, ey = e
    return np.array([[2 * ex * ex - 1, 2 * ex * ey], [2 * ex * ey, 2 * ey * ey - 1]])


def _claw_gravities(hand, g, e):
    """Gravity as each claw sees it: the first claw's g, the mirror claw's R g."""
    R = _mirror(e)
    gm = np.einsum("ij...,j->i...", R, g)
    gs = [np.broadcast_to(g.reshape((2,) + (1,) * (e.ndim - 1)), e.shape), gm]
    if hand.claws not in (1, 2):
        raise InputError(f"hand '{hand.name}': gravity on the links knows one claw or two mirrored claws, "
                         f"not {hand.claws}")
    return gs[:hand.claws]


def claw_gravities(hand, tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG) -> list:
    """Gravity's in-plane component (m/s^2, loop frame) as each claw sees it in the first claw's
    geometry: g for the first, g mirrored about the symmetry line for the second."""
    g = gravity_vector(tilt_deg, direction_deg)
    e = link_points(hand, hand.stroke[0])["e"].reshape(2, 1)
    return [tuple(float(x) for x in gk.reshape(2)) for gk in _claw_gravities(hand, g, e)]


def potential_energy(hand, s, tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG):
    """V(s) = -sum m_i g . r_i, J, of every link of the hand (both claws and the rod), zero at the
    arm's pivot (the mirror claw's points about the symmetry line through the pin)."""
    g = gravity_vector(tilt_deg, direction_deg)
    pts = link_points(hand, s)
    e = pts["e"]
    pin = pts["pin"][0]
    R = _mirror(e)
    V = 0.0
    for k, gk in enumerate([g] * hand.claws):
        for role, m in (("arm", hand.m1), ("coupler", hand.m2)):
            r = pts[role][0]
            if k == 1:  # mirror about the line through the pin along e
                r = pin + np.einsum("ij...,j...->i...", R, r - pin)
            V = V - m * np.einsum("i,i...->...", gk, r)
    V = V - hand.m_rod * np.einsum("i,i...->...", g, pin)
    return V


def gravity_work(hand, s, tilt_deg: float) -> np.ndarray:
    """The links' work from the first position along ``s`` (m, 1-D), J: ``V(s[0]) - V(s)`` from their
    positions (:func:`potential_energy`), s clipped onto the stroke as the models' kinematics; zeros on a
    level deck. A run's work is the last value (give s[[0, -1]] for that alone)."""
    s = np.asarray(s, dtype=float).reshape(-1)
    if not tilt_deg:
        return np.zeros(len(s))
    V = np.asarray(potential_energy(hand, np.clip(s, *hand.stroke), tilt_deg), dtype=float).reshape(-1)
    return V[0] - V


def generalized_force(hand, s, tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG):
    """Q_g(s) = -dV/ds, N: the generalized force of the links' weight on s (both claws, the rod once);
    the cylinder force needed is the level-deck force minus Q_g."""
    tilt_deg = check_tilt(tilt_deg)
    s_arr = np.asarray(s, dtype=float)
    if tilt_deg == 0.0:
        return np.zeros(s_arr.shape) if s_arr.ndim else 0.0
    g = gravity_vector(tilt_deg, direction_deg)
    pts = link_points(hand, s_arr)
    Q = 0.0
    for gk in _claw_gravities(hand, g, pts["e"]):
        for role, m in (("arm", hand.m1), ("coupler", hand.m2)):
            Q = Q + m * np.sum(gk * pts[role][1], axis=0)
    Q = Q + hand.m_rod * np.einsum("i,i...->...", g, pts["pin"][1])
    return float(Q) if s_arr.ndim == 0 else Q


def _no_dead_point(hand, dphi1_ds) -> None:
    if np.any(np.abs(np.asarray(dphi1_ds, dtype=float)) < 1e-9):
        raise InputError(f"tilt_deg: hand '{hand.name}' passes a dead point within its stroke (dphi1/ds = 0), where the "
                         "links' weight is no moment on the arm")


def check_no_dead_point(hand, points: int = 4001) -> None:
    """InputError where dphi1/ds vanishes within the stroke (on ``points`` positions): the links'
    weight cannot be carried as an arm moment there (:func:`casadi_gravity_moment`)."""
    _no_dead_point(hand, hand.state(np.linspace(*hand.stroke, points)).dphi1_ds)


#: Rows of the moment table by which optimize takes a heel (:func:`heel_moment_table`).
TABLE_POINTS = 4001


def heel_moment_table(hand, tilt_deg: float, moment=0.0, points: int = TABLE_POINTS):
    """The links' weight as a moment table (phi1 in rad, increasing; M in N*m per arm), added to
    ``moment`` (a constant or a table): the arm moment ``M_g = -Q_g / (claws * dphi1/ds)`` whose
    generalized force ``-claws * M_g * dphi1/ds`` on s is Q_g, on ``points`` stroke positions. The
    optimizers interpolate a table linearly in phi1, so the force they see differs from
    ``force - Q_g`` by the interpolation error (about 1e-9 of the weight's moment at 4001 rows on the
    reference hands). InputError at a dead point (dphi1/ds = 0 within the stroke)."""
    tilt_deg = check_tilt(tilt_deg)
    s = np.linspace(*hand.stroke, points)
    st = hand.state(s)
    g0 = np.asarray(st.dphi1_ds, dtype=float)
    _no_dead_point(hand, g0)
    phi = np.asarray(st.phi1, dtype=float)
    mg = -np.asarray(generalized_force(hand, s, tilt_deg), dtype=float) / (hand.claws * g0)
    if isinstance(moment, tuple):
        user = np.interp(phi, *(np.asarray(x, dtype=float) for x in moment))
    else:
        user = float(moment)
    order = np.argsort(phi)
    return phi[order], (user + mg)[order]


def casadi_generalized_force(hand, s, tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG):
    """Q_g(s) as a CasADi expression of the symbol ``s`` (N), from the loop's generated ``position``
    and ``ratio`` functions: the same sum as :func:`generalized_force`, for integrators."""
    import casadi as ca

    from .functions import loop_functions
    from .params import parameter_vector

    fns = loop_functions(hand.loop)
    p = ca.DM(parameter_vector(hand, fns.params))
    pos, rat = fns.role("position")(s=s, params=p), fns.role("ratio")(s=s, params=p)
    loop = hand.loop
    ia, ic, ir, forward = _topology(loop)
    vals = {**hand.geometry, "s": s, "p1": pos["phi1"], "p2": pos["phi2"]}
    orient = 1.0 if forward else -1.0
    d = {}
    for role, i in (("arm", ia), ("coupler", ic)):
        v = loop.vectors[i]
        L = v.sign * orient * float(v.length.evaluate(hand.geometry))
        ang = v.angle.evaluate(vals)
        rate = v.angle.coef.get("p1", 0.0) * rat["dphi1_ds"] + v.angle.coef.get("p2", 0.0) * rat["dphi2_ds"]
        d[role] = (L * -ca.sin(ang) * rate, L * ca.cos(ang) * rate, abs(L))
    ax, ay, la = d["arm"]
    cx, cy, _ = d["coupler"]
    arm = (ax * hand.c1 / la, ay * hand.c1 / la)
    cpl = (ax + cx / 2, ay + cy / 2)
    pin = (ax + cx, ay + cy)
    Q = 0.0
    for gx, gy in claw_gravities(hand, tilt_deg, direction_deg):
        Q = Q + hand.m1 * (gx * arm[0] + gy * arm[1]) + hand.m2 * (gx * cpl[0] + gy * cpl[1])
    g = gravity_vector(tilt_deg, direction_deg)
    return Q + hand.m_rod * (g[0] * pin[0] + g[1] * pin[1])


def casadi_gravity_moment(hand, s, tilt_deg: float, direction_deg: float = DEFAULT_DIRECTION_DEG):
    """The links' weight as an arm moment (N*m per arm, Eq. 9's M), a CasADi expression of ``s``:
    ``M_g = -Q_g / (claws * dphi1/ds)``, whose generalized force ``-claws * M_g * dphi1/ds`` on s is
    exactly Q_g (:func:`casadi_generalized_force`). For models that take the load as a moment (the
    hydraulic drive's generated right-hand side); check the stroke for a dead point first
    (:func:`check_no_dead_point`)."""
    import casadi as ca

    from .functions import loop_functions
    from .params import parameter_vector

    fns = loop_functions(hand.loop)
    g0 = fns.role("ratio")(s=s, params=ca.DM(parameter_vector(hand, fns.params)))["dphi1_ds"]
    return -casadi_generalized_force(hand, s, tilt_deg, direction_deg) / (hand.claws * g0)


def multibody_parameter_sets(hand, params, names, tilt_deg: float) -> list:
    """The multibody function's parameter vectors that make up the hand under a heel: one per claw
    (``gravity_x``, ``gravity_y`` as that claw sees gravity, :func:`claw_gravities`), whose forces
    and friction powers the hand takes as their mean (each run is claws times its claw, as
    :func:`pipeclamp.model.evaluate_multibody`); on a level deck ``[params]`` itself."""
    tilt_deg = check_tilt(tilt_deg)
    if tilt_deg == 0.0:
        return [params]
    ix, iy = names.index(("hand", "gravity_x")), names.index(("hand", "gravity_y"))
    out = []
    for gx, gy in claw_gravities(hand, tilt_deg):
        p = np.array(params, dtype=float, copy=True)
        p[ix], p[iy] = gx, gy
        out.append(p)
    return out
