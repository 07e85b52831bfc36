"""The pipe in the claws: contact, clamping force, mechanism quality, holding, the vessel's motion.

* :func:`contact`: the stroke ``s_contact`` at which a hand's claws first touch a pipe of outside
  diameter D as the hand closes (the rod extending from ``stroke[0]``), solved on the derived
  kinematics (:mod:`.solve`); :func:`reach`: the diameters a hand clamps within its stroke;
* :func:`clamp`: the static clamping force at contact from a cylinder force or a supply pressure,
  by virtual work on the contact point's Jacobian, checked by a Newton-Euler balance with the
  contact forces as extra unknowns, optionally with the multibody model's joint friction
  (:mod:`.statics`), and the grip's friction capacity (:mod:`.holding`);
* :func:`quality`: transmission angle, mechanical advantage and distance to the toggle point over
  the stroke (:mod:`.mechanism`);
* :mod:`.dynamics`: the stiff, damped unilateral contact of a forward simulation;
* :mod:`.vessel`: slip margins of the grip as the vessel rolls, pitches and heaves.

The description of a claw is :class:`~pipeclamp.contact.claw.Claw` (``[hands.NAME.claw]`` of a
design file). This module imports its parts on first use, so that loading a design stays light.
"""

from __future__ import annotations

from .claw import Claw, ContactSettings

__all__ = ["Claw", "ContactSettings", "contact", "reach", "clamp", "quality"]


def contact(hand, pipe):
    """Where ``hand``'s claws first touch ``pipe``: a :class:`~pipeclamp.contact.solve.Contact`."""
    from .solve import contact as _contact

    return _contact(hand, pipe)


def reach(hand):
    """The outside diameters ``hand`` clamps within its stroke: a :class:`~pipeclamp.contact.solve.Reach`."""
    from .solve import reach as _reach

    return _reach(hand)


def clamp(hand, pipe, pressure=None, force=None, friction=False, seated=False):
    """The static clamp of ``hand`` on ``pipe``: a :class:`~pipeclamp.contact.statics.Clamp`
    (``seated``: the pipe's centre free along the symmetry line)."""
    from .statics import clamp as _clamp

    return _clamp(hand, pipe, pressure=pressure, force=force, friction=friction, seated=seated)


def quality(hand, points: int = 201):
    """Mechanism quality over the stroke: a :class:`~pipeclamp.contact.mechanism.Quality`."""
    from .mechanism import quality as _quality

    return _quality(hand, points)
