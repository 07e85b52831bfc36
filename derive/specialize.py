"""Specialized functions: one hand's geometry and masses baked in as constants.

For compiled code the angle outputs are the one place where the loop's algebra
leaves a transcendental function: phi = ref + atan2(sin d, cos d). A libm
atan2 costs about as much as the rest of the evaluation together, so the
specialized function writes it as ``phi = mid + t * P(t**2)`` with
``t = sin d / cos d``, ``mid`` the middle of the angle's range over the stroke
and P a polynomial fitted here (Chebyshev interpolation of atan(sqrt z)/sqrt z
at 40 digits) to the half-range that the stroke needs, with the degree chosen so
that the approximation error stays below 2**-56 relative: far below double
rounding. Inputs outside the stroke are rejected by the C wrappers before the
polynomial sees them.

No SymPy runs for a hand: its loop type's template (:func:`special_program`, derived once per loop
type with the loop's other functions, :mod:`.artifacts`) has each angle's reference and the sine
and cosine of its offset as outputs; :func:`hand_functions` bakes the hand's numbers into it and
puts in the arctangent, in CasADi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import mpmath
import numpy as np

from pipeclamp.compiled import FULL_OUTPUTS
from pipeclamp.params import parameter_keys, parameter_vector

from . import DERIVE_VERSION

#: Relative error bound of the polynomial arctangent (below half an ulp of a double).
ATAN_TOLERANCE = 2.0**-56
#: Margin added to the angle half-range over the stroke, rad.
RANGE_MARGIN = 0.02

#: Outputs of the C API's eval (the first 7) and eval_full (all), as the runtime reads them.
FULL_OUT = FULL_OUTPUTS
STATE_OUT = FULL_OUT[:7]


@dataclass(frozen=True)
class AtanPolynomial:
    """atan(t) ~ t * sum(c[k] * t**(2k)) for |t| <= t_max."""

    t_max: float
    coefficients: tuple[float, ...]
    max_rel_error: float


def atan_polynomial(t_max: float, tol: float = ATAN_TOLERANCE, max_degree: int = 30) -> AtanPolynomial:
    """Fit the polynomial arctangent on |t| <= t_max, degree as low as ``tol`` allows (kept in the
    verified cache: the fit at 32 digits costs more than the rest of a hand's specialization)."""
    import json

    from pipeclamp.cache import derive_fingerprint, key_of

    from .artifacts import cached_blob, store_blob

    key = key_of("atan", repr(float(t_max)), repr(float(tol)), max_degree, mpmath.__version__, derive_fingerprint())
    data = cached_blob("atan", "polynomial", key)
    if data is not None:
        d = json.loads(data)
        return AtanPolynomial(float(d["t_max"]), tuple(float(c) for c in d["coefficients"]), float(d["max_rel_error"]))
    poly = _fit_atan_polynomial(t_max, tol, max_degree)
    store_blob("atan", "polynomial", key, json.dumps({"t_max": poly.t_max, "coefficients": list(poly.coefficients),
                                                      "max_rel_error": poly.max_rel_error}).encode())
    return poly


def _fit_atan_polynomial(t_max: float, tol: float, max_degree: int) -> AtanPolynomial:
    with mpmath.workdps(32):
        zmax = mpmath.mpf(t_max) ** 2

        def g(z):
            if z == 0:
                return mpmath.mpf(1)
            r = mpmath.sqrt(z)
            return mpmath.atan(r) / r

        check = [mpmath.mpf(t_max) * k / 200 for k in range(1, 201)]
        # the error of degree n falls roughly like (zmax/4)**(n+1): start just below that estimate
        ratio = max(float(zmax) / 4.0, 1e-300)
        start = max(1, int(math.log(tol) / math.log(ratio)) - 2) if ratio < 1 else 1
        for n in range(start, max_degree + 1):
            # Chebyshev nodes on [0, zmax], interpolate g, convert to monomials in z
            nodes = [zmax / 2 * (1 - mpmath.cos(mpmath.pi * (j + mpmath.mpf(1) / 2) / (n + 1))) for j in range(n + 1)]
            V = mpmath.matrix([[x**k for k in range(n + 1)] for x in nodes])
            coef = mpmath.lu_solve(V, mpmath.matrix([g(x) for x in nodes]))
            c = [float(coef[k]) for k in range(n + 1)]
            worst = mpmath.mpf(0)
            for t in check:
                z = t * t
                p = mpmath.mpf(0)
                for ck in reversed(c):
                    p = p * z + mpmath.mpf(ck)
                worst = max(worst, abs(t * p - mpmath.atan(t)) / mpmath.atan(t))
            if worst <= tol:
                return AtanPolynomial(float(t_max), tuple(c), float(worst))
    raise ValueError(f"no polynomial arctangent of degree <= {max_degree} reaches {tol:g} on |t| <= {t_max:g}")


@dataclass(frozen=True)
class AngleRange:
    mid: float  # rad
    half: float  # rad, including the margin
    poly: AtanPolynomial | None  # None: atan2


_RANGES: dict = {}


def angle_ranges(hand) -> tuple[AngleRange, AngleRange]:
    """The range of phi1 and phi2 over the hand's stroke (plain numpy solution) and their arctangents
    (kept per process by the hand's digest)."""
    key = hand_digest(hand)
    if key not in _RANGES:
        _RANGES[key] = _angle_ranges(hand)
    return _RANGES[key]


def _angle_ranges(hand) -> tuple[AngleRange, AngleRange]:
    s = np.linspace(hand.stroke[0], hand.stroke[1], 2001)
    sol = hand.solve_loop(s)
    out = []
    for p in (sol.p1, sol.p2):
        lo, hi = float(np.min(p)), float(np.max(p))
        half = 0.5 * (hi - lo) + RANGE_MARGIN
        # beyond about 70 deg either side the polynomial would be long: libm's atan2 then
        poly = atan_polynomial(math.tan(half)) if half < 1.2 else None
        out.append(AngleRange(0.5 * (lo + hi), half, poly))
    return tuple(out)


def angle_value(r: AngleRange, sin_d, cos_d, ref):
    """The angle ``ref + atan(sin_d / cos_d)`` as the specialized code computes it (CasADi): the
    polynomial arctangent ``t * P(t**2)`` of ``r``, or atan2 where the range is too wide for it."""
    if r.poly is None:
        return ref + ca.atan2(sin_d, cos_d)
    t = sin_d * (1 / cos_d)
    z = t * t
    coeffs = r.poly.coefficients
    acc = ca.SX(coeffs[-1])
    for ck in reversed(coeffs[:-1]):
        acc = ck + z * acc
    return ref + t * acc


#: Outputs of a loop's specialization template besides the state's: sine and cosine of each angle's
#: offset from its reference.
ANGLE_PARTS = (("sin_d1", "cos_d1"), ("sin_d2", "cos_d2"))


def special_program(spec, claws: int):
    """The template of a loop type's specialized functions (derived once per loop type, SymPy).

    The state program, with each angle output replaced by its reference (``phi1_ref``,
    ``phi2_ref``) and the sine and cosine of the angle's offset from it as outputs of their own
    (:data:`ANGLE_PARTS`), so that a hand's arctangent can be put in afterwards without SymPy
    (:func:`specialized_functions`).
    """

    from .equivalent_model import add_equivalent_model
    from .symbolic_loop import SymbolicLoop

    def parts(prog, r, si, c, ref):
        for name, e in zip(ANGLE_PARTS[r], (si, c)):
            prog.output(name, e, "1", f"{'sine' if name.startswith('sin') else 'cosine'} of phi{r + 1} - phi{r + 1}_ref")
        return ref

    prog = SymbolicLoop(spec).kinematics_program(f"{spec.name}_special", angle=parts)
    return add_equivalent_model(prog, claws)


def _bake(template: ca.Function, params: np.ndarray, ranges, name: str, outputs) -> ca.Function:
    ins = [ca.SX.sym(n) for n in ("s", "sdot", "sddot", "moment")]
    res = dict(zip(template.name_out(), template(*ins, ca.DM(params))))
    for r, label in enumerate(("phi1", "phi2")):
        sin_d, cos_d = (res[n] for n in ANGLE_PARTS[r])
        res[label] = angle_value(ranges[r], sin_d, cos_d, res[label])
    out = ca.vertcat(*[res[o] for o in outputs])
    return ca.Function(name, ins, [out, res["closure"]], ["s", "sdot", "sddot", "moment"], ["out", "closure"])


@dataclass(frozen=True)
class HandFunctions:
    """CasADi functions of one hand, constants baked in.

    ``eval``: (s, sdot, sddot, moment) -> (out[7] = STATE_OUT, closure);
    ``full``: the same with out[10] = FULL_OUT.
    """

    hand: str
    eval: ca.Function
    full: ca.Function
    ranges: tuple
    params: tuple[str, ...]
    values: tuple[float, ...]


_CACHE: dict = {}


def hand_functions(hand, template: ca.Function, param_entries, prefix: str = "pipeclamp_kernel_") -> HandFunctions:
    """The specialized functions of ``hand`` from its loop type's template (:func:`special_program`,
    as a CasADi function with the parameter entries ``param_entries``): CasADi alone, no SymPy.
    Kept per process by the hand's digest, the template and the prefix."""
    key = (hand_digest(hand), hand.name, template.serialize(), prefix)
    if key not in _CACHE:
        ranges = angle_ranges(hand)
        keys = parameter_keys(param_entries)
        values = parameter_vector(hand, keys)
        # the angles' reference: the middle of their range (the polynomial is centred there)
        values[keys.index(("hand", "phi1_ref"))] = ranges[0].mid
        values[keys.index(("hand", "phi2_ref"))] = ranges[1].mid
        ev = _bake(template, values, ranges, f"{prefix}{hand.name}_eval", STATE_OUT)
        full = _bake(template, values, ranges, f"{prefix}{hand.name}_full", FULL_OUT)
        _CACHE[key] = HandFunctions(hand.name, ev, full, ranges, tuple(n for _, n in keys), tuple(float(v) for v in values))
    return _CACHE[key]


def hand_digest(hand) -> str:
    """The hand's digest with the versions that shape its code."""
    return f"{hand.digest}-{DERIVE_VERSION}-{ca.__version__}"
