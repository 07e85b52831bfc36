"""The clamping sequence: the three hands' minimum-time moves one after the other (or overlapping)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.schema import PAPER_ORDER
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
    #: each shared supply's flow over the cycle (:func:`shared_supply_demand`)
    supplies: tuple = ()

    def as_dict(self) -> dict:
        return {
            "status": self.status,
            "message": self.message,
            "overlap": self.overlap,
            "cycle_time": self.cycle_time if math.isfinite(self.cycle_time) else None,
            "hands": [{**m.as_dict(), "start": st} for m, st in zip(self.moves, self.starts)],
            "supplies": list(self.supplies),
        }


def _flow(move, t):
    """The oil flow (m^3/s) the move draws from its supply at the times ``t`` of the move (0 outside it):
    the inflow chamber's area times the speed."""
    import numpy as np

    h = move._hand_obj
    v = np.interp(t, move.t, move.sdot, left=0.0, right=0.0)
    return np.where(v >= 0, h.cylinder.bore_area * v, -h.cylinder.annulus_area * v)


def shared_supply_demand(design, moves, starts, points: int = 4001) -> tuple[dict, ...]:
    """For each named supply that several of the moves' hands share: its pump's largest flow (m^3/s), the
    largest flow the overlapping moves draw together, when, and whether the pump gives it (where it does
    not, the supply's pressure falls below the compensator's setting and the later hand is slowed)."""
    import numpy as np

    from ..supply import hand_supply

    out = []
    names = {}
    for m in moves:
        sup = design.hand(m.hand).supply
        if sup is not None:
            names.setdefault(sup, []).append(m)
    for name, ms in names.items():
        if len(ms) < 2:
            continue
        q_max = hand_supply(design.hand(ms[0].hand)).max_flow
        t0 = min(starts[moves.index(m)] for m in ms)
        t1 = max(starts[moves.index(m)] + m.duration for m in ms)
        t = np.linspace(t0, t1, points)
        total = sum(_flow(m, t - starts[moves.index(m)]) for m in ms)
        k = int(np.argmax(total))
        out.append({"supply": name, "hands": [m.hand for m in ms], "max_flow_m3_per_s": q_max,
                    "peak_demand_m3_per_s": float(total[k]), "peak_time_s": float(t[k]),
                    "within": bool(q_max is None or total[k] <= q_max * (1 + 1e-6))})
    return tuple(out)


def sequence(design, overlap: float = 0.0, order=PAPER_ORDER, **options) -> SequenceResult:
    """The clamping sequence in the paper's order: each hand closes (extends over its stroke) in its
    minimum time, starting when the one before has finished, or ``overlap`` s (>= 0) before.

    Each hand has its own cylinder; on its own supply (the default) their limits do not couple: the
    cycle is shortest when every hand makes its own minimum-time move, and the sequence composes them.
    Hands that share a named supply (``supply = "NAME"``) draw on one pump: where their moves overlap
    the flows add up (``supplies`` in the result, :func:`shared_supply_demand`), and where that is
    more than the pump gives the message says so (the supply's pressure falls and the later hand is
    slowed: the moves as planned do not fit; a smaller overlap does).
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
    supplies = shared_supply_demand(design, moves, starts)
    message = "solved"
    short = [d for d in supplies if not d["within"]]
    if short:
        d = short[0]
        message = (f"solved; the shared supply '{d['supply']}' gives {d['max_flow_m3_per_s']:.6g} m^3/s, the overlapping "
                   f"moves of {' and '.join(d['hands'])} ask {d['peak_demand_m3_per_s']:.6g} m^3/s at t = "
                   f"{d['peak_time_s']:.4g} s: its pressure falls there and the later hand is slowed (a smaller overlap "
                   "fits)")
    return SequenceResult(tuple(moves), tuple(starts), float(overlap), cycle, "optimal", message, supplies)
