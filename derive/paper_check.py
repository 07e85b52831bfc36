"""The paper's equations checked against the derivation, equation by equation.

For each printed equation (:mod:`pipeclamp_derive.paper`) the derived
counterpart comes from the loop descriptions (:mod:`.symbolic_loop`) and the
equivalent model (:mod:`.equivalent_model`); :mod:`.checks` decides whether
they agree. Where they do not agree as they stand, the check looks for a
change of frame that makes them agree (axes rotated or reflected, phi2
measured from the arm) before it calls them different. Where they differ, it
says what differs: which terms, which coefficients, and whether the printed
equation is dimensionally homogeneous.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from pipeclamp.design import BUILTIN_LOOPS

from . import paper as P
from .checks import decide, format_dimension, homogeneity, match_rows, monomials, residual, term_diff
from .equivalent_model import unilateral_model
from .paper_notes import BRANCH_SLOT, CROSS_FRAME_SLOT, DesignHooks, fill_design_notes
from .symbolic_loop import SymbolicLoop

HOLDS = "holds"
HOLDS_FRAME = "holds after a change of frame"
DIFFERS = "differs"


@dataclass
class Finding:
    """The verdict on one printed equation."""

    key: str
    title: str
    printed: str
    derived: str
    verdict: str
    method: str
    frame: str | None = None
    differences: list[str] = field(default_factory=list)
    corrected: str | None = None
    dimensions: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def label(self) -> str:
        return "Kinetic equation after Eq. 14" if self.key == "kinetic" else f"Eq. {self.key}"

    def as_dict(self) -> dict:
        return {
            "equation": self.label,
            "key": self.key,
            "title": self.title,
            "printed": self.printed,
            "derived": self.derived,
            "verdict": self.verdict,
            "method": self.method,
            "frame": self.frame,
            "differences": self.differences,
            "corrected": self.corrected,
            "dimensions": self.dimensions,
            "notes": self.notes,
        }


def tex(e) -> str:
    return sp.latex(e, symbol_names=P.LATEX_NAMES)


def tex_rows(rows) -> str:
    body = r" \\ ".join(tex(r) for r in rows)
    return body if len(rows) == 1 else r"\begin{cases} " + body + r" \end{cases}"


def _zero_rows(exprs):
    return [sp.Eq(sp.expand(e), 0) for e in exprs]


def _dimension_text(exprs, reference=None) -> str:
    """Dimensional homogeneity of residuals; where it fails, the terms off the expected dimension.

    The expected dimension is that of ``reference`` (for example the left side
    of the equation) where its terms agree on one, else the most common one.
    """
    h = homogeneity(exprs)
    ref_dim = None
    if reference is not None:
        ref = homogeneity([reference])
        if ref["homogeneous"] and ref["rows"][0]:
            ref_dim = next(iter(ref["rows"][0]))
    if h["homogeneous"]:
        dims = [next(iter(r)) for r in h["rows"] if r]
        return "homogeneous: every term in " + ", ".join(sorted({format_dimension(d) for d in dims}))
    parts = []
    for i, r in enumerate(h["rows"]):
        if len(r) > 1:
            main = ref_dim if ref_dim in r else max(r, key=lambda d: len(r[d]))
            off = "; ".join(
                f"{format_dimension(d)}: " + ", ".join(f"${tex(t)}$" for t in ts[:3]) + (f" and {len(ts) - 3} more" if len(ts) > 3 else "")
                for d, ts in sorted(r.items(), key=lambda kv: -len(kv[1]))
                if d != main
            )
            what = "the left side's terms" if main == ref_dim else "most terms"
            parts.append(f"row {i + 1}: {what} in {format_dimension(main)}, but {off}")
    return "NOT homogeneous: " + " | ".join(parts)


def _combine(methods) -> str:
    methods = set(methods)
    return "symbolic" if methods == {"symbolic"} else "; ".join(sorted(methods))


# --------------------------------------------------------------------------------------
# Loop equations (Eq. 1-8)
# --------------------------------------------------------------------------------------
_LOOP_OF = {"1": "eq1", "2": "eq1", "5": "eq1", "7": "eq1", "3": "eq3", "4": "eq3", "6": "eq3", "8": "eq3"}


def _derived_loop(key: str):
    sl = SymbolicLoop(BUILTIN_LOOPS[_LOOP_OF[key]])
    # rename the loop's symbols onto the paper module's (same names, same assumptions)
    ren = {sl.s: P.s, sl.phi[0]: P.phi1, sl.phi[1]: P.phi2}
    ren.update({sym: getattr(P, name) for name, sym in sl.params.items()})
    r0, r1, r2, sym = sl.time_derivatives()
    ren.update({sym["phi1d"]: P.phi1d, sym["phi2d"]: P.phi2d, sym["sd"]: P.sd})
    ren.update({sym["phi1dd"]: P.phi1dd, sym["phi2dd"]: P.phi2dd, sym["sdd"]: P.sdd})
    return [list(m.subs(ren)) for m in (r0, r1, r2)]


def check_rows(eq: P.PrintedEquation, derived_exprs, what: str) -> Finding:
    match = match_rows(eq.rows, derived_exprs)
    derived_tex = tex_rows(_zero_rows(derived_exprs))
    dims = _dimension_text([residual(r) for r in eq.rows])
    if match is not None:
        return Finding(
            eq.key, eq.title, eq.latex, derived_tex, HOLDS, _combine(m[2].method for m in match),
            dimensions=dims, notes=[what] + list(eq.notes),
        )
    diffs = []
    for i, row in enumerate(eq.rows):
        best = min(
            ((j, sg) for j in range(len(derived_exprs)) for sg in (1, -1)),
            key=lambda js: sp.count_ops(sp.expand(residual(row) - js[1] * derived_exprs[js[0]])),
        )
        d = sp.expand(residual(row) - best[1] * derived_exprs[best[0]])
        diffs.append(f"row {i + 1}: printed minus derived (row {best[0] + 1}) leaves ${tex(d)}$")
    return Finding(
        eq.key, eq.title, eq.latex, derived_tex, DIFFERS, "numerical counterexample", differences=diffs,
        corrected=derived_tex, dimensions=dims, notes=[what] + list(eq.notes),
    )


_QUARTER = [sp.Integer(0), sp.pi / 2, sp.pi, 3 * sp.pi / 2]


def check_vector_equation(eq: P.PrintedEquation, derived_residual) -> Finding:
    """A printed vector equation (Eq. 1, 3): find the directions that make its projections the derived loop.

    Each link vector may lie at +-phi_k plus a multiple of pi/2 (l1 with phi1,
    l2 with phi2), every other vector along a multiple of pi/2; the candidates
    are screened numerically and the match confirmed by :func:`decide`.
    """
    rng = np.random.default_rng(3)
    syms = [P.l1, P.l2, P.l3, P.s, P.phi1, P.phi2]
    pts = rng.uniform(0.1, 1.0, (6, 4))  # 4 random points, one column each
    val = dict(zip(syms, pts))
    f_der = sp.lambdify(syms, list(derived_residual), "numpy")
    target = np.array(f_der(*pts), dtype=float)
    link_angle = {P.l1: P.phi1, P.l2: P.phi2}
    options = []
    for length, _ in eq.vectors:
        if length in link_angle:
            options.append([(sg, link_angle[length], c) for sg in (1, -1) for c in _QUARTER])
        else:
            options.append([(0, None, c) for c in _QUARTER])
    for combo in itertools.product(*options):
        vx = np.zeros(pts.shape[1])
        vy = np.zeros(pts.shape[1])
        for (length, side), (sg, ang, c) in zip(eq.vectors, combo):
            a = float(c) + (sg * val[ang] if ang is not None else 0.0)
            vx = vx + side * val[length] * np.cos(a)
            vy = vy + side * val[length] * np.sin(a)
        sign = next((sg for sg in (1, -1) if np.allclose(sg * np.array([vx, vy]), target, atol=1e-12)), None)
        if sign is None:
            continue
        angles = [sg * ang + c if ang is not None else c for sg, ang, c in combo]
        vec = sp.Matrix([0, 0])
        for (length, side), a in zip(eq.vectors, angles):
            vec += side * length * sp.Matrix([sp.cos(a), sp.sin(a)])
        decisions = [decide(sign * vec[i], derived_residual[i]) for i in range(2)]
        if all(d.equal for d in decisions):
            dirs = ", ".join(f"${tex(length)}$ at ${tex(a)}$" for (length, _), a in zip(eq.vectors, angles))
            return Finding(
                eq.key, eq.title, eq.latex, tex_rows(_zero_rows(derived_residual)), HOLDS,
                _combine(d.method for d in decisions),
                dimensions=_dimension_text(list(vec)),
                notes=[
                    f"The directions come from the paper's figures, which the text does not give; the first "
                    f"that make its projections the loop: {dirs} (angles from the x-axis).",
                ],
            )
    return Finding(eq.key, eq.title, eq.latex, tex_rows(_zero_rows(derived_residual)), DIFFERS,
                   "no assignment of directions projects onto the loop")


# --------------------------------------------------------------------------------------
# Equivalent model (Eq. 9-11)
# --------------------------------------------------------------------------------------
def check_equivalent_model() -> list[Finding]:
    u = unilateral_model()
    ren = {sp.Symbol("J1", positive=True): P.J1, sp.Symbol("m3", positive=True): P.m3}
    ren.update({sp.Symbol("M", real=True): P.M, sp.Symbol("F", real=True): P.F})
    ren.update({sp.Symbol("phi1", real=True): P.phi1, sp.Symbol("phi1d", real=True): P.phi1d})
    ren.update({sp.Symbol("phi1dd", real=True): P.phi1dd, u.S1: P.S1, u.S2: P.S2})
    Jv, Mv, lhs = (sp.sympify(x).subs(ren) for x in (u.Jv, u.Mv, u.lagrange_lhs))
    kin = {P.sd: P.S1 * P.phi1d}  # sdot = (ds/dphi1) * phi1dot
    what = ("Derived from the unilateral model's kinetic energy T = J1*phi1d^2/2 + m3*sdot^2/2 and the virtual "
            "work F*ds - M*dphi1, with s = S(phi1) and sdot/phi1dot = dS/dphi1.")
    out = []
    e9, e10, e11 = P.printed("9"), P.printed("10"), P.printed("11")
    d9 = decide(e9.rows[0].rhs.subs(kin), Mv)
    out.append(Finding("9", e9.title, e9.latex, tex(sp.Eq(P.Mv, Mv)), HOLDS if d9.equal else DIFFERS, d9.method,
                       dimensions=_dimension_text([residual(e9.rows[0])]), notes=[what]))
    d10 = decide(e10.rows[0].rhs.subs(kin), Jv)
    out.append(Finding("10", e10.title, e10.latex, tex(sp.Eq(P.Jv, Jv)), HOLDS if d10.equal else DIFFERS, d10.method,
                       dimensions=_dimension_text([residual(e10.rows[0])]), notes=[what]))
    dJv = sp.diff(Jv, P.S1) * P.S2  # Jv depends on phi1 through S1 only
    printed11 = e11.rows[0].rhs.subs({P.Jv: Jv, P.dJv: dJv})
    d11 = decide(printed11, lhs)
    out.append(Finding("11", e11.title, e11.latex, tex(sp.Eq(P.Mv, lhs)), HOLDS if d11.equal else DIFFERS, d11.method,
                       dimensions=_dimension_text([residual(e11.rows[0])]),
                       notes=["Lagrange's equation d/dt(dT/dphi1d) - dT/dphi1 = M_v for T = J_v(phi1) phi1d^2/2, "
                              "with J_v and M_v as derived for Eq. 9-10."]))
    return out


# --------------------------------------------------------------------------------------
# The kinetic diagram's frame (Eq. 12-14) and the kinetic equation
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Frame:
    """New angle = eps*old + c for every direction; phi2 convention: coupler at ``coupler`` (new symbols)."""

    eps: int
    c: sp.Expr
    coupler: sp.Expr

    @property
    def is_identity(self) -> bool:
        return self.eps == 1 and self.c == 0 and self.coupler == P.phi2

    def old_angles(self):
        """(phi1, phi2) of Eq. 2 in terms of the new frame's phi1, phi2."""
        return sp.expand(self.eps * (P.phi1 - self.c)), sp.expand(self.eps * (self.coupler - self.c))

    def axes(self) -> str:
        def img(theta):
            a = float(self.eps * theta + self.c)
            return round(math.cos(a)), round(math.sin(a))

        ex, ey = img(0.0), img(math.pi / 2)  # images of the old x and y axes
        names = {(1, 0): "x", (-1, 0): "-x", (0, 1): "y", (0, -1): "-y"}
        return f"the old x-axis along the new {names[ex]}, the old y-axis along the new {names[ey]}"

    def describe(self) -> str:
        o1, o2 = self.old_angles()
        conv = {
            P.phi2: "phi2 absolute",
            P.phi1 - P.phi2: "the coupler at phi1 - phi2 (phi2 measured from the coupler to the arm)",
            P.phi2 - P.phi1: "the coupler at phi2 - phi1 (phi2 measured from the arm to the coupler)",
            P.phi1 + P.phi2: "the coupler at phi1 + phi2 (phi2 measured from the arm)",
        }[self.coupler]
        return (
            f"{self.axes()}; {conv}: $\\varphi_1^{{(2)}} = {tex(o1)}$, $\\varphi_2^{{(2)}} = {tex(o2)}$ "
            f"in terms of this equation's $\\varphi_1, \\varphi_2$"
        )


def _frames():
    couplers = [P.phi2, P.phi1 - P.phi2, P.phi2 - P.phi1, P.phi1 + P.phi2]
    for coupler in couplers:
        for eps in (1, -1):
            for c in _QUARTER:
                yield Frame(eps, c, coupler)


def find_frame(eq: P.PrintedEquation, old_residual):
    """The first frame (identity first) in which the printed rows are the derived loop."""
    rng = np.random.default_rng(5)
    syms = [P.l1, P.l2, P.l3, P.s, P.phi1, P.phi2]
    pts = [dict(zip(syms, rng.uniform(0.1, 1.0, 6))) for _ in range(3)]
    printed_vals = [
        np.array([float(residual(r).subs(p)) for r in eq.rows]) for p in pts
    ]
    for fr in sorted(_frames(), key=lambda f: not f.is_identity):
        o1, o2 = fr.old_angles()
        mapped = [sp.expand(r.subs({P.phi1: o1, P.phi2: o2}, simultaneous=True)) for r in old_residual]
        f = sp.lambdify(syms, mapped, "numpy")
        good = True
        for p, pv in zip(pts, printed_vals):
            mv = np.array(f(*[p[s] for s in syms]), dtype=float)
            if not all(any(np.isclose(pv[i], sg * mv[j], atol=1e-12) for j in range(2) for sg in (1, -1)) for i in range(2)):
                good = False
                break
        if not good:
            continue
        match = match_rows(eq.rows, mapped)
        if match is not None:
            return fr, mapped, match
    return None, None, None


def check_kinetic_diagram() -> tuple[list[Finding], "DesignHooks | None"]:
    """Eq. 12, 13, 14 and the kinetic equation, in the frame that Eq. 12 turns out to use; and what
    the design's notes need (None where Eq. 12 or 13 found no match)."""
    old = _derived_loop("2")[0]
    e12, e13, e14, ek = (P.printed(k) for k in ("12", "13", "14", "kinetic"))
    out = []
    frame, mapped, match = find_frame(e12, old)
    if frame is None:
        out.append(Finding("12", e12.title, e12.latex, tex_rows(_zero_rows(old)), DIFFERS,
                           "no frame of the family (rotations, reflections, phi2 conventions) matches"))
        return out, None
    verdict = HOLDS if frame.is_identity else HOLDS_FRAME
    frame_text = None if frame.is_identity else frame.describe()
    out.append(Finding("12", e12.title, e12.latex, tex_rows(_zero_rows(mapped)), verdict,
                       _combine(m[2].method for m in match), frame=frame_text,
                       dimensions=_dimension_text([residual(r) for r in e12.rows]),
                       notes=["Derived: the loop of Eq. 2 (loop type eq1) written in this equation's frame."]))

    # Eq. 13: eliminate the coupler angle from the mapped loop
    psi = sp.Symbol("psi", real=True)
    C, S = sp.symbols("C S", real=True)
    o1, _ = frame.old_angles()
    coupler_old = sp.expand(frame.eps * (psi - frame.c))
    rows = [sp.expand(sp.expand_trig(r.subs({P.phi1: o1, P.phi2: coupler_old}, simultaneous=True)))
            for r in old]
    rows = [r.subs({sp.cos(psi): C, sp.sin(psi): S}) for r in rows]
    cs = sp.solve(rows, [C, S], dict=True)[0]
    roots = sp.solve(sp.expand(cs[C] ** 2 + cs[S] ** 2 - 1), P.s)
    s_printed = e13.rows[0].rhs
    k = None
    for i, root in enumerate(roots):
        if decide(s_printed, root).equal:
            k = i
            break
    branch_text = ""
    if k is None:
        out.append(Finding("13", e13.title, e13.latex, " , ".join(f"$s = {tex(r)}$" for r in roots), DIFFERS,
                           "numerical counterexample"))
        return out, None
    sin_at_root = sp.simplify(cs[S].subs(P.s, roots[k]))
    coupler_new = frame.coupler
    sign_pos = decide(sin_at_root, sp.Abs(sin_at_root)).equal
    branch_text = f"\\sin({tex(coupler_new)}) \\geq 0" if sign_pos else f"\\sin({tex(coupler_new)}) \\leq 0"
    hooks = DesignHooks(float(frame.eps), float(frame.c), bool(sign_pos))
    d13 = decide(s_printed, roots[k])
    other = roots[1 - k] if len(roots) == 2 else None
    notes13 = [
        "Derived: the coupler angle eliminated from Eq. 12 (cos^2 + sin^2 = 1), a quadratic in s with two roots, "
        "the two assembly branches.",
        f"The printed form is the root on the branch ${branch_text}$ (arccos returns the principal value, "
        "so sin(arccos) >= 0)" + BRANCH_SLOT,
    ]
    if other is not None:
        notes13.append(f"The other branch: $s = {tex(other)}$.")
    out.append(Finding("13", e13.title, e13.latex, f"s = {tex(roots[k])}", HOLDS_FRAME if not frame.is_identity else HOLDS,
                       d13.method, frame=frame_text, dimensions=_dimension_text([residual(e13.rows[0])]), notes=notes13))

    # Eq. 14: d s / d phi1 on that branch
    X = sp.diff(roots[k], P.phi1)
    d14 = decide(e14.rows[0].rhs, X)
    out.append(Finding("14", e14.title, e14.latex, f"\\frac{{ds}}{{d\\varphi_1}} = {tex(sp.simplify(X))}",
                       (HOLDS_FRAME if not frame.is_identity else HOLDS) if d14.equal else DIFFERS, d14.method,
                       frame=frame_text, dimensions=_dimension_text([residual(e14.rows[0])]),
                       notes=[f"Derived: the derivative of Eq. 13's root with respect to phi1, on the branch ${branch_text}$."]))

    kinetic, hooks.force_paper = check_kinetic_equation(ek, X, frame, frame_text)
    out.append(kinetic)
    return out, hooks


def check_kinetic_equation(ek: P.PrintedEquation, X, frame: Frame, frame_text) -> tuple[Finding, object]:
    """The kinetic equation after Eq. 14 against the derivation; and, for the design's cross-frame
    note (:func:`fill_design_notes`), the corrected equation's F as a CasADi function."""
    u = unilateral_model()
    ren = {sp.Symbol("J1", positive=True): P.J1, sp.Symbol("m3", positive=True): P.m3,
           sp.Symbol("M", real=True): P.M, sp.Symbol("F", real=True): P.F,
           sp.Symbol("phi1", real=True): P.phi1, sp.Symbol("phi1d", real=True): P.phi1d,
           sp.Symbol("phi1dd", real=True): P.phi1dd}
    Mv = sp.sympify(u.Mv).subs(ren)
    lhs = sp.sympify(u.lagrange_lhs).subs(ren)
    dX = sp.diff(X, P.phi1)
    derived_full = sp.Eq(Mv.subs({u.S1: X}), lhs.subs({u.S1: X, u.S2: dX}))
    printed_full = ek.rows[0]
    dec = decide(residual(printed_full), residual(derived_full), n=24, symbolic=False)

    # abbreviated forms for reading: w = l3 - l1 cos(phi1), R = sqrt(l2^2 - w^2)
    W, R = P.W, P.R
    full = {W: P.W_FULL, R: P.R_FULL}
    Xa = P.l1 * sp.cos(P.phi1) - W * P.l1 * sp.sin(P.phi1) / R
    assert decide(Xa.subs(full), X).equal, "abbreviated X must be the derived ds/dphi1"

    def d_dphi1(e):  # total derivative with w(phi1), R(phi1)
        return sp.diff(e, P.phi1) + sp.diff(e, W) * P.l1 * sp.sin(P.phi1) + sp.diff(e, R) * (-W * P.l1 * sp.sin(P.phi1) / R)

    dXa = sp.expand(d_dphi1(Xa))
    derived_a = sp.Eq(Mv.subs({u.S1: Xa}), lhs.subs({u.S1: Xa, u.S2: dXa}))
    printed_a = P.kinetic_printed(W, R)
    xs = sp.Symbol("X", real=True)
    lat = {**P.LATEX_NAMES, xs: "X"}

    def t(e):
        return sp.latex(e, symbol_names=lat)

    corrected = (
        f"-M + F X = \\left[J_1 + m_3 X^2\\right] \\ddot{{\\varphi}}_1 + m_3 \\dot{{\\varphi}}_1^2 X \\left[{t(dXa)}\\right], "
        f"\\quad X = {t(Xa)},\\ w = l_3 - l_1\\cos\\varphi_1,\\ R = \\sqrt{{l_2^2 - w^2}}"
    )
    force = _paper_force_function(derived_full)
    if dec.equal:
        return Finding(ek.key, ek.title, ek.latex, corrected, HOLDS_FRAME, dec.method, frame=frame_text), force

    diffs = []
    gens = [P.F, P.M, P.phi1dd, P.phi1d, P.phi1]
    # right side minus left side, so that coefficients read as printed on the right
    mp = monomials(-residual(printed_a), gens, P.phi1)
    md = monomials(-residual(derived_a), gens, P.phi1)
    unmatched_p, unmatched_d = [], []
    for mono in sorted(set(mp) | set(md), key=str):
        cp, cd = mp.get(mono, sp.Integer(0)), md.get(mono, sp.Integer(0))
        if cp != 0 and cd != 0:
            same = decide(cp.subs(full), cd.subs(full), n=16, symbolic=False).equal
            name = "the terms free of F, M and the rates" if mono == 1 else f"the coefficient of ${tex(mono)}$"
            if same:
                on_left = sp.expand(printed_a.lhs).coeff(mono) != 0 if mono != 1 else False
                shown = _in_x(-cp if on_left else cp, Xa, xs)
                diffs.append(f"{name}: the same in both (${t(shown)}$, on the {'left' if on_left else 'right'} side)")
            else:
                diffs.append(f"{name}: printed ${t(_in_x(cp, Xa, xs))}$, derived ${t(_in_x(cd, Xa, xs))}$")
        elif cp != 0:
            unmatched_p.append((mono, cp))
        elif cd != 0:
            unmatched_d.append((mono, cd))
    # a printed monomial in a bare angle where the derivation has the angle's rate
    for mono_p, cp in list(unmatched_p):
        for mono_d, cd in list(unmatched_d):
            if mono_p != 1 and sp.simplify(mono_p.subs(P.phi1, P.phi1d) - mono_d) == 0:
                g = _common_factor(cp, cd, Xa)
                bp, bd = sp.expand(sp.cancel(cp / g)), sp.expand(sp.cancel(cd / g))
                td = term_diff(sp.expand(bp), sp.expand(bd))
                detail = [f"${t(mono_p)}$ (a bare angle, squared) stands where the derivation has "
                          f"${t(mono_d)}$; with that read as ${t(mono_d)}$, the common factor "
                          f"${t(_in_x(g, Xa, xs))}$ multiplies printed $[{t(bp)}]$ "
                          f"against derived $[{t(bd)}]$"]
                if td["sign_flipped"]:
                    detail.append("sign flipped in the printed bracket: " + ", ".join(f"${t(x)}$" for x in td["sign_flipped"]))
                if td["only_derived"]:
                    detail.append("missing from the printed bracket: " + ", ".join(f"${t(x)}$" for x in td["only_derived"]))
                if td["only_printed"]:
                    detail.append("in the printed bracket only: " + ", ".join(f"${t(x)}$" for x in td["only_printed"]))
                diffs.append("; ".join(detail))
                unmatched_p.remove((mono_p, cp))
                unmatched_d.remove((mono_d, cd))
                break
    lhs_terms = sp.Add.make_args(sp.expand(printed_a.lhs))
    for mono, cp in unmatched_p:
        term = sp.expand(cp * mono)  # as on the right side
        side = "left" if -term in lhs_terms else "right"
        shown = -term if side == "left" else term
        diffs.append(f"printed term ${t(shown)}$ (on the {side} side) has no counterpart in the derivation")
    for mono, cd in unmatched_d:
        diffs.append(f"derived term ${t(sp.expand(cd * mono))}$ is missing from the printed equation")
    dims = _dimension_text([residual(printed_a)], reference=printed_a.lhs) + " (w, R in m)"
    notes = [
        "Derived: Eq. 9-11 (checked above) with ds/dphi1 from Eq. 14 (checked above): "
        "-M + F X = (J1 + m3 X^2) phi1dd + m3 phi1d^2 X dX/dphi1.",
        f"Printed and derived differ: {dec.method}, largest relative difference {dec.worst:.3g}.",
    ]
    notes.append(CROSS_FRAME_SLOT)
    return Finding(ek.key, ek.title, ek.latex, corrected, DIFFERS, dec.method, frame=frame_text,
                   differences=diffs, corrected=corrected, dimensions=dims, notes=notes + list(ek.notes)), force


def _in_x(e, Xa, xs):
    """``e`` written with the bracket X = ds/dphi1 where that makes it simpler (no w, R, sin left)."""
    num, den = sp.fraction(sp.together(Xa))
    # X = num/den is linear in sin(phi1): eliminate sin(phi1) in favour of X
    sn = sp.sin(P.phi1)
    a1 = sp.expand(num).coeff(sn)
    a0 = sp.expand(num - a1 * sn)
    sol = (xs * den - a0) / a1
    cand = sp.factor(sp.simplify(sp.together(e).subs(sn, sol)))
    if not cand.has(P.W, P.R, sn) and sp.count_ops(cand) < sp.count_ops(e):
        return cand
    return sp.factor(e)


def _common_factor(cp, cd, Xa):
    """The common factor of two coefficients, as (mass symbols) * X**k where it is one, else their gcd."""
    g = sp.factor(sp.gcd(sp.together(cp), sp.together(cd)))
    k, rest = 0, g
    while True:
        q = sp.cancel(rest / Xa)
        if q.is_Mul or q.is_Symbol or q.is_Number or q.is_Pow:
            if not q.has(P.W, P.R, sp.sin(P.phi1), sp.cos(P.phi1)):
                k, rest = k + 1, q
                continue
        break
    if k == 0:
        return g
    keep = sp.Mul(*[f for f in sp.Mul.make_args(rest) if f.free_symbols and not f.free_symbols <= {P.l1, P.l2, P.l3}])
    return keep * Xa**k


def _paper_force_function(derived_full):
    """F of the corrected kinetic equation (it is linear in F) as a CasADi function of
    (l1, l2, l3, J1, m3, M, phi1, phi1d, phi1dd), in the paper's frame."""
    import casadi as ca

    from .casadi_export import _Translator

    r = sp.expand(residual(derived_full))
    F_expr = -r.subs(P.F, 0) / r.diff(P.F)
    syms = [P.l1, P.l2, P.l3, P.J1, P.m3, P.M, P.phi1, P.phi1d, P.phi1dd]
    xs = [ca.SX.sym(str(x)) for x in syms]
    return ca.Function("paper_force", xs, [_Translator(dict(zip(syms, xs)))(F_expr)],
                       [str(x) for x in syms], ["F"])


def check_all(design=None) -> list[Finding]:
    """Every numbered equation of the paper and the kinetic equation after Eq. 14, in order, with the
    design's notes (see :func:`fill_design_notes`)."""
    findings, hooks = check_all_symbolic()
    fill_design_notes(findings, hooks, design)
    return findings


def check_all_symbolic() -> tuple[list[Finding], DesignHooks]:
    """Every finding that does not depend on a design (the design's sentences left as slots), and
    what :func:`fill_design_notes` needs to fill them."""
    findings = []
    loops = {k: _derived_loop(k) for k in ("1", "3")}
    findings.append(check_vector_equation(P.printed("1"), loops["1"][0]))
    findings.append(check_rows(P.printed("2"), loops["1"][0], "Derived: loop type eq1 projected on x and y."))
    findings.append(check_vector_equation(P.printed("3"), loops["3"][0]))
    findings.append(check_rows(P.printed("4"), loops["3"][0], "Derived: loop type eq3 projected on x and y."))
    findings.append(check_rows(P.printed("5"), loops["1"][1], "Derived: the time derivative of loop eq1."))
    findings.append(check_rows(P.printed("6"), loops["3"][1], "Derived: the time derivative of loop eq3."))
    findings.append(check_rows(P.printed("7"), loops["1"][2], "Derived: the second time derivative of loop eq1."))
    findings.append(check_rows(P.printed("8"), loops["3"][2], "Derived: the second time derivative of loop eq3."))
    findings += check_equivalent_model()
    kinetic, hooks = check_kinetic_diagram()
    findings += kinetic
    return findings, hooks
