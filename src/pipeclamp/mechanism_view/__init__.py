"""The mechanism seen: a hand drawn to scale at a stroke position, and animations of its motion.

* :mod:`.pose`: the joint coordinates of both claws at piston coordinates s (the loop's solution
  through the generated position functions), the claw's features, the rod and the cylinder body;
* :mod:`.figure`: :func:`~.figure.draw_hand`, a matplotlib figure of a pose in the loop frame
  (equal aspect, m or mm) with the stroke's swept arcs and optional dimensions;
* :mod:`.animate`: :func:`~.animate.animate_frames`, frames of poses written as GIF (Pillow) or
  MP4 (ffmpeg) through matplotlib's animation writers.
"""

from __future__ import annotations

__all__ = ["pose", "draw_hand", "animate_hand"]


def pose(hand, s, pipe=None):
    """The :class:`~.pose.Pose` of ``hand`` at piston coordinate ``s`` (m)."""
    from .pose import pose as _pose

    return _pose(hand, s, pipe)


def draw_hand(hand, s=None, pipe=None, **kw):
    """(Figure, Pose): see :func:`.figure.draw_hand`."""
    from .figure import draw_hand as _draw

    return _draw(hand, s, pipe, **kw)


def animate_hand(hand, path, **kw):
    """An animation of ``hand`` over its stroke written to ``path``: see :func:`.animate.animate_stroke`."""
    from .animate import animate_stroke

    return animate_stroke(hand, path, **kw)
