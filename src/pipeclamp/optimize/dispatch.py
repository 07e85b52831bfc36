"""Which problem and which method answer a request: :func:`optimize` and :func:`minimum_time`.

* ``time`` without a jerk limit, equivalent model: over the stroke (:func:`minimum_time`), by the
  compiled planner (``method="reachability"``, the default wherever the C library is available
  and the moment is a constant) or by IPOPT (``method="ipopt"``, the cross-check; also the
  fallback, with a note, where there is no compiled library, and the method for a moment table);
* ``time`` without a jerk limit, multibody model: over the stroke by IPOPT (:mod:`.multibody`);
* ``energy`` without a jerk limit, equivalent model: over the stroke by IPOPT (:mod:`.energy`, a
  convex problem); multibody model: over the stroke too (:mod:`.multibody`);
* ``time``, hydraulic model: over the stroke by IPOPT under the drive's steady-flow bounds
  (:mod:`.hydraulic`);
* ``time`` with a jerk limit, equivalent model, constant moment: the compiled jerk-limited planner
  (``method="reachability"``, the default where the C library is available; it also takes a moving
  start, ``start_speed`` in m/s and ``start_accel`` in m/s^2, toward the end or away from it), or
  IPOPT over time (``method="ipopt"``, the cross-check, from the same moving start);
* everything else (jerk, mix, a jerk limit, the multibody model's energy): over time
  (:mod:`.timedomain`).
"""

from __future__ import annotations

from ..errors import InputError
from .limits import Limits, resolve_limits
from .move import check_intervals, check_moment, move_geometry
from .result import OptimalMove

OBJECTIVES = ("time", "energy", "jerk", "mix")
METHODS = ("auto", "reachability", "ipopt")


def _check_method(method) -> str:
    if method not in METHODS:
        raise InputError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
    return method


def optimize(hand, objective: str = "time", **options) -> OptimalMove:
    """An optimal move: ``time`` (minimum duration), ``energy`` (minimum hydraulic energy, the
    integral of F*sdot where positive, at a given ``duration``), ``jerk`` (minimum integral of
    jerk^2 at a given ``duration``), or ``mix`` with ``weights={"time": ..., "energy": ...,
    "jerk": ...}`` (each term scaled by its size on the minimum-time move, so that weights of one
    order compare like with like; a time weight frees the duration). ``jerk_max`` (m/s^3) limits
    the jerk of any objective; ``method``: ``auto``, ``reachability`` or ``ipopt`` (the minimum
    time of the equivalent model without a jerk limit; see :func:`minimum_time`). ``pipe`` (a
    catalogue name or an outside diameter in m): the move ends where the claws touch that pipe (its
    contact stroke, :func:`pipeclamp.contact.contact`), and ``contact`` reports the arm's speed there.
    ``model``: ``equivalent`` (default), ``multibody`` (with ``friction``), or ``hydraulic`` (the
    minimum time only: the drive's valve and chamber pressures bound the force, ``pressure_max`` in
    Pa, see :func:`.hydraulic.hydraulic_minimum_time`)."""
    if objective not in OBJECTIVES:
        raise InputError(f"objective: must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    tilt = _heel(hand, options)
    move = _optimize(hand, objective, options)
    if not tilt:
        return move
    return OptimalMove(**{**move.__dict__, "notes": tuple(move.notes) + (HEEL_NOTE.format(tilt=tilt),)})


#: The note of a move planned on a heeled deck (its JSON and text carry no other trace of the heel).
HEEL_NOTE = "deck heel {tilt:g} deg: the links' weight in the model (docs/gravity.md)"


def _optimize(hand, objective: str, options: dict) -> OptimalMove:
    """:func:`optimize` once the heel is in ``options`` (:func:`_heel`)."""
    pipe = options.pop("pipe", None)
    if pipe is not None:
        return _to_contact(hand, objective, pipe, options)
    method = _check_method(options.pop("method", "auto"))
    model = options.get("model", "equivalent")
    if model == "hydraulic":
        return _hydraulic(hand, objective, method, options)
    if options.get("pressure_max") is not None:
        raise InputError("pressure_max: only with the hydraulic model (model='hydraulic')")
    options.pop("pressure_max", None)
    if objective == "time" and options.get("jerk_max") is None:
        if model == "equivalent":
            for k in ("jerk_max", "duration", "model", "friction"):
                options.pop(k, None)
            return minimum_time(hand, method=method, **options)
        if model == "multibody":
            if method == "reachability":
                raise InputError("method: reachability plans with the equivalent model; the multibody model uses ipopt")
            from .multibody import multibody_minimum_time

            options.pop("jerk_max", None)
            options.pop("model", None)
            if options.pop("duration", None) is not None:
                raise InputError("duration: not with the time objective (the duration is what it minimizes)")
            return multibody_minimum_time(hand, **options)
    start = {k: options.pop(k) for k in ("start_speed", "start_accel") if k in options}
    if objective == "time" and model == "equivalent" and options.get("jerk_max") is not None and method != "ipopt":
        move = _jerk_reachability(hand, method, start, options)
        if move is not None:
            return move
    elif objective == "time" and model == "equivalent" and options.get("jerk_max") is not None and method == "ipopt":
        # IPOPT's jerk-limited minimum time from the same moving start (the planner's cross-check)
        options.update({k: _start_value(k, v) for k, v in start.items()})
    elif any(v not in (None, 0, 0.0) for v in start.values()):
        raise InputError(f"{sorted(start)[0]}: a moving start only with the jerk-limited minimum time of the "
                         "equivalent model (objective time, jerk_max)")
    if method == "reachability":
        raise InputError("method: reachability is the minimum-time move of the equivalent model (with or without a "
                         "jerk limit)")
    from .timedomain import prepare, time_domain

    if objective == "energy" and model == "multibody" and options.get("jerk_max") is None:
        from .multibody import multibody_move

        options.pop("model", None)
        options.pop("jerk_max", None)
        return multibody_move(hand, "energy", **options)
    if objective == "energy" and model == "equivalent" and options.get("jerk_max") is None:
        from .energy import least_energy

        a = prepare(hand, objective, **options)
        if isinstance(a, OptimalMove):
            return a
        return least_energy(hand, a["s_from"], a["s_to"], a["sigma"], a["limits"], a["moment"], a["N"],
                            a["duration"], a["end_arm_speed"], a["base"])
    return time_domain(hand, objective, **options)


def _heel(hand, options) -> float:
    """``tilt_deg`` (the deck's heel, deg): the equivalent and the hydraulic model take the links'
    weight as a moment table on phi1 added to the moment (:func:`pipeclamp.gravity.heel_moment_table`);
    the multibody model in every link's Newton-Euler equations (``tilt_deg`` passed on)."""
    from ..gravity import check_tilt, heel_moment_table

    tilt = check_tilt(options.pop("tilt_deg", 0.0))
    if tilt == 0.0:
        return tilt
    if options.get("model", "equivalent") == "multibody":
        options["tilt_deg"] = tilt
        return tilt
    if options.get("method", "auto") == "reachability":
        raise InputError("tilt_deg: the compiled planner takes a constant moment; a heel is a moment table (method "
                         "ipopt or auto)")
    options["moment"] = heel_moment_table(hand, tilt, check_moment(options.get("moment", 0.0)))
    return tilt


def _start_value(name, value) -> float:
    import math
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        unit = "m/s" if name == "start_speed" else "m/s^2"
        raise InputError(f"{name}: must be a finite number in {unit}, got {value!r}")
    return float(value)


def _jerk_reachability(hand, method, start, options) -> OptimalMove | None:
    """The jerk-limited minimum time by the compiled planner (:func:`.planner.reachability_jerk_move`),
    or None where it does not apply (a moment table, no compiled library: IPOPT then, with a note
    for the latter, unless ``method="reachability"`` insists)."""
    from .planner import jerk_planner, reachability_jerk_move
    from .timedomain import _check_jerk_max

    opts = dict(options)
    opts.pop("model", None)
    opts.pop("friction", None)
    if opts.pop("duration", None) is not None:
        raise InputError("duration: not with the time objective (the duration is what it minimizes)")
    if opts.pop("weights", None) is not None:
        raise InputError("weights: only with the mix objective, not 'time'")
    jerk_max = _check_jerk_max(opts.pop("jerk_max"))
    s_from, s_to, limits_in = opts.pop("s_from", None), opts.pop("s_to", None), opts.pop("limits", None)
    moment = check_moment(opts.pop("moment", 0.0))
    intervals = check_intervals(opts.pop("intervals", 100))
    end_arm_speed = opts.pop("end_arm_speed", None)
    limits = resolve_limits(hand, limits_in, opts)
    v0 = _start_value("start_speed", start.get("start_speed", 0.0))
    a0 = _start_value("start_accel", start.get("start_accel", 0.0))
    if isinstance(moment, tuple):
        if method == "reachability":
            raise InputError("method: reachability takes a constant moment, not a table (use ipopt)")
        if v0 or a0:
            raise InputError("start_speed: a moving start only with a constant moment (the compiled planner)")
        return None
    if intervals < 7:
        raise InputError(f"intervals: the jerk-limited planner needs at least 7 (one per phase), got {intervals}")
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    plan, reason = jerk_planner(hand)
    if plan is None:
        if method == "reachability" or v0 or a0:
            raise InputError(f"method: reachability: {reason}")
        return None
    return reachability_jerk_move(plan, hand, s_from, s_to, sigma, limits, moment, intervals, end_arm_speed,
                                  jerk_max, v0, a0)


#: What the hydraulic model takes besides the move's ends, moment, intervals and end arm speed.
_HYDRAULIC_LIMITS = ("pressure_max", "speed_max", "speed_min", "accel_max")


def _hydraulic(hand, objective, method, options) -> OptimalMove:
    """The minimum time under the drive's valve and pressure bounds (:mod:`.hydraulic`)."""
    from .hydraulic import hydraulic_minimum_time

    if objective != "time":
        raise InputError(f"objective: the hydraulic model minimizes time, got {objective!r}")
    if method == "reachability":
        raise InputError("method: reachability plans with the equivalent model; the hydraulic model uses ipopt")
    options = {k: v for k, v in options.items() if k != "model"}
    for name, why in (("force_max", "the valve and the chamber pressures bound the force (give pressure_max)"),
                      ("force_min", "the valve and the chamber pressures bound the force (give pressure_max)"),
                      ("jerk_max", "the spool's rate bounds how fast the force changes"),
                      ("duration", "the duration is what it minimizes"), ("limits", "give the limits by name"),
                      ("friction", "the drive's seal friction is part of the model")):
        if options.pop(name, None) is not None:
            raise InputError(f"{name}: not with the hydraulic model: {why}")
    unknown = set(options) - {"s_from", "s_to", "moment", "intervals", "end_arm_speed", *_HYDRAULIC_LIMITS}
    # (a heel is in the moment: a table on phi1, _heel)
    if unknown:
        raise InputError(f"{sorted(unknown)[0]}: not an option of the hydraulic model's minimum time")
    return hydraulic_minimum_time(hand, **options)


def _to_contact(hand, objective, pipe, options) -> OptimalMove:
    """The move from ``s_from`` (default the stroke start) to where the claws touch ``pipe``."""
    import numpy as np

    from ..contact.solve import contact as solve_contact

    if options.get("s_to") is not None:
        raise InputError("to: not with a pipe (the move ends where the claws touch it)")
    ct = solve_contact(hand, pipe)
    move = optimize(hand, objective, **{**options, "s_to": ct.s_contact})
    info = {"pipe": ct.pipe.name, "pipe_od": ct.pipe.od, "s_contact": ct.s_contact,
            "arm_speed_at_contact_rad_s": None, "piston_speed_at_contact_m_s": None}
    if move.sdot.size:
        v = float(move.sdot[-1])
        v = 0.0 if abs(v) <= 1e-12 * max(1.0, float(np.max(np.abs(move.sdot)))) else v  # at rest, to rounding
        info.update(piston_speed_at_contact_m_s=v,
                    arm_speed_at_contact_rad_s=abs(v * float(hand.state(ct.s_contact).dphi1_ds)))
    return OptimalMove(**{**move.__dict__, "contact": info})


def minimum_time(hand, s_from=None, s_to=None, limits: Limits | None = None, moment=0.0,
                 intervals: int = 100, end_arm_speed: float | None = None, method: str = "auto",
                 **limit_overrides) -> OptimalMove:
    """The minimum-time rest-to-rest move of the equivalent model, posed over the stroke.

    ``s_from``, ``s_to``: m (default: the stroke's start and end); ``limits``: a :class:`Limits`
    (default: from the design's hydraulics and the hand's pump flow), and any of its fields given
    by name (``force_max=...``) override it; ``moment``: N*m per arm, or a table (phi1 in rad,
    moment in N*m); ``intervals``: the number of intervals over the stroke; ``end_arm_speed``
    (rad/s): a bound on the arm's angular speed at the end of the move (a gentle contact with the
    pipe) instead of arriving at rest. ``method``: ``reachability`` (the compiled planner),
    ``ipopt``, or ``auto`` (the planner where it applies and is available).
    """
    method = _check_method(method)
    limits = resolve_limits(hand, limits, limit_overrides)
    intervals = check_intervals(intervals)
    moment = check_moment(moment)
    s_from, s_to, sigma = move_geometry(hand, s_from, s_to)
    notes = []
    if method != "ipopt":
        if isinstance(moment, tuple):
            if method == "reachability":
                raise InputError("method: reachability takes a constant moment, not a table (use ipopt)")
        else:
            from .planner import planner, reachability_move

            plan, reason = planner(hand)
            if plan is not None:
                return reachability_move(plan, hand, s_from, s_to, sigma, limits, moment, intervals, end_arm_speed)
            notes.append(f"{reason}: solved by IPOPT instead of the compiled planner")
    from .stroke import minimum_time_ipopt

    return minimum_time_ipopt(hand, s_from, s_to, sigma, limits, moment, intervals, end_arm_speed, notes)
