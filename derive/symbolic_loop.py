"""SymPy derivation of a closed vector loop: position, velocity, acceleration.

From a :class:`pipeclamp.loop.LoopSpec` (the design's declarative loop) this
module derives, with the paper's symbols (``l1``, ``phi1``, ``s``):

* the loop-closure equations, the projections of the vector equation on x and
  y (the paper's Eq. 2 for loop ``eq1``, Eq. 4 for ``eq3``);
* their first and second time derivatives (Eq. 5-6 and Eq. 7-8);
* the closed-form position solution on an assembly branch: the triangle formed
  by the two links with unknown angles and the known vectors, solved with one
  square root for the sines and cosines of both angles (no inverse
  trigonometric function; phi1, phi2 themselves by one atan2 each);
* the velocity ratios d(phi)/ds from the loop's linear system
  ``Phi_psi * psi' = -Phi_s`` and the second ratios d2(phi)/ds2 from
  ``Phi_psi * psi'' = -gamma(psi', 1)``; the time rates follow as
  ``dphi = phi' * sdot`` and ``ddphi = phi'' * sdot**2 + phi' * sddot``.
"""

from __future__ import annotations

import sympy as sp

from pipeclamp.loop import DRIVE, UNKNOWNS, LinearExpr, LoopSpec

from .drive_io import MOMENT_MEANING
from .program import Program, design_symbol


def exact_number(x: float) -> sp.Expr:
    """A float from a design file as an exact SymPy number (pi multiples recognised)."""
    if x == 0:
        return sp.Integer(0)
    ratio = sp.nsimplify(x / float(sp.pi), rational=True, tolerance=1e-15)
    if ratio.q <= 24 and abs(float(ratio) * float(sp.pi) - x) <= 1e-15 * abs(x):
        return ratio * sp.pi
    return sp.nsimplify(x, rational=True)


class SymbolicLoop:
    """The symbolic form of one loop type.

    Attributes: ``s`` (piston coordinate), ``phi`` = (phi1, phi2),
    ``params`` (name -> Symbol) for the loop's constant parameters.
    """

    def __init__(self, spec: LoopSpec):
        self.spec = spec
        self.s = sp.Symbol("s", real=True)
        self.phi = (sp.Symbol("phi1", real=True), sp.Symbol("phi2", real=True))
        #: design name -> symbol, in the design's own namespace (see :func:`.program.design_symbol`)
        self.params = {
            name: design_symbol(i, any(name in v.length.coef for v in spec.vectors))
            for i, name in enumerate(spec.parameters)
        }

    def shown(self, expr):
        """``expr`` with the design's parameters under the design's names, to read (not to compute)."""
        return sp.sympify(expr).subs({sym: sp.Symbol(name, **sym.assumptions0) for name, sym in self.params.items()})

    # ---- expressions ------------------------------------------------------------------
    def linear(self, expr: LinearExpr, values: dict) -> sp.Expr:
        out = exact_number(expr.const)
        for name, c in expr.coefficients:
            out += exact_number(c) * values[name]
        return out

    def _values(self, phi1, phi2, s) -> dict:
        return {**self.params, DRIVE: s, UNKNOWNS[0]: phi1, UNKNOWNS[1]: phi2}

    def residual(self, phi1=None, phi2=None, s=None) -> sp.Matrix:
        """Loop closure residual (x, y): the vector equation projected on the axes."""
        phi1 = self.phi[0] if phi1 is None else phi1
        phi2 = self.phi[1] if phi2 is None else phi2
        s = self.s if s is None else s
        vals = self._values(phi1, phi2, s)
        rx = sp.Integer(0)
        ry = sp.Integer(0)
        for v in self.spec.vectors:
            length = self.linear(v.length, vals)
            ang = self.linear(v.angle, vals)
            rx += v.sign * length * sp.cos(ang)
            ry += v.sign * length * sp.sin(ang)
        return sp.Matrix([rx, ry])

    def time_derivatives(self) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, dict]:
        """The closure residual and its first and second time derivatives.

        Returns (Phi, dPhi/dt, d2Phi/dt2, symbols) with the rates written as the
        symbols ``phi1d, phi2d, sd`` and ``phi1dd, phi2dd, sdd`` (in ``symbols``).
        """
        t = sp.Symbol("t", real=True)
        f1, f2, fs = (sp.Function(n)(t) for n in ("phi1", "phi2", "s"))
        phi = self.residual(f1, f2, fs)
        sym = {
            "phi1d": sp.Symbol("phi1d", real=True),
            "phi2d": sp.Symbol("phi2d", real=True),
            "sd": sp.Symbol("sd", real=True),
            "phi1dd": sp.Symbol("phi1dd", real=True),
            "phi2dd": sp.Symbol("phi2dd", real=True),
            "sdd": sp.Symbol("sdd", real=True),
        }
        rep = {
            f1.diff(t, 2): sym["phi1dd"],
            f2.diff(t, 2): sym["phi2dd"],
            fs.diff(t, 2): sym["sdd"],
        }
        rep1 = {f1.diff(t): sym["phi1d"], f2.diff(t): sym["phi2d"], fs.diff(t): sym["sd"]}
        back = {f1: self.phi[0], f2: self.phi[1], fs: self.s}

        def clean(m):
            return m.subs(rep).subs(rep1).subs(back)

        return clean(phi), clean(phi.diff(t)), clean(phi.diff(t, 2)), sym

    # ---- the program ------------------------------------------------------------------
    def kinematics_program(self, name: str | None = None, angle=None) -> Program:
        """Position, velocity ratios and time rates as a straight-line program.

        Inputs: s (m), sdot (m/s), sddot (m/s^2), moment (N*m, used by the
        dynamics). Parameters: the loop's constants, then ``branch`` (+1/-1),
        ``phi1_ref``, ``phi2_ref`` (rad: the angles are returned within pi of
        these, normally the start angles).

        ``angle(prog, r, sin_d, cos_d, ref)`` builds angle r (0: phi1, 1: phi2)
        from the sine and cosine of its offset d from ``ref``; the default is
        ``ref + atan2(sin_d, cos_d)``. (Specialized code passes a polynomial
        arctangent valid on the stroke, see :mod:`.specialize`.)
        """
        spec = self.spec
        prog = Program(name or f"{spec.name}_state")
        s = self.s
        sdot, sddot, moment = (sp.Symbol(n, real=True) for n in ("sdot", "sddot", "moment"))
        prog.inputs = [
            (s, "m", "piston-rod coordinate along the cylinder axis, increasing as the rod extends"),
            (sdot, "m/s", "piston-rod speed ds/dt"),
            (sddot, "m/s^2", "piston-rod acceleration d2s/dt2"),
            (moment, "N*m", MOMENT_MEANING),
        ]
        for pname, psym in self.params.items():
            unit = "m" if psym.is_positive else "rad"
            prog.params.append((psym, unit, f"loop parameter {pname}"))
            prog.design_names[psym] = pname
        branch = sp.Symbol("branch", real=True)
        ref = (sp.Symbol("phi1_ref", real=True), sp.Symbol("phi2_ref", real=True))
        prog.params += [
            (branch, "1", "assembly branch, +1 or -1"),
            (ref[0], "rad", "reference for phi1: the result lies within pi of it (the start angle)"),
            (ref[1], "rad", "reference for phi2: the result lies within pi of it (the start angle)"),
        ]

        ia, ib = spec.unknown_vectors
        zero_phi = self._values(sp.Integer(0), sp.Integer(0), s)
        vals = self._values(*self.phi, s)
        # known part K(s) of the loop; d = -K is what the two unknown links span
        kx = sp.Integer(0)
        ky = sp.Integer(0)
        for k, v in enumerate(spec.vectors):
            if k in (ia, ib):
                continue
            length = self.linear(v.length, vals)
            ang = self.linear(v.angle, vals)
            kx += v.sign * length * sp.cos(ang)
            ky += v.sign * length * sp.sin(ang)
        dx = prog.let("dx", -kx)
        dy = prog.let("dy", -ky)
        va, vb = spec.vectors[ia], spec.vectors[ib]
        a_expr = va.sign * self.linear(va.length, vals)
        b_expr = vb.sign * self.linear(vb.length, vals)
        a = prog.let("a", a_expr) if not a_expr.is_Atom else a_expr
        b = prog.let("b", b_expr) if not b_expr.is_Atom else b_expr
        # a*uA + b*uB = d: law of cosines, one square root
        dd = prog.let("dd", dx**2 + dy**2)
        e = prog.let("e", a**2 - b**2 + dd)
        closure = prog.let("closure", 4 * a**2 * dd - e**2)  # >= 0 where the loop closes
        root = prog.let("root", branch * sp.sqrt(closure))
        inv2dd = prog.let("inv2dd", 1 / (2 * dd))
        ax = prog.let("ax", (e * dx - root * dy) * inv2dd)
        ay = prog.let("ay", (e * dy + root * dx) * inv2dd)
        ca = prog.let("cA", ax / a)
        sa = prog.let("sA", ay / a)
        cb = prog.let("cB", (dx - ax) / b)
        sb = prog.let("sB", (dy - ay) / b)

        # unknown angles from the two link angles psiA, psiB (integer map T)
        psi = (sp.Symbol("psiA", real=True), sp.Symbol("psiB", real=True))
        trig = {sp.cos(psi[0]): ca, sp.sin(psi[0]): sa, sp.cos(psi[1]): cb, sp.sin(psi[1]): sb}
        offsets = [self.linear(spec.vectors[i].angle, zero_phi) for i in (ia, ib)]
        t = spec.unknown_matrix
        for r, label in enumerate(("phi1", "phi2")):
            arg = sum(t[r][j] * (psi[j] - offsets[j]) for j in range(2)) - ref[r]
            c = sp.expand_trig(sp.cos(sp.expand(arg))).subs(trig)
            si = sp.expand_trig(sp.sin(sp.expand(arg))).subs(trig)
            value = ref[r] + sp.atan2(si, c) if angle is None else angle(prog, r, si, c, ref[r])
            prog.output(label, value, "rad", _ANGLE_MEANING[r])

        # velocity ratios: Phi(psi, s) = a(s) u(psiA) + b(s) u(psiB) + K(s) = 0
        phi_psi = self._link_residual(psi, s)
        jac = phi_psi.jacobian(psi).subs(trig)
        phis = phi_psi.diff(s).subs(trig)
        j = [[prog.let(f"J{r + 1}{c + 1}", jac[r, c]) for c in range(2)] for r in range(2)]
        fs = [prog.let(f"Phis{r + 1}", phis[r]) for r in range(2)]
        det = prog.let("detJ", j[0][0] * j[1][1] - j[0][1] * j[1][0])
        invdet = prog.let("invdetJ", 1 / det)
        jm = sp.Matrix(j)
        adj = jm.adjugate()

        def solve(rhs):
            sol = adj * sp.Matrix(rhs)
            return [sol[0] * invdet, sol[1] * invdet]

        dpsi = solve([-fs[0], -fs[1]])
        dpsi_ds = [prog.let(f"dpsi{n}_ds", dpsi[k]) for k, n in enumerate("AB")]
        # second ratios: d2/ds2 of Phi along the loop, gamma at psi' = dpsi_ds, s' = 1
        gamma = self._quadratic_terms(phi_psi, psi, s, trig, dpsi_ds)
        g = [prog.let(f"gamma{r + 1}", gamma[r]) for r in range(2)]
        d2psi = solve([-g[0], -g[1]])
        d2psi_ds2 = [prog.let(f"d2psi{n}_ds2", d2psi[k]) for k, n in enumerate("AB")]
        ratio = [prog.let(f"dphi{r + 1}_ds", t[r][0] * dpsi_ds[0] + t[r][1] * dpsi_ds[1]) for r in range(2)]
        ratio2 = [prog.let(f"d2phi{r + 1}_ds2", t[r][0] * d2psi_ds2[0] + t[r][1] * d2psi_ds2[1]) for r in range(2)]
        sdot2 = prog.let("sdot2", sdot**2)
        for r in range(2):
            prog.output(f"dphi{r + 1}", ratio[r] * sdot, "rad/s", f"d(phi{r + 1})/dt")
        for r in range(2):
            prog.output(f"ddphi{r + 1}", ratio2[r] * sdot2 + ratio[r] * sddot, "rad/s^2", f"d2(phi{r + 1})/dt2")
        prog.output("dphi1_ds", ratio[0], "rad/m", "velocity ratio d(phi1)/ds")
        prog.output("d2phi1_ds2", ratio2[0], "rad/m^2", "derivative of the velocity ratio, d2(phi1)/ds2")
        prog.output("dphi2_ds", ratio[1], "rad/m", "velocity ratio d(phi2)/ds")
        prog.output("d2phi2_ds2", ratio2[1], "rad/m^2", "d2(phi2)/ds2")
        prog.output(
            "closure", closure, "m^4", "closure margin: 16*area^2 of the triangle of the two unknown links, < 0 where the loop cannot close"
        )
        return prog

    def _link_residual(self, psi, s) -> sp.Matrix:
        """The loop with the two unknown link angles as free symbols psiA, psiB."""
        spec = self.spec
        ia, ib = spec.unknown_vectors
        vals = self._values(*self.phi, s)
        rx = sp.Integer(0)
        ry = sp.Integer(0)
        for k, v in enumerate(spec.vectors):
            length = self.linear(v.length, vals)
            ang = psi[0] if k == ia else psi[1] if k == ib else self.linear(v.angle, vals)
            rx += v.sign * length * sp.cos(ang)
            ry += v.sign * length * sp.sin(ang)
        return sp.Matrix([rx, ry])

    @staticmethod
    def _quadratic_terms(phi_psi, psi, s, trig, rates) -> sp.Matrix:
        """gamma = d2Phi/dt2 with psi'' = s'' = 0, at psi' = rates, s' = 1 (a quadratic form)."""
        z = list(psi) + [s]
        zd = list(rates) + [sp.Integer(1)]
        out = []
        for r in range(2):
            acc = sp.Integer(0)
            for i in range(3):
                for k in range(3):
                    acc += phi_psi[r].diff(z[i], z[k]) * zd[i] * zd[k]
            out.append(sp.expand(acc.subs(trig)))
        return sp.Matrix(out)


_ANGLE_MEANING = (
    "arm angle phi1 (the paper's phi1, as the loop defines it)",
    "coupler angle phi2 (the paper's phi2, as the loop defines it)",
)
