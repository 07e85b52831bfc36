"""Hands in step: several hands' minimum-time moves made to end at one instant, or at given offsets
from it, each time-scaled to the slowest within its own limits (``pipeclamp_plan_synchronized`` in C
does the same to planned arrays).

Time scaling a move by lambda >= 1 (t -> lambda*t) divides its speed by lambda, its acceleration by
lambda^2 and its jerk by lambda^3; the equivalent model's force F = m*sddot + c*sdot^2 + d (paper
Eq. 9-11) becomes d + (F - d)/lambda^2, between the force that holds the rod at rest and the
move's own: every limit the move met, it meets scaled.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .move import coefficients
from .result import OptimalMove

#: A move starts at rest (and may be time-scaled) where its start speed is at most this fraction of
#: its largest speed (a jerk-limited move's start acceleration, of its largest acceleration, too):
#: the optimizers meet the start at rest to their tolerance (IPOPT's ``b[0] = 0`` to about 1e-30
#: m/s), not always bit for bit. The scaled move starts at exactly 0.
REST_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SynchronizedMoves:
    """Moves of several hands that end together: ``moves`` (time-scaled), each one's ``scale``
    (lambda, 1 for the slowest) and ``offset`` (s after the common ``end``, s)."""

    moves: tuple[OptimalMove, ...]
    scales: tuple[float, ...]
    offsets: tuple[float, ...]
    end: float
    status: str
    message: str

    def as_dict(self) -> dict:
        return {"status": self.status, "message": self.message,
                "end": self.end if math.isfinite(self.end) else None,
                "hands": [{**m.as_dict(), "scale": k, "offset": o}
                          for m, k, o in zip(self.moves, self.scales, self.offsets)]}


def time_scaled(move: OptimalMove, scale: float) -> OptimalMove:
    """``move`` slowed by ``scale`` (lambda >= 1): the same path in lambda times the time, the
    force from the model's rest force d (see the module docstring). A moving start cannot be
    slowed so (its speed would change): InputError. A start within :data:`REST_TOLERANCE` of rest
    is rest: the scaled move's first speed (and a jerk-limited move's first acceleration) is 0."""
    if scale == 1.0:
        return move
    if not scale > 1.0:
        raise InputError(f"scale: a move can only be slowed (lambda >= 1), got {scale!r}")
    sdot, sddot = np.array(move.sdot, dtype=float), np.array(move.sddot, dtype=float)
    if abs(sdot[0]) > REST_TOLERANCE * np.max(np.abs(sdot)) or (
            move.jerk is not None and abs(sddot[0]) > REST_TOLERANCE * np.max(np.abs(sddot))):
        raise InputError(f"hand '{move.hand}': a move from a moving start cannot be slowed by time scaling (its "
                         f"start speed {sdot[0]:.3g} m/s" + (f", acceleration {sddot[0]:.3g} m/s^2" if move.jerk
                                                             is not None else "")
                         + f"; rest is within {REST_TOLERANCE:g} of the move's largest)")
    sdot[0] = 0.0
    if move.jerk is not None:
        sddot[0] = 0.0
    hand = move._hand_obj
    if isinstance(move._moment, tuple):
        from .move import moment_values

        g = hand.state(np.clip(move.s, *hand.stroke)).dphi1_ds
        d = hand.claws * moment_values(hand, move._moment, move.s) * g
    else:
        _, _, d = coefficients(hand, np.clip(move.s, *hand.stroke), move._moment)
    if move.tilt_deg:  # a model that carries the links' weight itself (multibody): its rest force holds it too
        from ..gravity import generalized_force

        d = d - generalized_force(hand, np.clip(move.s, *hand.stroke), move.tilt_deg)
    l2 = scale * scale
    jerk = None if move.jerk is None else move.jerk / (l2 * scale)
    force = d + (move.force - d) / l2
    from .checks import with_violations

    return with_violations(OptimalMove(**{**move.__dict__, "t": move.t * scale, "sdot": sdot / scale,
                                          "sddot": sddot / l2, "jerk": jerk, "force": force,
                                          "duration": move.duration * scale,
                                          "objective_value": move.duration * scale,
                                          "notes": move.notes + (f"time-scaled by {scale:.6g} to end in step",)}))


def synchronized(hands, targets, offsets=None, starts=None, **options) -> SynchronizedMoves:
    """The hands' minimum-time moves to ``targets`` (m, one per hand; None: the stroke's end) from
    ``starts`` (m; None: the stroke's start), all starting at t = 0, made to end at one instant
    (``offsets`` None), or move i at ``offsets[i]`` s after the common end. The end is the least all
    can meet, max(duration_i - offset_i); every other move is time-scaled to it. ``options`` go to
    every hand's :func:`~pipeclamp.optimize.optimize` (``"time"``): limits by name, ``jerk_max``,
    ``intervals``, ``moment``, ``method``."""
    from .dispatch import optimize

    hands, targets = list(hands), list(targets)
    if not hands or len(targets) != len(hands):
        raise InputError(f"targets: one per hand ({len(hands)}), got {len(targets)}")
    offsets = [0.0] * len(hands) if offsets is None else list(offsets)
    starts = [None] * len(hands) if starts is None else list(starts)
    for label, xs in (("offsets", offsets), ("starts", starts)):
        if len(xs) != len(hands):
            raise InputError(f"{label}: one per hand ({len(hands)}), got {len(xs)}")
    for o in offsets:
        if isinstance(o, bool) or not isinstance(o, numbers.Real) or not math.isfinite(o):
            raise InputError(f"offsets: every offset must be a finite number in s, got {o!r}")
    moves = []
    for h, s0, s1 in zip(hands, starts, targets):
        m = optimize(h, "time", s_from=s0, s_to=s1, **options)
        if m.status != "optimal":
            return SynchronizedMoves(tuple(moves + [m]), (), tuple(map(float, offsets)), math.nan, m.status,
                                     f"{h.name}: {m.message}")
        moves.append(m)
    end = max(m.duration - o for m, o in zip(moves, offsets))
    scaled, scales = [], []
    for m, o in zip(moves, offsets):
        want = end + o
        if want < 0:
            raise InputError(f"offsets: hand '{m.hand}' would end {-want:g} s before it starts")
        k = want / m.duration if m.duration > 0 and want > m.duration else 1.0
        scaled.append(time_scaled(m, k))
        scales.append(k)
    return SynchronizedMoves(tuple(scaled), tuple(scales), tuple(map(float, offsets)), float(end), "optimal", "solved")
