"""The clamping task end to end: the stand as a body, the hands in their order (issue 21).

* :mod:`.stand`: the stand hanging from the elevator, a rigid body on a spherical joint, gravity;
* :mod:`.claws`: every claw face against the stand: the compliant unilateral contact, Coulomb
  friction regularized at a slip velocity, rollers rolling against their bearing's friction;
* :mod:`.model`: the stand and every hand's drive (valve and position controller, or force) as
  one system, with its energy integrals;
* :mod:`.run`: :func:`capture`, the sequence with its events, and the result.
"""

from __future__ import annotations

__all__ = ["capture"]


def capture(design, **kw):
    """A capture run: see :func:`.run.capture`."""
    from .run import capture as _capture

    return _capture(design, **kw)
