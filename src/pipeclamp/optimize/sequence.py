"""The clamping sequence: the three hands' minimum-time moves one after the other (or overlapping)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from .result import OptimalMove


@dataclass(frozen=True)
class SequenceResult:
    """The clamping sequence: each hand's move, its start time (s) and the total cycle time (s)."""

    moves: tuple[OptimalMove, ...]
    starts: tuple[float, ...]
    overlap: float
    cycle_time: float
    status: str
    message: str

    def as_dict(self) -> dict:
        return {
            "status": self.status,
            "message": self.message,
            "overlap": self.overlap,
            "cycle_time": self.cycle_time if math.isfinite(self.cycle_time) else None,
            "hands": [{**m.as_dict(), "start": st} for m, st in zip(self.moves, self.starts)],
        }


def sequence(design, overlap: float = 0.0, order=("positioning", "adjusting", "master"), **options) -> SequenceResult:
    """The clamping sequence in the paper's order: each hand closes (extends over its stroke) in its
    minimum time, starting when the one before has finished, or ``overlap`` s (>= 0) before.

    Each hand has its own cylinder and pump flow, so their limits do not couple: the cycle is
    shortest when every hand makes its own minimum-time move, and the sequence composes them.
    ``options`` go to every hand's :func:`~pipeclamp.optimize.optimize` (limits by name,
    ``intervals``, ``moment``, ``method``).
    """
    from .dispatch import optimize

    if isinstance(overlap, bool) or not isinstance(overlap, (int, float)) or not math.isfinite(overlap) or overlap < 0:
        raise InputError(f"overlap: must be a finite number >= 0 s, got {overlap!r}")
    missing = [n for n in order if n not in design.hands]
    if missing:
        raise InputError(f"the sequence needs the hands {', '.join(order)}; the design lacks {', '.join(missing)}")
    moves, starts, t = [], [], 0.0
    for k, name in enumerate(order):
        m = optimize(design.hand(name), "time", **options)
        moves.append(m)
        if m.status != "optimal":
            return SequenceResult(tuple(moves), tuple(starts + [t]), float(overlap), math.nan, m.status,
                                  f"{name}: {m.message}")
        if k > 0:
            prev = moves[k - 1]
            if overlap >= min(prev.duration, m.duration):
                raise InputError(f"overlap: must be shorter than the moves it overlaps ({min(prev.duration, m.duration):.6g} s)")
            t = starts[-1] + prev.duration - overlap
        starts.append(t)
    cycle = starts[-1] + moves[-1].duration
    return SequenceResult(tuple(moves), tuple(starts), float(overlap), cycle, "optimal", "solved")
