"""The equivalent one-degree-of-freedom dynamic model (paper Eq. 9-11), derived.

Both models below are derived with Lagrange's equation from their kinetic
energy and the virtual work of the applied loads; nothing is typed in from the
paper. The coupler is neglected, as in the paper.

* Whole hand (what pipeclamp reports as ``force``): two claws, each an arm with
  inertia J1 about its pivot, one rod of mass m_rod, coordinate s:
  ``T = claws * J1 * phi1dot**2 / 2 + m_rod * sdot**2 / 2`` with
  ``phi1dot = g(s) * sdot`` (g = dphi1/ds), virtual work
  ``F*ds - claws*M*dphi1``.
* The paper's unilateral model (``force_paper``): one claw with the rod mass
  m3 = m_rod, coordinate phi1 (Eq. 9-11): ``T = J1*phi1dot**2/2 + m3*sdot**2/2``
  with ``s = S(phi1)``, virtual work ``F*ds - M*dphi1``, F being "half of the
  actual force". Because each half carries the whole rod mass,
  ``2*force_paper - force = m_rod * sddot``: the paper counts the rod twice.
"""

from __future__ import annotations

from functools import lru_cache

from dataclasses import dataclass

import sympy as sp

from .program import Program

#: Symbols shared by the dynamic models.
J1, M_ROD, M3 = sp.symbols("J1 m_rod m3", positive=True)
MOMENT, FORCE = sp.symbols("M F", real=True)
G0, G1 = sp.symbols("g0 g1", real=True)  # dphi1/ds and d2phi1/ds2 at s
SDOT, SDDOT = sp.symbols("sdot sddot", real=True)
PHI1, PHI1D, PHI1DD = sp.symbols("phi1 phi1d phi1dd", real=True)


def _lagrange(T, q, t, Q):
    """The residual d/dt(dT/dqdot) - dT/dq - Q (all SymPy, q a function of t)."""
    v = sp.Symbol("_v", real=True)
    dT_dqd = T.subs(q.diff(t), v).diff(v).subs(v, q.diff(t))
    x = sp.Symbol("_x", real=True)
    dT_dq = T.subs(q.diff(t), v).subs(q, x).diff(x).subs(x, q).subs(v, q.diff(t))
    return sp.expand(dT_dqd.diff(t) - dT_dq - Q)


@lru_cache(maxsize=None)
def whole_hand_force(claws: int = 2) -> sp.Expr:
    """Cylinder force of the whole hand in terms of g0 = dphi1/ds, g1 = d2phi1/ds2, sdot, sddot, M."""
    t = sp.Symbol("t", real=True)
    s = sp.Function("s")(t)
    g = sp.Function("g")
    phi1dot = g(s) * s.diff(t)
    T = claws * J1 * phi1dot**2 / 2 + M_ROD * s.diff(t) ** 2 / 2
    Q = FORCE - claws * MOMENT * g(s)  # virtual work F ds - claws M dphi1 = (F - claws M g) ds
    eom = _lagrange(T, s, t, Q)
    eom = _to_ratio_symbols(eom, s, t, g)
    return sp.expand(sp.solve(eom, FORCE)[0])


def _to_ratio_symbols(expr, s, t, g):
    """Write s(t) derivatives as sdot, sddot and g(s), g'(s) as g0, g1."""
    xs = sp.Symbol("_xs", real=True)
    expr = expr.doit().subs(s.diff(t, 2), SDDOT).subs(s.diff(t), SDOT).subs(s, xs)
    return expr.subs(sp.Derivative(g(xs), xs), G1).subs(g(xs), G0)


@dataclass(frozen=True)
class UnilateralModel:
    """The paper's unilateral model in its own coordinate phi1 (Eq. 9-11).

    ``S1``/``S2``: symbols for ds/dphi1 and d2s/dphi1^2; ``Jv``, ``Mv``:
    equivalent inertia and moment derived from T and the virtual work;
    ``lagrange_lhs``: d/dt(dT/dphi1dot) - dT/dphi1; ``force``: F solved in terms
    of g0, g1, sdot, sddot, M (s as coordinate).
    """

    S1: sp.Symbol
    S2: sp.Symbol
    kinetic_energy: sp.Expr
    Jv: sp.Expr
    Mv: sp.Expr
    lagrange_lhs: sp.Expr
    force: sp.Expr


@lru_cache(maxsize=None)
def unilateral_model() -> UnilateralModel:
    t = sp.Symbol("t", real=True)
    phi = sp.Function("phi1")(t)
    S = sp.Function("S")
    sdot = S(phi).diff(t)  # = S'(phi1) * phi1dot
    T = J1 * phi.diff(t) ** 2 / 2 + M3 * sdot**2 / 2
    virtual_work_coef = -MOMENT + FORCE * sp.Derivative(S(phi), phi).doit()  # dW = (-M + F S') dphi1
    lhs = _lagrange(T, phi, t, 0)
    S1, S2 = sp.symbols("S1 S2", real=True)
    x = sp.Symbol("_x", real=True)

    def clean(e):
        e = sp.sympify(e).doit()
        e = e.subs(phi.diff(t, 2), PHI1DD).subs(phi.diff(t), PHI1D).subs(phi, x)
        e = e.subs(sp.Derivative(S(x), (x, 2)), S2).subs(sp.Derivative(S(x), x), S1)
        return sp.expand(e.subs(x, PHI1))

    T_c = clean(T)
    lhs_c = clean(lhs)
    Mv = clean(virtual_work_coef)
    Jv = sp.expand(sp.simplify(2 * T_c / PHI1D**2))
    F = sp.solve(sp.Eq(Mv, lhs_c), FORCE)[0]
    # to the s coordinate: S' = 1/g, S'' = -g'/g^3, phi1dot = g*sdot, phi1ddot = g'*sdot^2 + g*sddot
    F_s = F.subs({S1: 1 / G0, S2: -G1 / G0**3, PHI1D: G0 * SDOT, PHI1DD: G1 * SDOT**2 + G0 * SDDOT})
    F_s = sp.expand(sp.simplify(F_s.subs(M3, M_ROD)))
    return UnilateralModel(S1, S2, T_c, Jv, Mv, lhs_c, F_s)


def add_equivalent_model(prog: Program, claws: int = 2) -> Program:
    """Append the parameters J1, m_rod and the outputs force, force_paper to a kinematics program."""
    prog.params += [
        (J1, "kg*m^2", "arm inertia about its pivot, one claw (the paper's J1)"),
        (M_ROD, "kg", "piston and rod mass, whole cylinder (the paper's m3)"),
    ]
    s_sym = {str(sym): sym for sym, _, _ in prog.inputs}
    step = {str(sym): sym for sym, _ in prog.steps}
    rep = {
        G0: step["dphi1_ds"],
        G1: step["d2phi1_ds2"],
        SDOT: s_sym["sdot"],
        SDDOT: s_sym["sddot"],
        MOMENT: s_sym["moment"],
        M_ROD: M_ROD,
    }
    f_whole = whole_hand_force(claws).subs(rep)
    f_paper = unilateral_model().force.subs(rep)
    prog.output(
        "force",
        f_whole,
        "N",
        f"cylinder force of the whole hand ({claws} claws, rod mass once), positive pushing toward increasing s",
    )
    prog.output(
        "force_paper",
        f_paper,
        "N",
        "the paper's unilateral driving force F (Eq. 9-11 with m3 = m_rod: half the cylinder force, rod mass in each half)",
    )
    return prog
