"""The limits of a move: cylinder force, piston speed, acceleration (SI units).

The defaults come from the hydraulics: the force from the supply and return pressures on the
cylinder's bore and annulus, the speed from the hand's supply as every model reads it
(:func:`pipeclamp.supply.limits.default_speed_limits`: the pump's flow over them where the hand has
a pump, else the valve's no-load speed at full opening).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, field

from ..errors import InputError

#: The unit of each limit.
UNITS = {"force_max": "N", "force_min": "N", "speed_max": "m/s", "speed_min": "m/s", "accel_max": "m/s^2"}
#: The sign each limit must have (accel_max: > 0 or None).
_SIGNS = {"force_max": 1, "force_min": -1, "speed_max": 1, "speed_min": -1, "accel_max": 1}
#: The least magnitude of the kinematic limits: slower moves than these last beyond what a move's time
#: grid carries (a speed limit of 1e-308 m/s made every instant NaN).
_LEAST = {"speed_max": 1e-6, "speed_min": 1e-6, "accel_max": 1e-6}


@dataclass(frozen=True)
class Limits:
    """Limits of a move, SI: force_max (N, > 0, extending), force_min (N, < 0, retracting),
    speed_max (m/s, > 0), speed_min (m/s, < 0), accel_max (m/s^2, > 0, or None)."""

    force_max: float
    force_min: float
    speed_max: float
    speed_min: float
    accel_max: float | None = None
    #: what bounds the speed limits: ``pump_flow``, ``valve_opening`` (the defaults) or ``speed_limit`` (given)
    speed_limited_by: str = field(default="speed_limit", compare=False)

    def as_dict(self) -> dict:
        return {k: {"value": v, "unit": UNITS[k]} for k, v in asdict(self).items() if k in UNITS}


def default_limits(hand, design_hydraulics) -> Limits:
    """Force limits from the supply's pressure, the return pressure and the cylinder's areas; speed
    limits from the hand's supply (the pump's flow, or the valve's full opening)."""
    from ..supply import hand_supply
    from ..supply.limits import default_speed_limits

    ps, pr = hand_supply(hand).pressure, design_hydraulics.return_pressure
    cyl = hand.cylinder
    fmax = ps * cyl.bore_area - pr * cyl.annulus_area
    fmin = -(ps * cyl.annulus_area - pr * cyl.bore_area)
    vmax, vmin, by = default_speed_limits(hand)
    return Limits(fmax, fmin, vmax, vmin, speed_limited_by=by)


def limits_with(base: Limits, **overrides) -> Limits:
    """``base`` with the given fields replaced; each checked for sign and finiteness."""
    unknown = set(overrides) - set(UNITS)
    if unknown:
        raise InputError(f"unknown option '{sorted(unknown)[0]}'")
    vals = asdict(base)
    for k, v in overrides.items():
        if v is not None:
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise InputError(f"{k}: must be a number, got {v!r}")
            vals[k] = float(v)
            if k in ("speed_max", "speed_min"):
                vals["speed_limited_by"] = "speed_limit"
    for k, sign in _SIGNS.items():
        v = vals[k]
        if v is None:
            continue
        if not math.isfinite(v) or v * sign <= 0:
            rel = "> 0" if sign > 0 else "< 0"
            raise InputError(f"{k}: must be a finite number {rel} {UNITS[k]}, got {v:g}")
        if k in _LEAST and abs(v) < _LEAST[k]:
            raise InputError(f"{k}: its magnitude must be at least {_LEAST[k]:g} {UNITS[k]}, got {v:g}")
    return Limits(**vals)


def resolve_limits(hand, limits: Limits | None, overrides: dict) -> Limits:
    """The move's limits: ``limits`` (a :class:`Limits`, a dict of limit names (force_max, force_min,
    speed_max, speed_min, accel_max) to numbers over the defaults, or None: the hand's hydraulics)
    with ``overrides`` by name."""
    if isinstance(limits, dict):
        unknown = sorted(str(k) for k in set(limits) - set(UNITS))
        if unknown:
            raise InputError(f"limits: unknown limit {unknown[0]!r} (limits: {', '.join(UNITS)})")
        both = sorted(set(limits) & {k for k, v in overrides.items() if v is not None})
        if both:
            raise InputError(f"limits: {both[0]} is given twice (in limits and as an option)")
        overrides = {**limits, **{k: v for k, v in overrides.items() if v is not None}}
        limits = None
    elif limits is not None and not isinstance(limits, Limits):
        raise InputError(f"limits: expected a Limits or a dict of limit names to numbers, got {type(limits).__name__}")
    if limits is None:
        if hand.hydraulics is None:
            raise InputError(f"hand '{hand.name}': no hydraulics for the default limits; give limits")
        limits = default_limits(hand, hand.hydraulics)
    return limits_with(limits, **overrides)
