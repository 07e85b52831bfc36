"""The hydraulic drive of a hand: proportional valve, oil and cylinder chambers (issue 10), derived.

The equations are written once, here, for any loop type: the loop enters only through the
equivalent model's velocity ratio g0 = dphi1/ds and its derivative g1 = d2phi1/ds2 (from the
loop's kinematics program, :mod:`.symbolic_loop`), so every loop type, built in or a design's own,
gets the same drive. Symbols (SI units):

State x, in this order (:data:`STATES`): the rod's ``s`` (m) and ``sdot`` (m/s); the spool's
position ``spool`` (1, +-1 fully open) and rate ``spool_rate`` (1/s); the pressures ``p_supply``
at the valve's P port, ``p_bore`` and ``p_annulus`` in the chambers (Pa). Inputs: the valve
command ``u`` (1, clipped to [-1, 1]) and the ``moment`` M on each arm (N*m, a generalized force -M on
phi1 as in Eq. 9: M > 0 assists the extension where phi1 falls as s grows, :data:`MOMENT_MEANING`).

* Spool: ``spool'' = w^2 (u - spool) - 2 zeta w spool' `` with w = 2 pi bandwidth, and an end stop
  at +-1 (a stiff Hunt-Crossley contact, 400 w^2 per unit of overtravel), so the spool stays
  within [-1, 1] up to a small overtravel; the flow sees the opening clipped to [-1, 1].
* Valve (critically centred 4/3): u > 0 opens P->bore and annulus->tank, u < 0 P->annulus and
  bore->tank. Each open edge passes ``Q = K x f(dp)`` with ``K = rated_flow / sqrt(rated_drop)``
  and ``f(dp) = sign(dp) sqrt(|dp|)`` (the turbulent orifice law) for ``|dp| >= p_lam``; below it
  the law turns laminar, ``f = sqrt(p_lam) (5 r - r^3) / 4`` with ``r = dp / p_lam``: linear at
  dp = 0 and matching value and slope at |dp| = p_lam, so the flow is continuously differentiable
  in dp. Centre leakage: a laminar conductance across each of the four edges at every opening.
* Chambers: ``V_bore = V0_bore + A_bore (s - s_min)``, ``V_annulus = V0_annulus + A_annulus
  (s_max - s)``; ``p' = (Q_in - dV/dt) / C`` with the capacitance ``C = V / beta + V_line / (2
  beta_line)`` (the chamber's oil and the chamber's half of its hose), where Q_in is the net flow in:
  the hose's flow, internal leakage ``G_leak (p_bore - p_annulus)`` from bore to annulus, and the
  pressure limits.
* Hoses (``V_line > 0``; a pi-lumped line each side): the valve's half of the hose's capacitance,
  ``V_line / (2 beta_line)``, at the valve's A or B port (states ``p_line_bore``,
  ``p_line_annulus``), and between the two halves the hose's resistance, laminar and turbulent in
  series, ``dp = R_line Q + k_line Q |Q|`` (:func:`line_flow` solves it for Q). Without hoses the
  valve's ports are the chambers.
* Pressure limits: the pressures are kept within [tank, relief] as a valve block does it, by
  flows and not by clipping a state: a relief valve from each chamber (and from the supply port)
  to tank opening above ``p_relief`` (``G_relief * ramp(p - p_relief)``), and an anti-cavitation
  check valve from tank into each chamber opening below the tank pressure (``G_check *
  ramp(p_tank - p)``); ``ramp`` is the positive part with a quadratic onset over a small band, so
  the flows are continuously differentiable. A chamber pressure exceeds relief (or falls below
  tank) only by the override that the flow through these valves needs.
* Supply: an ideal source at ``p_s`` when ``Q_pump`` is 0 (``p_supply`` and ``q_pump`` then stay
  constant); otherwise a pressure-compensated pump of largest flow ``Q_pump`` (m^3/s) whose
  compensator asks for ``Q_demand = Q_pump * clip((p_s - p_supply) / (0.01 p_s), 0, 1)`` and whose
  delivered flow follows it in first order, ``q_pump' = (Q_demand - q_pump) / tau_pump``, into the
  supply node of capacitance ``V_supply / beta`` plus a gas accumulator's ``V_gas / (n p)`` (above
  its precharge, :func:`accumulator_capacitance`): the supply pressure drops below p_s only when
  the valve asks for more than the pump gives, and for about tau_pump after the valve opens. The
  compensator bleeds ``G_bleed ramp(p_supply - (1 - 0.01) p_s)`` to the pump's case (``G_bleed =
  COMPENSATOR_BLEED Q_pump / (0.01 p_s)``, zero below the droop band): with no consumer flow (the
  rod stopped, the valve open) the pump de-strokes to the bleed's flow and holds the supply at
  ``p_s (1 - 0.01 b / (1 + b))``, b = COMPENSATOR_BLEED, not at relief after its lag's overshoot.
* Seal friction: ``F_seal = (F_c + (F_brk - F_c) exp(-(v / v_st)^2)) tanh(v / (0.1 v_st)) + b v``:
  Coulomb with a Stribeck rise to the breakaway force at low speed, made smooth through v = 0,
  plus viscous.
* Rod: the cylinder force ``F = p_bore A_bore - p_annulus A_annulus - F_seal`` drives the
  equivalent model (Eq. 9-11, whole hand): ``m_eq sddot + claws J1 g0 g1 sdot^2 + claws M g0 =
  F + F_stop`` with ``m_eq = claws J1 g0^2 + m_rod``; the kinematics is evaluated at s clipped to
  the stroke. ``F_stop``: an end stop at each end of the stroke, a Hunt-Crossley contact
  ``k d (1 + d' / v_stop)`` (never pulling) on the overtravel d beyond s_min or s_max.

Bookkeeping outputs (:data:`AUX`): the net flow into each chamber ``q_bore``/``q_annulus``, the
compression flows ``C p'``, the flows at the P and T ports and through the hoses, and the powers:
supply ``p_supply Q_P - p_tank Q_T``, throttling (every flow times its pressure drop: valve edges,
hoses, leakages, relief and check valves; never negative), piston ``(p_bore A_bore - p_annulus
A_annulus) sdot``, seal friction, compression ``sum p C p'`` (chambers and both halves of the
hoses). They satisfy, identically, supply = piston + throttling + compression, and q = A ds/dt +
C dp/dt per chamber.
"""

from __future__ import annotations

import casadi as ca
import sympy as sp

from pipeclamp.loop import LoopSpec

from .drive_io import AUX, INPUTS, MOMENT_MEANING, PARAMS, STATES  # noqa: F401 - the drive's names, kept importable here
from .equivalent_model import J1, M_ROD
from .program import Program
from .symbolic_loop import SymbolicLoop

#: Relative stiffness of the spool's end stop (times the spool's w^2 per unit overtravel).
SPOOL_STOP = 400
#: Band of the quadratic onset of the relief and check valves, as a fraction of p_relief.
VALVE_ONSET = 1e-3
#: Droop of the pump's pressure compensator, as a fraction of the supply pressure.
COMPENSATOR_DROOP = 0.01
#: The pump compensator's bleed to its case at the compensator pressure, as a fraction of the largest
#: flow (the control flow of a small pump's compensator spool, 0.3-1 L/min of 6-15 L/min): it flows
#: only where the compensator acts (above (1 - COMPENSATOR_DROOP) p_s), so a flow-limited move gets
#: the whole largest flow, and a dead-headed pump holds the supply at p_s (1 - droop * b / (1 + b)).
COMPENSATOR_BLEED = 0.05
#: Regularization of the seal friction's sign, as a fraction of the Stribeck velocity.
SEAL_SMOOTHING = 0.1
#: Smallest chamber volume, as a fraction of its dead volume (guards an end stop driven far in).
MIN_VOLUME = 0.05
#: Floor of a hose half's capacitance in a branch not taken (no hoses), as a fraction of the bore's.
LINE_FLOOR = 1e-6


#: Names the loop's own kinematics uses as inputs; every other symbol of the drive is prefixed
#: ``drive.`` (not an identifier, so no name of a design's loop parameters can clash with it).
_SHARED = {"s", "sdot", "sddot", "moment"}


def _sym(name: str) -> sp.Symbol:
    return sp.Symbol(name if name in _SHARED else f"drive.{name}", real=True)


def prune(prog: Program) -> Program:
    """Drop the steps that no output needs (the loop's angles, when only its ratios are used)."""
    need = set()
    for _, e, _, _ in prog.outputs:
        need |= e.free_symbols
    kept = []
    for sym, e in reversed(prog.steps):
        if sym in need:
            kept.append((sym, e))
            need |= e.free_symbols
    prog.steps = kept[::-1]
    return prog


def orifice(dp, p_lam):
    """f(dp): sign(dp)*sqrt(|dp|) beyond p_lam, the laminar cubic sqrt(p_lam)*(5r - r^3)/4 inside."""
    r = dp / p_lam
    laminar = sp.sqrt(p_lam) * (5 * r - r**3) / 4
    turbulent = sp.sign(dp) * sp.sqrt(sp.Max(sp.Abs(dp), p_lam))
    return sp.Piecewise((laminar, sp.Abs(dp) < p_lam), (turbulent, True))


def ramp(z, band):
    """The positive part of z with a quadratic onset over [0, band] (continuously differentiable)."""
    return sp.Piecewise((0, z <= 0), (z**2 / (2 * band), z < band), (z - band / 2, True))


def seal_friction(v, f_c, f_brk, v_st, b):
    """Coulomb + Stribeck rise + viscous seal friction, smooth through v = 0."""
    return (f_c + (f_brk - f_c) * sp.exp(-((v / v_st) ** 2))) * sp.tanh(v / (SEAL_SMOOTHING * v_st)) + b * v


def line_flow(dp, r_lam, k_turb):
    """The flow through a hose at the pressure drop dp: the root of dp = r_lam Q + k_turb Q |Q|,
    written 2 dp / (r_lam + sqrt(r_lam^2 + 4 k_turb |dp|)) (no cancellation; dp / r_lam without
    fittings, and the slope 1 / r_lam at dp = 0)."""
    # (the floor of 1 Pa*s/m^3, far below any hose's, keeps a design without hoses finite)
    return 2 * dp / sp.Max(r_lam + sp.sqrt(r_lam**2 + 4 * k_turb * sp.Abs(dp)), 1)


def accumulator_capacitance(p, v_gas0, p_pre, n):
    """dV_oil/dp of a gas accumulator, m^3/Pa: the gas of volume v_gas0 at the precharge p_pre follows
    p V^n = const, so above p_pre it holds V_oil = v_gas0 (1 - (p_pre/p)^(1/n)) of oil and
    dV_oil/dp = V_gas / (n p); at or below p_pre the bladder rests on its poppet (0)."""
    p_safe = sp.Max(p, p_pre, 1)
    ratio = sp.Max(p_pre, 1) / p_safe  # > 0: a power of it has a finite slope (none: V_acc = p_pre = 0)
    return sp.Piecewise((v_gas0 * ratio ** (1 / n) / (n * p_safe), p > p_pre), (0, True))


def accumulator_oil_volume(p, v_gas0, p_pre, n):
    """The oil a gas accumulator holds at the pressure p, m^3: v_gas0 (1 - (p_pre/p)^(1/n)) above its
    precharge, else 0 (the closed form whose slope :func:`accumulator_capacitance` is)."""
    p_safe = sp.Max(p, p_pre, 1)
    ratio = sp.Max(p_pre, 1) / p_safe
    return sp.Piecewise((v_gas0 * (1 - ratio ** (1 / n)), p > p_pre), (0, True))


def supply_node(p_P, q_pump, q_out, p, let, band):
    """The supply of a pump (``Q_pump`` > 0; the module docstring's *Supply*) at the pressure ``p_P``
    with the pump delivering ``q_pump`` and the valves drawing ``q_out`` (m^3/s) from it: the
    compensator's demand, the pump's first-order response, the relief at the supply port
    (``G_relief ramp(p_P - p_relief)``), the compensator's bleed, the node's capacitance (the supply
    line's oil and the accumulator's gas) and the node's pressure rate. ``p``: the drive's
    parameter symbols by name; ``let``: a program's step; ``band``: the relief's onset band, Pa.
    One hand's drive takes it with its own valve's flow (:func:`drive_program`), a supply that
    several hands share with the sum of their valves' (:func:`supply_program`)."""
    q_demand = let("Q_demand", p["Q_pump"] * _clip((p["p_s"] - p_P) / (COMPENSATOR_DROOP * p["p_s"]), 0, 1))
    q_relief = p["G_relief"] * ramp(p_P - p["p_relief"], band)  # (inline: the drive's sums as they were)
    # the compensator's bleed: from where it begins to de-stroke, COMPENSATOR_BLEED * Q_pump at p_s
    g_bleed = COMPENSATOR_BLEED * p["Q_pump"] / (COMPENSATOR_DROOP * p["p_s"])
    q_bleed = let("Q_compensator_bleed", g_bleed * ramp(p_P - (1 - COMPENSATOR_DROOP) * p["p_s"], band))
    c_supply = let("C_supply", p["V_supply"] / p["beta"] + accumulator_capacitance(p_P, p["V_acc"], p["p_precharge"],
                                                                                      p["n_poly"]))
    return {"Q_demand": q_demand, "d_q_pump": (q_demand - q_pump) / p["tau_pump"], "q_relief": q_relief,
            "q_bleed": q_bleed, "C_supply": c_supply, "d_p_supply": (q_pump - q_out - q_relief - q_bleed) / c_supply}


def _clip(x, lo, hi):
    return sp.Min(sp.Max(x, lo), hi)


class _Builder:
    """The loop's kinematics program with the drive's parameters, inputs and shared quantities."""

    def __init__(self, spec: LoopSpec, name: str, inputs, claws: int):
        kin = SymbolicLoop(spec).kinematics_program(name)
        self.claws = claws
        self.prog = Program(name)
        self.p = {n: _sym(n) for n, _, _ in PARAMS}
        self.prog.design_names = dict(kin.design_names)
        self.prog.params = list(kin.params) + [
            (J1, "kg*m^2", "arm inertia about its pivot, one claw (the paper's J1)"),
            (M_ROD, "kg", "piston and rod mass, whole cylinder (the paper's m3)"),
        ] + [(self.p[n], u, m) for n, u, m in PARAMS]
        self.x = {n: _sym(n) for n, _, _ in inputs}
        self.prog.inputs = [(self.x[n], u, m) for n, u, m in inputs]
        # the loop's steps, evaluated at s clipped onto the stroke (the end stops may push past it)
        s_k = self.s_kin = self.let("s_kin", _clip(self.x["s"], self.p["s_min"], self.p["s_max"]))
        s_loop = sp.Symbol("s", real=True)
        for sym, e in kin.steps:
            self.prog.steps.append((sym, e.subs(s_loop, s_k)))
        step = {str(sym): sym for sym, _ in kin.steps}
        self.g0, self.g1 = step["dphi1_ds"], step["d2phi1_ds2"]
        self.m_eq = self.let("m_eq", claws * J1 * self.g0**2 + M_ROD)

    def let(self, name: str, expr) -> sp.Symbol:
        return self.prog.let(f"drive.{name}", expr)

    def volumes(self, s):
        p, let = self.p, self.let
        v_b = let("V_bore", sp.Max(p["V0_bore"] + p["A_bore"] * (s - p["s_min"]), MIN_VOLUME * p["V0_bore"]))
        v_a = let("V_annulus", sp.Max(p["V0_annulus"] + p["A_annulus"] * (p["s_max"] - s), MIN_VOLUME * p["V0_annulus"]))
        return v_b, v_a

    def capacitances(self, v_b, v_a):
        """(C_bore, C_annulus), m^3/Pa: each chamber's oil and the chamber's half of its hose (the
        other half sits at the valve's end, :func:`drive_program`)."""
        p, let = self.p, self.let
        half = let("C_line_half", p["V_line"] / (2 * p["beta_line"]))
        return let("C_bore", v_b / p["beta"] + half), let("C_annulus", v_a / p["beta"] + half), half

    def omega_h(self, v_b, v_a):
        """sqrt((A_b^2 / C_b + A_a^2 / C_a) / m_eq) with each side's whole capacitance, chamber and
        hose (both halves: the hose's resistance is small against its capacitance's impedance at
        omega_h, so the hose's two ends move together)."""
        p = self.p
        line = p["V_line"] / p["beta_line"]
        c_b, c_a = v_b / p["beta"] + line, v_a / p["beta"] + line
        return self.let("omega_h", sp.sqrt((p["A_bore"] ** 2 / c_b + p["A_annulus"] ** 2 / c_a) / self.m_eq))

    def seal(self, v):
        p = self.p
        return self.let("F_seal", seal_friction(v, p["F_coulomb"], p["F_breakaway"], p["v_stribeck"], p["b_viscous"]))


def drive_program(spec: LoopSpec, claws: int = 2) -> Program:
    """The drive's right-hand side: dx/dt (outputs ``d_<state>``) and the bookkeeping :data:`AUX`."""
    b = _Builder(spec, f"{spec.name}_drive", STATES + INPUTS, claws)
    prog, p, x = b.prog, b.p, b.x
    let = b.let
    s, v = x["s"], x["sdot"]
    xv, wv = x["spool"], x["spool_rate"]
    p_b, p_a = x["p_bore"], x["p_annulus"]
    p_t, p_rel = p["p_t"], p["p_relief"]
    pumped = sp.Gt(p["Q_pump"], 0)
    lined = sp.Gt(p["V_line"], 0)
    p_P = let("p_P", sp.Piecewise((x["p_supply"], pumped), (p["p_s"], True)))
    # the valve's A and B ports: the valve's end of each hose, or the chamber itself without hoses
    p_vb = let("p_valve_bore", sp.Piecewise((x["p_line_bore"], lined), (p_b, True)))
    p_va = let("p_valve_annulus", sp.Piecewise((x["p_line_annulus"], lined), (p_a, True)))

    # spool: second order towards the clipped command, end stop at +-1
    w = let("w_spool", 2 * sp.pi * p["bandwidth"])
    u_c = let("u_clipped", _clip(x["u"], -1, 1))
    over_hi = let("spool_over_hi", sp.Max(xv - 1, 0))
    over_lo = let("spool_over_lo", sp.Max(-1 - xv, 0))
    stop_hi = sp.Max(SPOOL_STOP * w**2 * over_hi * (1 + wv / w), 0)
    stop_lo = sp.Max(SPOOL_STOP * w**2 * over_lo * (1 - wv / w), 0)
    d_spool_rate = w**2 * (u_c - xv) - 2 * p["zeta"] * w * wv - stop_hi + stop_lo

    # valve edges
    K = let("K_valve", p["Q_rated"] / sp.sqrt(p["dp_rated"]))
    xo = let("opening", _clip(xv, -1, 1))
    xp = let("open_pos", sp.Max(xo, 0))
    xn = let("open_neg", sp.Max(-xo, 0))
    edges = {  # name: (opening, upstream, downstream)
        "PB": (xp, p_P, p_vb),
        "BT": (xn, p_vb, p_t),
        "PA": (xn, p_P, p_va),
        "AT": (xp, p_va, p_t),
    }
    q = {}
    throttling = sp.Integer(0)
    for name, (opening, up, down) in edges.items():
        dp = let(f"dp_{name}", up - down)
        q[name] = let(f"Q_{name}", K * opening * orifice(dp, p["p_lam"]) + p["G_center"] * dp)
        throttling += q[name] * dp
    # cylinder leakage, relief and anti-cavitation valves
    band = let("onset_band", VALVE_ONSET * p_rel)
    q_leak = let("Q_leak", p["G_leak"] * (p_b - p_a))
    q_rb = let("Q_relief_bore", p["G_relief"] * ramp(p_b - p_rel, band))
    q_ra = let("Q_relief_annulus", p["G_relief"] * ramp(p_a - p_rel, band))
    q_cb = let("Q_check_bore", p["G_check"] * ramp(p_t - p_b, band))
    q_ca = let("Q_check_annulus", p["G_check"] * ramp(p_t - p_a, band))
    throttling += q_leak * (p_b - p_a) + (q_rb - q_cb) * (p_b - p_t) + (q_ra - q_ca) * (p_a - p_t)
    # the hoses: laminar (Hagen-Poiseuille) and turbulent (fittings) resistance in series
    q_vb = let("Q_valve_bore", q["PB"] - q["BT"])
    q_va = let("Q_valve_annulus", q["PA"] - q["AT"])
    q_lb = let("q_line_bore", sp.Piecewise((line_flow(x["p_line_bore"] - p_b, p["R_line"], p["k_line"]), lined),
                                           (q_vb, True)))
    q_la = let("q_line_annulus", sp.Piecewise((line_flow(x["p_line_annulus"] - p_a, p["R_line"], p["k_line"]), lined),
                                              (q_va, True)))
    throttling += sp.Piecewise((q_lb * (x["p_line_bore"] - p_b) + q_la * (x["p_line_annulus"] - p_a), lined), (0, True))
    q_b = let("q_bore", q_lb - q_leak - q_rb + q_cb)
    q_a = let("q_annulus", q_la + q_leak - q_ra + q_ca)
    q_P = let("q_supply", q["PB"] + q["PA"])
    q_T = let("q_tank", q["BT"] + q["AT"] + q_rb + q_ra - q_cb - q_ca)

    # chambers (with the chamber's half of its hose) and the valve's half of each hose
    v_b, v_a = b.volumes(s)
    c_b, c_a, c_half = b.capacitances(v_b, v_a)
    beta = p["beta"]
    dp_b = let("dp_bore_dt", (q_b - p["A_bore"] * v) / c_b)
    dp_a = let("dp_annulus_dt", (q_a + p["A_annulus"] * v) / c_a)
    c_half_safe = sp.Max(c_half, LINE_FLOOR * v_b / beta)  # never 0 in a branch that is not taken
    d_line_b = sp.Piecewise(((q_vb - q_lb) / c_half_safe, lined), (0, True))
    d_line_a = sp.Piecewise(((q_va - q_la) / c_half_safe, lined), (0, True))
    # the supply: a pressure-compensated pump into the supply line and the accumulator, or an ideal source
    node = supply_node(p_P, x["q_pump"], q_P, p, let, band)
    d_q_pump = sp.Piecewise((node["d_q_pump"], pumped), (0, True))
    d_p_supply = sp.Piecewise((node["d_p_supply"], pumped), (0, True))

    # forces on the rod and the equivalent model
    f_seal = b.seal(v)
    f_cyl = let("F_cyl", p_b * p["A_bore"] - p_a * p["A_annulus"] - f_seal)
    d_hi = let("stop_over_hi", sp.Max(s - p["s_max"], 0))
    d_lo = let("stop_over_lo", sp.Max(p["s_min"] - s, 0))
    f_stop = let(
        "F_stop",
        sp.Max(p["k_stop"] * d_lo * (1 - v / p["v_stop"]), 0) - sp.Max(p["k_stop"] * d_hi * (1 + v / p["v_stop"]), 0),
    )
    moment = x["moment"]
    c = claws
    sddot = let("sddot", (f_cyl + f_stop - c * J1 * b.g0 * b.g1 * v**2 - c * moment * b.g0) / b.m_eq)

    derivatives = {
        "s": v,
        "sdot": sddot,
        "spool": wv,
        "spool_rate": d_spool_rate,
        "p_supply": d_p_supply,
        "p_bore": dp_b,
        "p_annulus": dp_a,
        "q_pump": d_q_pump,
        "p_line_bore": d_line_b,
        "p_line_annulus": d_line_a,
    }
    for name, unit, meaning in STATES:
        prog.output(f"d_{name}", derivatives[name], f"({unit})/s", f"time derivative of {name}")
    qc_b = c_b * dp_b
    qc_a = c_a * dp_a
    # the valve's halves of the hoses store energy too (supply = piston + throttling + compression)
    compression_lines = sp.Piecewise((c_half * (x["p_line_bore"] * d_line_b + x["p_line_annulus"] * d_line_a), lined),
                                     (0, True))
    aux = {
        "sddot": sddot,
        "force": f_cyl,
        "seal_force": f_seal,
        "stop_force": f_stop,
        "q_bore": q_b,
        "q_annulus": q_a,
        "qc_bore": qc_b,
        "qc_annulus": qc_a,
        "q_supply": q_P,
        "q_tank": q_T,
        "q_line_bore": q_lb,
        "q_line_annulus": q_la,
        "power_supply": p_P * q_P - p_t * q_T,
        "power_throttling": throttling,
        "power_piston": (p_b * p["A_bore"] - p_a * p["A_annulus"]) * v,
        "power_seal": f_seal * v,
        "power_compression": p_b * qc_b + p_a * qc_a + compression_lines,
        "power_stop": f_stop * v,
        "power_moment": -c * moment * b.g0 * v,
        "m_eq": b.m_eq,
        "omega_h": b.omega_h(v_b, v_a),
    }
    for name, unit, meaning in AUX:
        prog.output(name, aux[name], unit, meaning)
    return prune(prog)


#: The parameters of the supply's own function (:func:`supply_program`), a subset of :data:`PARAMS`.
SUPPLY_PARAMS = ("Q_pump", "p_s", "p_relief", "G_relief", "tau_pump", "V_supply", "beta", "V_acc", "p_precharge",
                 "n_poly")
#: The inputs of the supply's own function: (name, unit, meaning).
SUPPLY_INPUTS = (
    ("p_supply", "Pa", "pressure of the supply node (the valves' P ports)"),
    ("q_pump", "m^3/s", "flow the pressure-compensated pump delivers"),
    ("q_valves", "m^3/s", "flow the valves draw from the supply through their P ports, summed"),
)


def supply_program(spec: LoopSpec) -> Program:
    """One pump's supply on its own (:func:`supply_node`), for a supply that several hands share: the
    runtime integrates its state (p_supply, q_pump) once and gives each hand's drive its pressure.
    Outputs the state's rates, the relief's and the bleed's flows, the node's capacitance and the oil
    it stores (the supply line's compression and the accumulator's oil, closed forms)."""
    prog = Program(f"{spec.name}_supply")
    units = {n: (u, m) for n, u, m in PARAMS}
    p = {n: _sym(n) for n in SUPPLY_PARAMS}
    prog.params = [(p[n], *units[n]) for n in SUPPLY_PARAMS]
    x = {n: sp.Symbol(n, real=True) for n, _, _ in SUPPLY_INPUTS}  # no loop here: plain names
    prog.inputs = [(x[n], u, m) for n, u, m in SUPPLY_INPUTS]

    def let(name, expr):
        return prog.let(f"drive.{name}", expr)

    band = let("onset_band", VALVE_ONSET * p["p_relief"])
    node = supply_node(x["p_supply"], x["q_pump"], x["q_valves"], p, let, band)
    stored = p["V_supply"] * x["p_supply"] / p["beta"] + accumulator_oil_volume(x["p_supply"], p["V_acc"],
                                                                                p["p_precharge"], p["n_poly"])
    prog.output("d_p_supply", node["d_p_supply"], "Pa/s", "time derivative of p_supply")
    prog.output("d_q_pump", node["d_q_pump"], "(m^3/s)/s", "time derivative of q_pump")
    prog.output("q_relief", node["q_relief"], "m^3/s", "flow through the relief valve at the supply port to tank")
    prog.output("q_bleed", node["q_bleed"], "m^3/s", "flow of the pump compensator's bleed to the pump's case")
    prog.output("C_supply", node["C_supply"], "m^3/Pa", "capacitance of the supply node: the line's oil and the "
                "accumulator's gas")
    prog.output("stored_volume", stored, "m^3", "oil the supply node stores above zero pressure: the supply line's "
                "compression V_supply p / beta and the accumulator's oil")
    return prog


def omega_h_program(spec: LoopSpec, claws: int = 2) -> Program:
    """omega_h(s) (rad/s) and m_eq(s) (kg): the hydraulic natural frequency over the stroke (s clipped onto it)."""
    b = _Builder(spec, f"{spec.name}_omega_h", (STATES[0],), claws)
    v_b, v_a = b.volumes(b.s_kin)
    b.prog.output("omega_h", b.omega_h(v_b, v_a), "rad/s", AUX[-1][2])
    b.prog.output("m_eq", b.m_eq, "kg", AUX[-2][2])
    b.prog.output("dphi1_ds", b.g0, "rad/m", "velocity ratio d(phi1)/ds")
    return prune(b.prog)


#: Inputs of the feedforward (inverse) model.
FEEDFORWARD_INPUTS = (
    ("s", "m", "reference piston-rod coordinate"),
    ("sdot", "m/s", "reference piston-rod speed"),
    ("sddot", "m/s^2", "reference piston-rod acceleration"),
    ("moment", "N*m", MOMENT_MEANING),
)


def feedforward_program(spec: LoopSpec, claws: int = 2) -> Program:
    """The inverse model: the valve command that makes a reference motion in steady flow.

    The force the motion needs (equivalent model plus seal friction) is the load; with the valve
    open toward the motion, the flow through both active edges is ``A * sdot`` each side, so with
    the turbulent orifice law ``p_s - p_in = (A_in sdot / (K x))^2`` and ``p_out - p_t = (A_out
    sdot / (K x))^2``; the load pressure split by the area ratio gives ``y^2 = (sdot / (K x))^2 =
    (p_s A_b - p_t A_a - F) / (A_b^3 + A_a^3)`` when extending and ``(F - p_t A_b + p_s A_a) /
    (A_b^3 + A_a^3)`` when retracting, so ``x = sdot / (K y)``, clipped to [-1, 1] (a load beyond
    the stall force asks for the full opening). Hoses take their pressure drop at the flow A*sdot
    from the supply before the split (``F_hoses``); a pump's flow limit is not part of the inverse.
    """
    b = _Builder(spec, f"{spec.name}_drive_feedforward", FEEDFORWARD_INPUTS, claws)
    prog, p, x = b.prog, b.p, b.x
    let = b.let
    v, a = x["sdot"], x["sddot"]
    c = claws
    f_seal = b.seal(v)
    force = let("F_required", b.m_eq * a + c * J1 * b.g0 * b.g1 * v**2 + c * x["moment"] * b.g0 + f_seal)
    A_b, A_a = p["A_bore"], p["A_annulus"]
    cube = A_b**3 + A_a**3

    def hose_drop(q):  # the pressure drop of a hose at the flow q >= 0 (0 without hoses: R_line = k_line = 0)
        return p["R_line"] * q + p["k_line"] * q**2

    hoses = let("F_hoses", A_b * hose_drop(A_b * sp.Abs(v)) + A_a * hose_drop(A_a * sp.Abs(v)))
    y2 = let("y2", sp.Piecewise(((p["p_s"] * A_b - p["p_t"] * A_a - force - hoses) / cube, v >= 0),
                                ((force - p["p_t"] * A_b + p["p_s"] * A_a - hoses) / cube, True)))
    K = let("K_valve", p["Q_rated"] / sp.sqrt(p["dp_rated"]))
    floor = let("y2_floor", (sp.Abs(v) / K) ** 2)  # at or below this the full opening is not enough
    # (the 1 Pa/m^4 floor only keeps a standstill at a stall load finite: there x_ff = 0)
    x_ff = let("x_ff", v / (K * sp.sqrt(sp.Max(y2, floor, 1))))
    u = _clip(x_ff, -1, 1)
    prog.output("u", u, "1", "valve command (feedforward) for the reference motion in steady flow")
    prog.output("force", force, "N", "cylinder force the motion needs (equivalent model and seal friction)")
    prog.output("p_load", force / A_b, "Pa", "load pressure, force over bore area")
    prog.output("q_bore", A_b * v, "m^3/s", "flow the motion needs into the bore side")
    return prune(prog)


# --------------------------------------------------------------------------------------
# CasADi functions
# --------------------------------------------------------------------------------------
def _io(entries) -> list[dict]:
    return [{"name": n, "unit": u, "meaning": m} for n, u, m in entries]


_FUNCTIONS: dict = {}


def drive_functions(spec: LoopSpec, claws: int = 2) -> dict:
    """The drive's CasADi functions of a loop type (named inputs and outputs):

    * ``<loop>_drive(x[7], u, moment, params) -> xdot[7], <each of AUX>``: the right-hand side;
    * ``<loop>_drive_jacobian(x, u, moment, params) -> dxdot_dx[7x7], dxdot_din[7x2]`` (in = u, moment);
    * ``<loop>_omega_h(s, params) -> omega_h, m_eq, dphi1_ds``;
    * ``<loop>_drive_feedforward(s, sdot, sddot, moment, params) -> u, force, p_load, q_bore``;
    * ``<loop>_supply(p_supply, q_pump, q_valves, params) -> d_p_supply, d_q_pump, q_relief, q_bleed,
      C_supply, stored_volume``: a pump's supply on its own (:func:`supply_program`), its parameters
      :data:`SUPPLY_PARAMS` (under ``supply_params``), for hands that share one.

    ``params``: the loop's parameters and J1, m_rod (as the loop's state function), then
    :data:`PARAMS`; the order is returned under ``params``.
    """
    key = (spec.name, spec.digest, claws)
    if key not in _FUNCTIONS:
        _FUNCTIONS[key] = _drive_functions(spec, claws)
    return _FUNCTIONS[key]


def _drive_functions(spec: LoopSpec, claws: int) -> dict:
    from .casadi_export import program_to_function

    prog = drive_program(spec, claws)
    flat = program_to_function(prog, f"{spec.name}_drive_flat")
    n = len(STATES)
    x = ca.SX.sym("x", n)
    u, moment = ca.SX.sym("u"), ca.SX.sym("moment")
    par = ca.SX.sym("params", len(prog.params))
    res = flat(*[x[i] for i in range(n)], u, moment, par)
    xdot = ca.vertcat(*res[:n])
    aux = res[n:]
    names = [a[0] for a in AUX]
    rhs = ca.Function(f"{spec.name}_drive", [x, u, moment, par], [xdot, *aux], ["x", "u", "moment", "params"],
                      ["xdot", *names])
    inp = ca.vertcat(u, moment)
    jac = ca.Function(f"{spec.name}_drive_jacobian", [x, u, moment, par],
                      [ca.jacobian(xdot, x), ca.jacobian(xdot, inp)], ["x", "u", "moment", "params"],
                      ["dxdot_dx", "dxdot_din"])
    om = program_to_function(omega_h_program(spec, claws), f"{spec.name}_omega_h")
    ff = program_to_function(feedforward_program(spec, claws), f"{spec.name}_drive_feedforward")
    params = [{**e, "name": e["name"].removeprefix("drive."), "source": "drive"} if e["name"].startswith("drive.") else e
              for e in prog.parameter_entries()]
    sp_prog = supply_program(spec)
    sup = program_to_function(sp_prog, f"{spec.name}_supply")
    sup_params = [{**e, "name": e["name"].removeprefix("drive."), "source": "drive"} for e in sp_prog.parameter_entries()]
    return {"rhs": rhs, "jacobian": jac, "omega_h": om, "feedforward": ff, "params": params, "supply": sup,
            "supply_params": sup_params}


def drive_entry(spec: LoopSpec, write) -> dict:
    """Write the drive's functions with ``write(function) -> relative path``; their manifest entry."""
    fns = drive_functions(spec)
    entry = {"params": fns["params"], "state": _io(STATES), "inputs": _io(INPUTS), "aux": _io(AUX)}
    for role in ("rhs", "jacobian", "omega_h", "feedforward", "supply"):
        f = fns[role]
        entry[role] = {"function": f.name(), "file": write(f),
                       "inputs": [f.name_in(i) for i in range(f.n_in())],
                       "outputs": [f.name_out(i) for i in range(f.n_out())]}
    entry["supply"]["params"] = fns["supply_params"]
    return entry
