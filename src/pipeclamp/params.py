"""The parameters of generated functions: where each one's value comes from for a hand.

A generated function takes its geometry, masses and friction data as one parameter vector; its
manifest lists each entry with its ``source``: ``geometry`` (the hand's loop parameter of that
name) or ``hand`` (one of the hand's own fields). The two namespaces never mix, so a loop
parameter may be named anything the loop grammar allows.
"""

from __future__ import annotations

import numpy as np

from .errors import GeneratedCodeError, InputError

_PIN = {"r_pivot": "pivot", "r_arm_coupler": "arm_coupler", "r_coupler_rod": "coupler_rod"}
_FRICTION = {"mu_static": "static", "mu_dynamic": "dynamic", "v_stiction": "stiction_velocity"}
_MASSES = ("J1", "m_rod", "m1", "c1", "m2", "J2")


#: Where a parameter's value may come from: the loop's geometry, the hand's own fields; the drive's
#: parameters (``drive``) come from :func:`pipeclamp.drive.parameters.drive_values`.
SOURCES = ("geometry", "hand")


def parameter_keys(entries, sources=SOURCES) -> tuple[tuple[str, str], ...]:
    """(source, name) of each parameter entry of a generated manifest (see :func:`parameter_value`)."""
    try:
        keys = tuple((str(e["source"]), str(e["name"])) for e in entries)
    except (TypeError, KeyError):
        raise GeneratedCodeError("generated parameter list without sources: regenerate (`pipeclamp derive`)") from None
    if any(src not in sources for src, _ in keys):
        raise GeneratedCodeError("generated parameter list with an unknown source: regenerate (`pipeclamp derive`)")
    return keys


def parameter_value(hand, key: tuple[str, str]) -> float:
    """Value for ``hand`` of a generated function's parameter ``key`` = (source, name).

    ``source`` ``geometry``: the loop parameter ``name`` of the design; ``hand``: one of the
    hand's own fields (masses, pin radii, friction, branch, reference angles). The two never
    mix, so a loop parameter may have any name its grammar allows.
    """
    source, name = key
    if source == "geometry":
        return float(hand.geometry[name])
    if name in _PIN:
        return float(getattr(hand.pin_radius, _PIN[name]))
    if name in _FRICTION:
        if hand.friction is None:
            raise InputError(f"hand '{hand.name}' has no friction data (it comes from the design's [friction])")
        return float(getattr(hand.friction, _FRICTION[name]))
    if name == "branch":
        return float(hand.branch)
    if name == "phi1_ref":
        return hand.start_angles[0]
    if name == "phi2_ref":
        return hand.start_angles[1]
    if name in _MASSES:
        return float(getattr(hand, name))
    if name in ("gravity_x", "gravity_y"):
        return 0.0  # a level deck; a heel sets them per claw (pipeclamp.model.evaluate_multibody)
    raise GeneratedCodeError(f"generated parameter '{name}' is not a field of a hand: regenerate (`pipeclamp derive`)")


def parameter_vector(hand, keys) -> np.ndarray:
    """The values of the parameters ``keys`` ((source, name) pairs) for ``hand``, in order."""
    return np.array([parameter_value(hand, k) for k in keys], dtype=float)
