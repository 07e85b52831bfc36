"""SymPy straight-line programs to CasADi Functions with named inputs and outputs."""

from __future__ import annotations

import casadi as ca
import sympy as sp

from .program import Program, check_own_name

_UNARY = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.asin: ca.asin,
    sp.acos: ca.acos,
    sp.atan: ca.atan,
    sp.Abs: ca.fabs,
    sp.sign: ca.sign,
    sp.tanh: ca.tanh,
}
_NARY = {sp.Max: ca.fmax, sp.Min: ca.fmin}


class _Translator:
    def __init__(self, env: dict):
        self.env = env
        self.memo: dict = {}

    def __call__(self, e):
        if e in self.memo:
            return self.memo[e]
        out = self._tr(e)
        self.memo[e] = out
        return out

    def _tr(self, e):
        if e.is_Symbol:
            try:
                return self.env[e]
            except KeyError:
                raise KeyError(f"symbol {e} is neither an input, a parameter nor an earlier step") from None
        if e.is_Number or e is sp.pi or e.is_NumberSymbol:
            return ca.SX(float(e))
        if e.is_Add:
            args = [self(a) for a in e.args]
            out = args[0]
            for a in args[1:]:
                out = out + a
            return out
        if e.is_Mul:
            num = [a for a in e.args]
            coeff = [a for a in num if a.is_Number]
            rest = [a for a in num if not a.is_Number]
            out = None
            for a in rest:
                v = self(a)
                out = v if out is None else out * v
            if coeff:
                c = float(sp.Mul(*coeff))
                if out is None:
                    return ca.SX(c)
                if c == -1.0:
                    return -out
                if c != 1.0:
                    out = c * out
            return out
        if e.is_Pow:
            base, ex = e.args
            b = self(base)
            if ex == sp.Rational(1, 2):
                return ca.sqrt(b)
            if ex == sp.Rational(-1, 2):
                return 1 / ca.sqrt(b)
            if ex.is_Integer:
                n = int(ex)
                if n == 2:
                    return b * b
                if n == -1:
                    return 1 / b
                if n == -2:
                    return 1 / (b * b)
                return b ** n
            if ex.is_Rational and ex.q == 2:
                return ca.sqrt(b) ** int(ex.p)
            return b ** self(ex)
        if isinstance(e, sp.atan2):
            return ca.atan2(self(e.args[0]), self(e.args[1]))
        if isinstance(e, sp.Piecewise):
            out = None
            for expr, cond in reversed(e.args):
                val = self(expr)
                out = val if (cond is sp.true or out is None) else ca.if_else(self(cond), val, out)
            return out
        if isinstance(e, sp.core.relational.Relational):
            a, b = self(e.lhs), self(e.rhs)
            ops = {"<": ca.lt, "<=": ca.le, ">": ca.gt, ">=": ca.ge}
            return ops[e.rel_op](a, b)
        for f, g in _NARY.items():
            if isinstance(e, f):
                args = [self(a) for a in e.args]
                out = args[0]
                for a in args[1:]:
                    out = g(out, a)
                return out
        for f, g in _UNARY.items():
            if isinstance(e, f):
                return g(self(e.args[0]))
        raise TypeError(f"cannot translate {type(e).__name__}: {e}")


def program_to_function(prog: Program, name: str | None = None, params_name: str = "params") -> ca.Function:
    """CasADi SX Function of ``prog``: inputs = the program's inputs, then one vector of parameters."""
    for sym, _, _ in prog.inputs:
        check_own_name(str(sym))
    env: dict = {}
    ins = []
    in_names = []
    for sym, _, _ in prog.inputs:
        x = ca.SX.sym(str(sym))
        env[sym] = x
        ins.append(x)
        in_names.append(str(sym))
    p = ca.SX.sym(params_name, len(prog.params))
    for i, (sym, _, _) in enumerate(prog.params):
        env[sym] = p[i]
    ins.append(p)
    in_names.append(params_name)
    tr = _Translator(env)
    for sym, e in prog.steps:
        env[sym] = tr(e)
    outs = [tr(e) for _, e, _, _ in prog.outputs]
    return ca.Function(name or prog.name, ins, outs, in_names, [n for n, _, _, _ in prog.outputs])
