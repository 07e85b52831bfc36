"""Generic tools for checking printed equations against derived ones.

* :func:`decide`: is ``a == b``? Symbolically (SymPy simplification) where it
  can tell, else by high-precision evaluation (mpmath, 50 digits) at many
  random points; a difference is always confirmed by a numerical
  counterexample.
* :func:`match_rows`: is a printed equation set the derived set, row by row, up
  to the sign and order of the rows?
* :func:`term_dimensions`: the physical dimension of every additive term of an
  equation, found by scaling the base units (a homogeneous equation has one).
* :func:`monomial_diff`: the coefficients of chosen variables (F, M, phi1dd,
  ...) in a printed and a derived equation, compared one by one.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import mpmath
import sympy as sp

from .paper import DIMENSIONS
from .paper_notes import DPS  # noqa: F401 - the working precision, defined where the report needs no SymPy

#: A difference below this (relative) at 50 digits counts as zero.
ZERO_TOL = mpmath.mpf(10) ** -35

_RANGES = {
    (1, 0, 0): (0.02, 0.3),  # lengths, m
    (0, 0, 0): (-3.1, 3.1),  # angles, rad
}


def _range(sym) -> tuple[float, float]:
    dim = DIMENSIONS.get(sym)
    if dim in _RANGES:
        return _RANGES[dim]
    if sym.is_positive:
        return (0.1, 3.0)
    return (-3.0, 3.0)


class Sampler:
    """Random real points for a set of symbols, rejecting points where an expression is complex."""

    def __init__(self, symbols, seed: int = 1):
        self.symbols = list(symbols)
        self.rng = random.Random(seed)

    def point(self) -> dict:
        pt = {}
        for sym in self.symbols:
            lo, hi = _range(sym)
            pt[sym] = mpmath.mpf(self.rng.uniform(lo, hi))
        return pt


def _free(*exprs):
    out = set()
    for e in exprs:
        out |= sp.sympify(e).free_symbols
    return sorted(out, key=str)


def _is_real(v) -> bool:
    return isinstance(v, mpmath.mpf) or (isinstance(v, mpmath.mpc) and v.imag == 0) or isinstance(v, (int, float))


def _compiled(exprs, symbols):
    """``exprs`` as mpmath functions of ``symbols`` (lambdified once: it costs more than many evaluations)."""
    return [sp.lambdify(symbols, e, modules="mpmath") for e in exprs]


def _values_at(fns, symbols, pt):
    """The values of the compiled ``fns`` at the point ``pt``, 50 digits; None where one is complex or undefined."""
    args = [pt[s] for s in symbols]
    with mpmath.workdps(DPS):
        try:
            vals = [f(*args) for f in fns]
        except (ZeroDivisionError, ValueError):
            return None
        if all(_is_real(v) for v in vals):
            return [mpmath.re(v) for v in vals]
    return None


def evaluate(exprs, symbols, points):
    """Values of ``exprs`` at ``points`` (dicts), 50 digits; None where any is complex or undefined."""
    fns = _compiled(exprs, symbols)
    return [_values_at(fns, symbols, pt) for pt in points]


def real_points(exprs, symbols, n: int = 48, seed: int = 1, tries: int = 4000):
    """``n`` random points (and the values of ``exprs`` there) where every expression is real."""
    sampler = Sampler(symbols, seed)
    fns = _compiled(exprs, symbols)
    pts, vals = [], []
    for _ in range(tries):
        pt = sampler.point()
        v = _values_at(fns, symbols, pt)
        if v is not None:
            pts.append(pt)
            vals.append(v)
            if len(pts) == n:
                break
    return pts, vals


@dataclass(frozen=True)
class Decision:
    equal: bool
    method: str
    worst: float = 0.0  # largest relative difference seen (numerical)


def decide(a, b, n: int = 48, symbolic: bool = True) -> Decision:
    """Is ``a == b`` identically (for all real values where both are real)?"""
    a, b = sp.sympify(a), sp.sympify(b)
    diff = a - b
    if diff == 0:
        return Decision(True, "symbolic")
    syms = _free(a, b)
    pts, vals = real_points([a, b], syms, n)
    if not pts:
        raise ValueError(f"no real sample point for {a} and {b}")
    worst = mpmath.mpf(0)
    with mpmath.workdps(DPS):
        for va, vb in vals:
            scale = max(abs(va), abs(vb), mpmath.mpf(1e-30))
            worst = max(worst, abs(va - vb) / scale)
    if worst > ZERO_TOL:
        return Decision(False, f"numerical counterexample ({DPS} digits)", float(worst))
    if symbolic and sp.count_ops(diff) < 400:
        try:
            if sp.simplify(sp.expand_trig(diff)) == 0:
                return Decision(True, "symbolic")
        except Exception:  # noqa: BLE001 - simplification may fail; the numerical check stands
            pass
    return Decision(True, f"numerical ({DPS} digits, {len(pts)} random points)", float(worst))


def residual(eq) -> sp.Expr:
    return sp.sympify(eq.lhs - eq.rhs)


def match_rows(printed_rows, derived, n: int = 24):
    """Match each printed equation with a derived residual, up to the sign.

    Returns [(derived index, sign, Decision)] in printed order, or None if some
    printed row matches no derived residual.
    """
    used = set()
    result = []
    for eq in printed_rows:
        r = residual(eq)
        found = None
        for j, d in enumerate(derived):
            if j in used:
                continue
            for sign in (1, -1):
                dec = decide(r, sign * d, n=n)
                if dec.equal:
                    found = (j, sign, dec)
                    break
            if found:
                break
        if not found:
            return None
        used.add(found[0])
        result.append(found)
    return result


# --------------------------------------------------------------------------------------
# Dimensions
# --------------------------------------------------------------------------------------
_BASE = ("m", "kg", "s")


_NAMED = {(2, 1, -2): "N*m", (1, 1, -2): "N", (2, 1, 0): "kg*m^2"}


def format_dimension(dim) -> str:
    """``m^2*kg*s^-2 (N*m)`` style text for exponents of (m, kg, s)."""
    named = _NAMED.get(tuple(dim))
    parts = []
    for unit, e in zip(_BASE, dim):
        if e == 0:
            continue
        if e == 1:
            parts.append(unit)
        else:
            ee = int(e) if float(e).is_integer() else e
            parts.append(f"{unit}^{ee}")
    text = "*".join(parts) if parts else "1"
    return f"{text} ({named})" if named else text


def term_dimension(term, symbols=None) -> tuple:
    """Dimension (exponents of m, kg, s) of one product term, by scaling each base unit by 2."""
    term = sp.sympify(term)
    syms = symbols or _free(term)
    pts, vals = real_points([term], syms, n=3, seed=7)
    for pt, (v0,) in zip(pts, vals):
        if v0 == 0:
            continue
        exps = []
        for b in range(3):
            scaled = {s: pt[s] * mpmath.mpf(2) ** DIMENSIONS.get(s, (0, 0, 0))[b] for s in syms}
            (v1,) = evaluate([term], syms, [scaled])[0]
            with mpmath.workdps(DPS):
                x = mpmath.log(abs(v1 / v0), 2)
            r = round(float(x) * 2) / 2
            if abs(float(x) - r) > 1e-9:
                raise ValueError(f"term {term} does not scale as a power of the units")
            exps.append(r)
        return tuple(int(e) if float(e).is_integer() else e for e in exps)
    raise ValueError(f"term {term} vanishes at every sample point")


def term_dimensions(expr) -> list[tuple[sp.Expr, tuple]]:
    """(term, dimension) for every additive term of ``expr`` once expanded."""
    terms = sp.Add.make_args(sp.expand(expr))
    out = []
    for t in terms:
        if t == 0:
            continue
        out.append((t, term_dimension(t)))
    return out


def homogeneity(exprs) -> dict:
    """Dimensions of the terms of each residual; ``homogeneous`` if each has a single one."""
    rows = []
    ok = True
    for e in exprs:
        dims: dict = {}
        for t, d in term_dimensions(e):
            dims.setdefault(d, []).append(t)
        rows.append(dims)
        ok = ok and len(dims) <= 1
    return {"homogeneous": ok, "rows": rows}


# --------------------------------------------------------------------------------------
# Coefficients of chosen variables
# --------------------------------------------------------------------------------------
def monomials(expr, gens, angle) -> dict:
    """{monomial in ``gens``: coefficient} of ``expr``; ``angle`` may also appear bare (as a polynomial
    variable) besides inside sin/cos, and is then one of the ``gens``."""
    sn, cs = sp.Symbol("_sin"), sp.Symbol("_cos")
    e = sp.expand(expr).subs({sp.sin(angle): sn, sp.cos(angle): cs})
    poly = sp.Poly(e, *gens)
    out = {}
    for powers, coef in poly.terms():
        mono = sp.Mul(*[g**p for g, p in zip(gens, powers)])
        out[mono] = sp.sympify(coef).subs({sn: sp.sin(angle), cs: sp.cos(angle)})
    return out


def term_diff(printed_expr, derived_expr) -> dict:
    """Additive terms in common, only printed, only derived, and sign-flipped, after expansion."""
    p = list(sp.Add.make_args(sp.expand(printed_expr)))
    d = list(sp.Add.make_args(sp.expand(derived_expr)))
    common, flipped = [], []
    for t in list(p):
        if t in d:
            common.append(t)
            p.remove(t)
            d.remove(t)
        elif -t in d:
            flipped.append(t)
            p.remove(t)
            d.remove(-t)
    return {"common": common, "sign_flipped": flipped, "only_printed": p, "only_derived": d}
