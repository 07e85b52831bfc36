"""Evaluation of a hand through its generated functions (no SymPy here)."""

from __future__ import annotations

import ctypes
import math

import numpy as np

from .errors import InputError
from .compiled import E_NO_CLOSURE, E_RANGE, FULL_OUTPUTS, compiled_hand
from .functions import loop_functions
from .numeric import real_array
from .params import parameter_vector
from .state import HandState, MultibodyState, Reactions

#: Tolerance on the stroke ends, m (rounding in a caller's arithmetic).
STROKE_TOLERANCE = 1e-12


def _at(a: np.ndarray, bad: np.ndarray) -> str:
    """Where the first bad value of an array input is: `` at index i (k of n values)``; '' for a scalar."""
    if a.ndim == 0:
        return ""
    i = tuple(int(x) for x in np.unravel_index(int(np.argmax(bad)), a.shape))
    where = i[0] if len(i) == 1 else i
    return f" at index {where} ({int(np.count_nonzero(bad))} of {a.size} values)"


def _finite(name: str, x, unit: str) -> np.ndarray:
    return real_array(x, name, unit)


def check_stroke(hand, s, name: str = "s") -> np.ndarray:
    a = _finite(name, s, "m")
    s0, s1 = hand.stroke
    out = (a < s0 - STROKE_TOLERANCE) | (a > s1 + STROKE_TOLERANCE)
    if np.any(out):
        bad = float(a[out].flat[0])
        raise InputError(f"{name}: {bad!r} m{_at(a, out)} is outside the stroke of hand '{hand.name}': "
                         f"valid range [{s0:g}, {s1:g}] m")
    return np.clip(a, s0, s1)


_OUTPUTS = FULL_OUTPUTS
_INPUTS = (("s", "m"), ("sdot", "m/s"), ("sddot", "m/s^2"), ("moment", "N*m"))
_NUMBER = (float, int)


def _input_arrays(s, sdot, sddot, moment):
    """The four inputs as float arrays and their common shape; InputError if they do not broadcast."""
    arrays = [_as_array(x, name, unit) for x, (name, unit) in zip((s, sdot, sddot, moment), _INPUTS)]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        raise InputError(
            "s, sdot, sddot, moment: shapes " + ", ".join(str(a.shape) for a in arrays) + " do not broadcast"
        ) from None
    return arrays, shape


def check_inputs(hand, s, sdot=0.0, sddot=0.0, moment=0.0) -> None:
    """Raise InputError for an input that is not finite or an s outside the stroke (within 1e-12 m)."""
    _validated(hand, *[_as_array(x, n, u) for x, (n, u) in zip((s, sdot, sddot, moment), _INPUTS)])


def _validated(hand, s, sdot, sddot, moment):
    """The inputs as float arrays, s clipped onto the stroke; InputError naming the first bad one."""
    return (check_stroke(hand, s), _finite("sdot", sdot, "m/s"), _finite("sddot", sddot, "m/s^2"),
            _finite("moment", moment, "N*m"))


def evaluate_state(hand, s, sdot=0.0, sddot=0.0, moment=0.0) -> HandState:
    """Evaluate kinematics and the equivalent model; see :meth:`pipeclamp.design.Hand.state`.

    Runs the hand's compiled C library where one can be built (see
    :mod:`pipeclamp.compiled`), else the generated CasADi function. The C code
    checks its inputs itself; only when it refuses them does Python look closer,
    to name the bad input (or to clip an s within rounding of the stroke).
    """
    compiled = compiled_hand(hand)
    if compiled is not None and type(s) in _NUMBER and type(sdot) in _NUMBER and type(sddot) in _NUMBER \
            and type(moment) in _NUMBER:
        # the single-point path of control loops: no numpy
        try:
            rc, vals = compiled.point(s, sdot, sddot, moment)
        except (ctypes.ArgumentError, OverflowError):  # an int too large for a double
            rc, vals = E_RANGE, None
        if vals is None:
            s, sdot, sddot, moment = (float(x) for x in _validated(hand, s, sdot, sddot, moment))  # names a bad input
            rc, vals = compiled.point(s, sdot, sddot, moment)
            if vals is None:
                _refused(hand, rc, (s, sdot, sddot, moment))
        return HandState(hand.name, float(s), float(sdot), float(sddot), float(moment), *vals)

    arrays, shape = _input_arrays(s, sdot, sddot, moment)
    n = math.prod(shape)
    res = None
    if n == 0:
        arrays = list(_validated(hand, *arrays))
        res = {k: np.zeros(0) for k in _OUTPUTS}
    elif compiled is not None:
        flat = [a.reshape(-1) if a.size == 1 or a.shape == shape else np.broadcast_to(a, shape).reshape(-1)
                for a in arrays]
        flat = [np.ascontiguousarray(a) for a in flat]
        rc, at, out = compiled.arrays(flat, n)
        if out is None:
            arrays = list(_validated(hand, *arrays))  # names the bad input, or clips s
            flat[0] = np.ascontiguousarray(np.broadcast_to(arrays[0], shape).reshape(-1))
            rc, at, out = compiled.arrays(flat, n)
            if out is None:
                _refused(hand, rc, [float(a[at if a.size > 1 else 0]) for a in flat], (at, n))
        res = dict(zip(_OUTPUTS, out))
    else:
        arrays = list(_validated(hand, *arrays))
        fns = loop_functions(hand.loop)
        params = parameter_vector(hand, fns.params)
        rows = {k: np.broadcast_to(v, shape).reshape(1, n) for k, v in zip(("s", "sdot", "sddot", "moment"), arrays)}
        with np.errstate(all="ignore"):
            res = {k: np.asarray(v) for k, v in fns.state(params=params, **rows).items()}
        check_results(hand, {k: res[k] for k in _OUTPUTS}, rows)
    if shape == ():
        values = [float(a) for a in arrays] + [float(res[k].reshape(())) for k in _OUTPUTS]
        return HandState(hand.name, *values)
    values = [np.broadcast_to(a, shape) for a in arrays] + [np.asarray(res[k]).reshape(shape) for k in _OUTPUTS]
    return HandState(hand.name, *values)


def _refused(hand, rc: int, point, index: tuple[int, int] | None = None):
    """Raise the InputError for a point the C code refused although its inputs are valid."""
    s, sdot, sddot, moment = point
    at = f" (point {index[0]} of {index[1]})" if index else ""
    state = f"s = {s:.10g} m, sdot = {sdot:.6g} m/s, sddot = {sddot:.6g} m/s^2, moment = {moment:.6g} N*m{at}"
    if rc == E_RANGE:
        raise InputError(f"hand '{hand.name}': the result is not finite at {state}: the inputs are too large")
    if rc == E_NO_CLOSURE:
        raise InputError(f"hand '{hand.name}': the loop cannot close at {state}")
    raise InputError(f"hand '{hand.name}': the compiled code refuses {state} (code {rc})")


def check_results(hand, results: dict, inputs: dict) -> None:
    """InputError naming the first point where a result is not finite (an overflow from inputs too large)."""
    bad = None
    for v in results.values():
        b = ~np.isfinite(np.asarray(v, dtype=float).reshape(-1))
        bad = b if bad is None else bad | b
    if bad is not None and np.any(bad):
        i = int(np.argmax(bad))
        vals = [float(np.asarray(inputs[k]).reshape(-1)[i if np.size(inputs[k]) > 1 else 0])
                for k in ("s", "sdot", "sddot", "moment")]
        _refused(hand, E_RANGE, vals, (i, bad.size) if bad.size > 1 else None)


def _as_array(x, name: str, unit: str) -> np.ndarray:
    return real_array(x, name, unit, finite=False)


def evaluate_multibody(hand, s, sdot=0.0, sddot=0.0, moment=0.0, friction: bool = True,
                       tilt_deg: float = 0.0) -> MultibodyState:
    """The multibody model (see :meth:`pipeclamp.design.Hand.state`), through CasADi's virtual machine.

    With a heel (``tilt_deg``, :mod:`pipeclamp.gravity`) the two mirrored claws feel gravity
    differently: the model is evaluated for the first claw with gravity g and for the second with g
    mirrored about the symmetry line; the cylinder force and the friction power are the two claws'
    sum, the reactions per claw the larger of the two, the residual the larger."""
    from .functions import multibody_function

    fn, names = multibody_function(hand.loop)
    arrays, shape = _input_arrays(s, sdot, sddot, moment)
    arrays = list(_validated(hand, *arrays))
    n = math.prod(shape)
    p = parameter_vector(hand, names)
    if not friction:
        for k in ("mu_static", "mu_dynamic"):
            p[names.index(("hand", k))] = 0.0
    rows = {k: np.broadcast_to(v, shape).reshape(1, n) for k, v in zip(("s", "sdot", "sddot", "moment"), arrays)}
    gravities = [None]
    if tilt_deg:
        from .gravity import claw_gravities

        gravities = claw_gravities(hand, tilt_deg)
    runs = []
    for g in gravities:
        if g is not None:
            p = p.copy()
            p[names.index(("hand", "gravity_x"))], p[names.index(("hand", "gravity_y"))] = g
        with np.errstate(all="ignore"):
            r = {k: np.asarray(v) for k, v in fn(params=p, **rows).items()} if n else None
        if r is not None:
            check_results(hand, r, rows)
        runs.append(r)
    res = runs[0]
    if len(runs) > 1 and res is not None:  # each run is claws x its claw: the hand is their mean
        res = dict(res)
        for k in ("force_multibody", "friction_power"):
            res[k] = sum(r[k] for r in runs) / len(runs)
        for k in list(res):
            if k.startswith("reaction_") or k == "residual":
                res[k] = np.maximum.reduce([r[k] for r in runs])

    def get(k):
        if res is None:
            return np.zeros(shape)
        v = res[k].reshape(shape)
        return float(v) if shape == () else v

    ins = [float(a) if shape == () else np.broadcast_to(a, shape) for a in arrays]
    kin = [get(k) for k in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2")]
    reactions = Reactions(*(get(f"reaction_{k}") for k in Reactions._fields))
    return MultibodyState(hand.name, *ins, *kin, get("force_multibody"), get("force_paper"), get("dphi1_ds"),
                          get("d2phi1_ds2"), reactions, get("friction_power"), get("force"), get("residual"))
