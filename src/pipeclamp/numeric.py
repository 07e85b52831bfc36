"""Coercion of the numbers a caller passes to the Python API: real numbers only, one-line refusals.

``numpy.asarray(x, dtype=float)`` takes far more than numbers: a complex array loses its imaginary
part (with a warning), ``datetime64`` values become counts of their unit, booleans become 0 and 1,
text such as ``"1.5"`` is parsed. Every public entry point that takes numbers or arrays of numbers
goes through :func:`real_array` (or :func:`real_number`), which takes integers and real floating
point values (Python's, numpy's, and objects of ``numbers.Real``) and refuses the rest with
:class:`~pipeclamp.errors.InputError` naming the argument and its unit.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import InputError, shown

#: The largest cylinder force, N, any entry point takes (forward runs, statics): 1e308 N overflowed a
#: forward run's rates to a run that never moved, and no hand's cylinder comes within a thousandth of it.
MAX_FORCE = 1e9

#: numpy kinds taken as numbers: signed and unsigned integers, real floating point.
_REAL_KINDS = "iuf"
#: What the other kinds are, for the message.
_KIND_NAMES = {"b": "a boolean", "c": "a complex number", "M": "a date/time (datetime64)",
               "m": "a time difference (timedelta64)", "U": "text", "S": "bytes", "V": "a structured value"}


def _what(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "a boolean"
    if isinstance(x, (complex, np.complexfloating)):
        return "a complex number"
    if isinstance(x, (str, bytes)):
        return "text"
    return type(x).__name__


def _element(v, name: str, unit: str) -> float:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        raise InputError(f"{name}: expected a real number in {unit}, got {_what(v)} ({shown(v)})")
    try:
        return float(v)
    except (OverflowError, ValueError, TypeError):
        raise InputError(f"{name}: expected a number in {unit} within the range of a double, got {shown(v)}") from None


def real_array(x, name: str, unit: str, finite: bool = True) -> np.ndarray:
    """``x`` (a number, a sequence or an array of numbers) as a float array; InputError for booleans,
    complex numbers, dates and times, text, objects that are not real numbers, ragged sequences, and
    (``finite``) values that are not finite (the message gives where)."""
    if isinstance(x, (str, bytes)):
        raise InputError(f"{name}: expected a number in {unit}, got text ({shown(x)})")
    try:
        a = np.asarray(x)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name}: expected a number or an array of numbers in {unit}, got {shown(x)}") from None
    kind = a.dtype.kind
    if kind in _REAL_KINDS:
        out = a.astype(float)
    elif kind == "O":
        flat = [_element(v, name, unit) for v in a.reshape(-1)]
        out = np.array(flat, dtype=float).reshape(a.shape)
    else:
        raise InputError(f"{name}: expected a real number in {unit}, got {_KIND_NAMES.get(kind, a.dtype.name)}"
                         + ("" if a.ndim == 0 else f" (an array of dtype {a.dtype.name})"))
    if finite:
        bad = ~np.isfinite(out)
        if np.any(bad):
            where = ""
            if out.ndim:
                i = tuple(int(k) for k in np.unravel_index(int(np.argmax(bad)), out.shape))
                where = f" at index {i[0] if len(i) == 1 else i} ({int(np.count_nonzero(bad))} of {out.size} values)"
            raise InputError(f"{name}: must be a finite number in {unit}, got {out[bad].flat[0]}{where}")
    return out


def real_number(x, name: str, unit: str, low: float | None = None, high: float | None = None,
                low_open: bool = False) -> float:
    """One finite real number (InputError as :func:`real_array`), within [low, high] where given
    (``low_open``: > low)."""
    a = real_array(x, name, unit)
    if a.ndim != 0:
        raise InputError(f"{name}: expected one number in {unit}, got an array of shape {a.shape}")
    v = float(a)
    below = low is not None and (v <= low if low_open else v < low)
    if below or (high is not None and v > high):
        lo = "" if low is None else f"{'>' if low_open else '>='} {low:g}"
        hi = "" if high is None else f"<= {high:g}"
        rng = " and ".join(p for p in (lo, hi) if p)
        raise InputError(f"{name}: must be {rng} {unit}, got {v!r}".replace("  ", " "))
    return v


def is_real_scalar(x) -> bool:
    """True for an int or a finite real float (not a bool)."""
    return not isinstance(x, (bool, np.bool_)) and isinstance(x, numbers.Real) and math.isfinite(float(x))
