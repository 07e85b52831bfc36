"""Which limit bounded a move's speed, named alike in every result (``speed_limited_by``).

The names (:data:`SPEED_LIMITS`):

* ``pump_flow``: the pump's largest flow over the inflow chamber's area (the supply's pressure falls
  below the compensator's setting: the valve asks for more than the pump gives);
* ``valve_opening``: the valve fully open against the load (the supply holds its pressure);
* ``valve_command``: a valve command below full opening set the speed (a run under a given command);
* ``reference``: a position controller followed its reference motion;
* ``speed_limit``: a speed limit given to the optimizer (``--speed-max``/``--speed-min``);
* ``force``: the move never cruised: force (or acceleration) limits shaped all of it, or the rod
  stalled against its load;
* ``none``: nothing limited it (the rod did not move).

The rigid optimizer's default speed limit is the pump's flow where the hand has a pump, else the
valve's no-load speed at full opening (:func:`default_speed_limits`), so that the rigid model,
``--model hydraulic`` and ``--drive valve`` are limited by the same thing.
"""

from __future__ import annotations

import math

import numpy as np

SPEED_LIMITS = ("pump_flow", "valve_opening", "valve_command", "reference", "speed_limit", "force", "none")
#: The supply counts as pump-limited where it lies this fraction of its setting below it (twice the
#: compensator's droop, :data:`pipeclamp_derive.drive.COMPENSATOR_DROOP`).
PUMP_LIMITED_DROP = 0.02
#: The valve counts as fully open beyond this opening.
FULL_OPENING = 0.999


def valve_no_load_speeds(hand) -> tuple[float, float]:
    """(extending, retracting) steady speeds (m/s, both > 0) with the valve fully open at the supply's
    pressure against the seal's Coulomb friction alone (the turbulent orifice law through both edges)."""
    from .model import hand_supply

    sup = hand_supply(hand)
    c, v = hand.cylinder, hand.valve
    A_b, A_a, K = c.bore_area, c.annulus_area, v.flow_coefficient
    p_s, p_t, f = sup.pressure, hand.hydraulics.return_pressure, c.seal_coulomb
    cube = A_b**3 + A_a**3
    ext = K * math.sqrt(max((p_s * A_b - p_t * A_a - f) / cube, 0.0))
    ret = K * math.sqrt(max((f - p_t * A_b + p_s * A_a) / cube, 0.0))
    return ext, ret


def default_speed_limits(hand) -> tuple[float, float, str]:
    """(speed_max > 0, speed_min < 0, what bounds them: ``pump_flow`` or ``valve_opening``), m/s: the
    pump's flow over the bore (extending) and the annulus (retracting), where the hand has a pump and
    it is the tighter; else the valve's no-load speeds."""
    from .model import hand_supply

    sup = hand_supply(hand)
    ext, ret = valve_no_load_speeds(hand)
    if not sup.ideal:
        q = sup.max_flow
        pe, pr = q / hand.cylinder.bore_area, q / hand.cylinder.annulus_area
        if pe <= ext and pr <= ret:
            return pe, -pr, "pump_flow"
        if pe <= ext or pr <= ret:  # one direction each
            return min(pe, ext), -min(pr, ret), "pump_flow" if pe <= ext else "valve_opening"
    return ext, -ret, "valve_opening"


def drive_run_speed_limit(run, values: dict) -> str:
    """The limit that bounded a drive run's speed (``values``: the drive's parameters by name): read
    where the rod has covered half of its travel, in the middle of the move."""
    s = run.state("s")
    travel = np.abs(s - s[0])
    reached = float(np.max(travel))
    if reached < 1e-6 * max(run.stroke[1] - run.stroke[0], 1e-9):
        return "none" if not np.any(np.abs(run.u) > 0) else "force"
    k = int(np.argmax(travel >= 0.5 * reached))
    if run.reference is not None:
        return "reference"
    if values["Q_pump"] > 0:
        p_sup = float(run.state("p_supply")[k])
        if p_sup < values["p_s"] * (1 - PUMP_LIMITED_DROP):
            return "pump_flow"
    if abs(float(run.state("spool")[k])) >= FULL_OPENING:
        return "valve_opening"
    return "valve_command"


def move_speed_limit(move) -> str:
    """The limit that bounded an optimal move's speed: the limit of its cruise (the longest, where it
    has several), from its phases; ``force`` where it never cruises at a limit."""
    best, length = None, -1.0
    for p in move.phases:
        if p.get("phase") == "cruise" and p.get("limit") not in (None, "none"):
            d = p["end"] - p["start"]
            if d > length:
                best, length = p["limit"], d
    if best is None:
        return "force" if move.phases else "none"
    if best in ("speed_max", "speed_min"):
        return getattr(move.limits, "speed_limited_by", "speed_limit")
    if best == "valve":
        return "valve_opening"
    return best
