"""The paper's equations as printed, transcribed once (Yan, Wang, Gong: Eq. 1-14
and the unnumbered kinetic equation after Eq. 14).

Each :class:`PrintedEquation` keeps the printed LaTeX and a SymPy transcription
that follows the print literally, typos included: it is what the checks in
:mod:`pipeclamp_derive.checks` compare with the derivation. Nothing here is
corrected by hand.

Symbols: ``phi1d``/``phi1dd`` stand for the first and second time derivatives
of phi1 (likewise phi2, s); ``S1`` for ds/dphi1 (the paper's sdot/phi1dot).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

l1, l2, l3 = sp.symbols("l1 l2 l3", positive=True)
s = sp.Symbol("s", real=True)
phi1, phi2 = sp.symbols("phi1 phi2", real=True)
phi1d, phi2d, sd = sp.symbols("phi1d phi2d sd", real=True)
phi1dd, phi2dd, sdd = sp.symbols("phi1dd phi2dd sdd", real=True)
M, F = sp.symbols("M F", real=True)
J1, m3 = sp.symbols("J1 m3", positive=True)
Jv, Mv, dJv = sp.symbols("J_v M_v dJv", real=True)
S1, S2 = sp.symbols("S1 S2", real=True)  # ds/dphi1, d2s/dphi1^2
#: Abbreviations for reading the kinetic equation: w = l3 - l1*cos(phi1), R = sqrt(l2**2 - w**2).
W, R = sp.symbols("w R", positive=True)

#: LaTeX names of the symbols, for the report.
LATEX_NAMES = {
    phi1: r"\varphi_1",
    phi2: r"\varphi_2",
    phi1d: r"\dot{\varphi}_1",
    phi2d: r"\dot{\varphi}_2",
    phi1dd: r"\ddot{\varphi}_1",
    phi2dd: r"\ddot{\varphi}_2",
    sd: r"\dot{s}",
    sdd: r"\ddot{s}",
    l1: "l_1",
    l2: "l_2",
    l3: "l_3",
    J1: "J_1",
    m3: "m_3",
    Jv: "J_v",
    Mv: "M_v",
    dJv: r"\frac{dJ_v}{d\varphi_1}",
    S1: r"\frac{ds}{d\varphi_1}",
    S2: r"\frac{d^2s}{d\varphi_1^2}",
    W: "w",
    R: "R",
}

#: Physical dimension of each symbol as exponents of (m, kg, s).
DIMENSIONS = {
    l1: (1, 0, 0),
    l2: (1, 0, 0),
    l3: (1, 0, 0),
    s: (1, 0, 0),
    sd: (1, 0, -1),
    sdd: (1, 0, -2),
    phi1: (0, 0, 0),
    phi2: (0, 0, 0),
    phi1d: (0, 0, -1),
    phi2d: (0, 0, -1),
    phi1dd: (0, 0, -2),
    phi2dd: (0, 0, -2),
    M: (2, 1, -2),
    Mv: (2, 1, -2),
    F: (1, 1, -2),
    J1: (2, 1, 0),
    Jv: (2, 1, 0),
    dJv: (2, 1, 0),
    m3: (0, 1, 0),
    S1: (1, 0, 0),
    S2: (1, 0, 0),
    W: (1, 0, 0),
    R: (1, 0, 0),
}


@dataclass(frozen=True)
class PrintedEquation:
    """One numbered equation (or equation set) of the paper, as printed.

    ``rows`` are SymPy equalities; for a vector equation (Eq. 1, 3) ``vectors``
    lists (length symbol, side) with side +1 on the left, -1 on the right.
    """

    key: str
    title: str
    latex: str
    rows: tuple = ()
    vectors: tuple = ()
    notes: tuple = field(default=())


def kinetic_printed(w, R) -> sp.Eq:
    """The unnumbered kinetic equation after Eq. 14, literally as printed.

    ``w`` and ``R`` stand for l3 - l1*cos(phi1) and sqrt(l2**2 - w**2): pass
    the full expressions (as :data:`PRINTED` does) or symbols to abbreviate.
    X, the bracket the paper prints in full three times, is the right side of
    Eq. 14.
    """
    X = l1 * sp.cos(phi1) - w * l1 * sp.sin(phi1) / R
    B = -l1 * sp.sin(phi1) - (l1**2 * sp.sin(phi1) ** 2 - w * l1 * sp.cos(phi1)) / R
    return sp.Eq(-M + F * X, (J1 + m3 * X) * phi1dd + m3 * phi1**2 * X * B - w**2 * l1**2 * sp.sin(phi1) ** 2 / R)


#: l3 - l1*cos(phi1) and sqrt(l2**2 - (l3 - l1*cos(phi1))**2), as the paper writes them.
W_FULL = l3 - l1 * sp.cos(phi1)
R_FULL = sp.sqrt(l2**2 - W_FULL**2)
#: The printed Eq. 14 right-hand side (ds/dphi1).
X_PRINTED = l1 * sp.cos(phi1) - W_FULL * l1 * sp.sin(phi1) / R_FULL

PRINTED: tuple[PrintedEquation, ...] = (
    PrintedEquation(
        "1",
        "Closed vector loop of the master and positioning hands",
        r"\vec{l}_1 + \vec{l}_2 + \vec{l}_3 = \vec{s}",
        vectors=((l1, 1), (l2, 1), (l3, 1), (s, -1)),
    ),
    PrintedEquation(
        "2",
        "Loop projections, master and positioning hands",
        r"\begin{cases} l_1 \cos \varphi_1 + l_2 \cos \varphi_2 = s \\ l_1 \sin \varphi_1 + l_2 \sin \varphi_2 = l_3 \end{cases}",
        rows=(
            sp.Eq(l1 * sp.cos(phi1) + l2 * sp.cos(phi2), s),
            sp.Eq(l1 * sp.sin(phi1) + l2 * sp.sin(phi2), l3),
        ),
    ),
    PrintedEquation(
        "3",
        "Closed vector loop of the adjusting hand",
        r"\vec{l}_1 + \vec{l}_3 = \vec{s} + \vec{l}_2",
        vectors=((l1, 1), (l3, 1), (s, -1), (l2, -1)),
    ),
    PrintedEquation(
        "4",
        "Loop projections, adjusting hand",
        r"\begin{cases} l_1 \cos \varphi_1 = s + l_2 \cos \varphi_2 \\ l_3 - l_1 \sin \varphi_1 = l_2 \sin \varphi_2 \end{cases}",
        rows=(
            sp.Eq(l1 * sp.cos(phi1), s + l2 * sp.cos(phi2)),
            sp.Eq(l3 - l1 * sp.sin(phi1), l2 * sp.sin(phi2)),
        ),
    ),
    PrintedEquation(
        "5",
        "Velocity equations, master and positioning hands",
        r"\begin{cases} -l_1 \sin \varphi_1 \cdot \dot{\varphi}_1 - l_2 \sin \varphi_2 \cdot \dot{\varphi}_2 = \dot{s} \\ l_1 \cos \varphi_1 \cdot \dot{\varphi}_1 + l_2 \cos \varphi_2 \cdot \dot{\varphi}_2 = 0 \end{cases}",
        rows=(
            sp.Eq(-l1 * sp.sin(phi1) * phi1d - l2 * sp.sin(phi2) * phi2d, sd),
            sp.Eq(l1 * sp.cos(phi1) * phi1d + l2 * sp.cos(phi2) * phi2d, 0),
        ),
        notes=("The text says 'differentiating Eq. 2 and 3'; Eq. 2 and 4 are meant (Eq. 3 is the vector form).",),
    ),
    PrintedEquation(
        "6",
        "Velocity equations, adjusting hand",
        r"\begin{cases} -l_1 \sin \varphi_1 \cdot \dot{\varphi}_1 = -l_2 \sin \varphi_2 \cdot \dot{\varphi}_2 + \dot{s} \\ -l_1 \cos \varphi_1 \cdot \dot{\varphi}_1 = l_2 \cos \varphi_2 \cdot \dot{\varphi}_2 \end{cases}",
        rows=(
            sp.Eq(-l1 * sp.sin(phi1) * phi1d, -l2 * sp.sin(phi2) * phi2d + sd),
            sp.Eq(-l1 * sp.cos(phi1) * phi1d, l2 * sp.cos(phi2) * phi2d),
        ),
    ),
    PrintedEquation(
        "7",
        "Acceleration equations, master and positioning hands",
        r"\begin{cases} -l_1(\cos \varphi_1 \cdot \dot{\varphi}_1^2 + \sin \varphi_1 \cdot \ddot{\varphi}_1) - l_2(\cos \varphi_2 \cdot \dot{\varphi}_2^2 + \sin \varphi_2 \cdot \ddot{\varphi}_2) = \ddot{s} \\ l_1(-\sin \varphi_1 \cdot \dot{\varphi}_1^2 + \cos \varphi_1 \cdot \ddot{\varphi}_1) + l_2(-\sin \varphi_2 \cdot \dot{\varphi}_2^2 + \cos \varphi_2 \cdot \ddot{\varphi}_2) = 0 \end{cases}",
        rows=(
            sp.Eq(
                -l1 * (sp.cos(phi1) * phi1d**2 + sp.sin(phi1) * phi1dd)
                - l2 * (sp.cos(phi2) * phi2d**2 + sp.sin(phi2) * phi2dd),
                sdd,
            ),
            sp.Eq(
                l1 * (-sp.sin(phi1) * phi1d**2 + sp.cos(phi1) * phi1dd)
                + l2 * (-sp.sin(phi2) * phi2d**2 + sp.cos(phi2) * phi2dd),
                0,
            ),
        ),
    ),
    PrintedEquation(
        "8",
        "Acceleration equations, adjusting hand",
        r"\begin{cases} -l_1(\cos \varphi_1 \cdot \dot{\varphi}_1^2 + \sin \varphi_1 \cdot \ddot{\varphi}_1) = -l_2(\cos \varphi_2 \cdot \dot{\varphi}_2^2 + \sin \varphi_2 \cdot \ddot{\varphi}_2) + \ddot{s} \\ -l_1(-\sin \varphi_1 \cdot \dot{\varphi}_1^2 + \cos \varphi_1 \cdot \ddot{\varphi}_1) = l_2(-\sin \varphi_2 \cdot \dot{\varphi}_2^2 + \cos \varphi_2 \cdot \ddot{\varphi}_2) \end{cases}",
        rows=(
            sp.Eq(
                -l1 * (sp.cos(phi1) * phi1d**2 + sp.sin(phi1) * phi1dd),
                -l2 * (sp.cos(phi2) * phi2d**2 + sp.sin(phi2) * phi2dd) + sdd,
            ),
            sp.Eq(
                -l1 * (-sp.sin(phi1) * phi1d**2 + sp.cos(phi1) * phi1dd),
                l2 * (-sp.sin(phi2) * phi2d**2 + sp.cos(phi2) * phi2dd),
            ),
        ),
    ),
    PrintedEquation(
        "9",
        "Equivalent moment on the arm",
        r"M_v = -M + F \frac{\dot{s}}{\dot{\phi}_1}",
        rows=(sp.Eq(Mv, -M + F * sd / phi1d),),
    ),
    PrintedEquation(
        "10",
        "Equivalent inertia of the arm",
        r"J_v = J_1 + m_3 \left(\frac{\dot{s}}{\dot{\varphi}_1} \right)^2",
        rows=(sp.Eq(Jv, J1 + m3 * (sd / phi1d) ** 2),),
    ),
    PrintedEquation(
        "11",
        "Equation of motion of the equivalent model",
        r"M_v = J_v \ddot{\varphi}_1 + 0.5 \dot{\varphi}_1^2 \frac{dJ_v}{d\varphi_1}",
        rows=(sp.Eq(Mv, Jv * phi1dd + sp.Rational(1, 2) * phi1d**2 * dJv),),
    ),
    PrintedEquation(
        "12",
        "Loop of the kinetic diagram (Fig. 13)",
        r"\begin{cases} l_3 = l_1 \cos \varphi_1 + l_2 \cos(\varphi_1 - \varphi_2) \\ s = l_1 \sin \varphi_1 + l_2 \sin(\varphi_1 - \varphi_2) \end{cases}",
        rows=(
            sp.Eq(l3, l1 * sp.cos(phi1) + l2 * sp.cos(phi1 - phi2)),
            sp.Eq(s, l1 * sp.sin(phi1) + l2 * sp.sin(phi1 - phi2)),
        ),
    ),
    PrintedEquation(
        "13",
        "Piston coordinate as a function of the arm angle",
        r"s = l_1 \sin \varphi_1 + l_2 \sin(\arccos[\frac{l_3 - l_1 \cos \varphi_1}{l_2}])",
        rows=(sp.Eq(s, l1 * sp.sin(phi1) + l2 * sp.sin(sp.acos((l3 - l1 * sp.cos(phi1)) / l2))),),
    ),
    PrintedEquation(
        "14",
        "Velocity ratio ds/dphi1",
        r"\frac{\dot{s}}{\dot{\varphi}_1} = l_1 \cos \varphi_1 - \frac{(l_3 - l_1 \cos \varphi_1) l_1 \sin \varphi_1}{\sqrt{l_2^2 - (l_3 - l_1 \cos \varphi_1)^2}}",
        rows=(sp.Eq(S1, X_PRINTED),),
    ),
    PrintedEquation(
        "kinetic",
        "Kinetic equation of the master and positioning hands (unnumbered, after Eq. 14)",
        r"-M + F X = [J_1 + m_3 X] \ddot{\varphi}_1 + m_3 \varphi_1^2 [X] [-l_1 \sin \varphi_1 - \frac{l_1^2 \sin^2 \varphi_1 - (l_3 - l_1 \cos \varphi_1) l_1 \cos \varphi_1}{\sqrt{l_2^2 - (l_3 - l_1 \cos \varphi_1)^2}}] - \frac{(l_3 - l_1 \cos \varphi_1)^2 l_1^2 \sin^2 \varphi_1}{\sqrt{l_2^2 - (l_3 - l_1 \cos \varphi_1)^2}},"
        r"\quad X = l_1 \cos \varphi_1 - \frac{(l_3 - l_1 \cos \varphi_1) l_1 \sin \varphi_1}{\sqrt{l_2^2 - (l_3 - l_1 \cos \varphi_1)^2}}",
        rows=(kinetic_printed(W_FULL, R_FULL),),
        notes=("X abbreviates the bracket the paper prints in full three times (the right side of Eq. 14).",),
    ),
)


def printed(key: str) -> PrintedEquation:
    for eq in PRINTED:
        if eq.key == key:
            return eq
    raise KeyError(key)
