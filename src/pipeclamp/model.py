"""Evaluation of a hand through its generated functions (no SymPy here)."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .functions import loop_functions
from .state import HandState

#: Tolerance on the stroke ends, m (rounding in a caller's arithmetic).
STROKE_TOLERANCE = 1e-12


def parameter_value(hand, name: str) -> float:
    """Value of a generated function's parameter ``name`` for ``hand``."""
    if name in hand.geometry:
        return float(hand.geometry[name])
    if name == "branch":
        return float(hand.branch)
    if name == "phi1_ref":
        return hand.start_angles[0]
    if name == "phi2_ref":
        return hand.start_angles[1]
    return float(getattr(hand, name))


def parameter_vector(hand, names) -> np.ndarray:
    return np.array([parameter_value(hand, n) for n in names], dtype=float)


def _finite(name: str, x, unit: str) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number in {unit}, got {x!r}") from None
    if not np.all(np.isfinite(a)):
        bad = a[~np.isfinite(a)].flat[0]
        raise InputError(f"{name}: must be a finite number in {unit}, got {bad}")
    return a


def check_stroke(hand, s, name: str = "s") -> np.ndarray:
    a = _finite(name, s, "m")
    s0, s1 = hand.stroke
    out = (a < s0 - STROKE_TOLERANCE) | (a > s1 + STROKE_TOLERANCE)
    if np.any(out):
        bad = float(a[out].flat[0])
        raise InputError(f"{name}: {bad:g} m is outside the stroke of hand '{hand.name}': valid range [{s0:g}, {s1:g}] m")
    return np.clip(a, s0, s1)


def evaluate_state(hand, s, sdot=0.0, sddot=0.0, moment=0.0) -> HandState:
    """Evaluate kinematics and the equivalent model; see :meth:`pipeclamp.design.Hand.state`."""
    sa = check_stroke(hand, s)
    va = _finite("sdot", sdot, "m/s")
    aa = _finite("sddot", sddot, "m/s^2")
    ma = _finite("moment", moment, "N*m")
    try:
        shape = np.broadcast_shapes(sa.shape, va.shape, aa.shape, ma.shape)
    except ValueError:
        raise InputError(
            f"s, sdot, sddot, moment: shapes {sa.shape}, {va.shape}, {aa.shape}, {ma.shape} do not broadcast"
        ) from None
    fns = loop_functions(hand.loop)
    params = parameter_vector(hand, fns.params)
    n = math.prod(shape)
    inputs = {
        k: np.broadcast_to(v, shape).reshape(1, n)
        for k, v in (("s", sa), ("sdot", va), ("sddot", aa), ("moment", ma))
    }
    if n == 0:
        res = {k: np.zeros((1, 0)) for k in fns.outputs}
    else:
        res = {k: np.asarray(v) for k, v in fns.state(params=params, **inputs).items()}
    scalar = shape == ()

    def shaped(v):
        v = np.asarray(v, dtype=float).reshape(shape)
        return float(v) if scalar else v

    values = {k: shaped(inputs[k]) for k in inputs}
    values.update({k: shaped(res[k]) for k in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper", "dphi1_ds", "d2phi1_ds2")})
    return HandState(hand=hand.name, **values)
