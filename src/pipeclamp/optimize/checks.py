"""Checking a solution: every limit on a finer grid, and which limit binds in each phase.

:func:`with_violations` re-evaluates a move by the simulator at ten instants per interval and,, for the multibody model with friction, every instant at which a joint's relative
speed passes one of 40 speeds between 0 and twice the stiction velocity (the friction law changes
fastest there: the coefficient rises to its static value at the stiction velocity and falls to the
dynamic one by 1.5 times it, in a speed range a uniform grid steps over, :func:`stiction_samples`),
and records the largest relative violation of each limit there; a result violating one by more than
:data:`VIOLATION_TOLERANCE` is not ``optimal``.

:func:`phases` splits a move into its phases (accelerate, cruise, decelerate) and names the limit
active in each (force_max, force_min, speed_max, speed_min, accel_max, jerk_max, or none); where an
acceleration phase has none, the acceleration is set by the grid, not by the model, and the force
depends on the number of intervals (:data:`UNBOUNDED_NOTE`).
"""

from __future__ import annotations

import numpy as np

from .result import OptimalMove

#: A result violating a limit by more than this (relative) is not optimal.
VIOLATION_TOLERANCE = 5e-3
#: A limit is active where the solution is within this (relative) of it.
ACTIVE_TOLERANCE = 2e-3
#: The note of a move whose acceleration no limit bounds.
UNBOUNDED_NOTE = ("acceleration unbounded by the model: the force profile depends on the grid; "
                  "set --accel-max or --jerk-max")
#: The limits that can bound a cruise, and those that can bound an acceleration or deceleration
#: (``valve``: the valve's full opening, ``pressure_max``: the chamber pressure limit,
#: ``spool_rate``: the spool's speed, all of the hydraulic model, :mod:`.hydraulic`).
SPEED_LIMITS = ("speed_max", "speed_min", "valve")
CHANGE_LIMITS = ("force_max", "force_min", "accel_max", "jerk_max", "valve", "pressure_max", "spool_rate")
#: Multiples of the stiction velocity at which the multibody check samples each joint's speed.
STICTION_SAMPLES = np.linspace(0.05, 2.0, 40)


def _joint_speed_ratios(hand, s) -> np.ndarray:
    """Relative speed of each jointed pair per unit piston speed (rad/m, 1 for the guide), at s."""
    st = hand.state(np.asarray(s, dtype=float), 1.0)
    g1, g2 = np.abs(st.dphi1), np.abs(st.dphi2)
    # pivot, arm-coupler (either sense of the angles), coupler-rod, rod guide
    return np.stack([g1, np.abs(st.dphi1 - st.dphi2), np.abs(st.dphi1 + st.dphi2), g2, np.ones_like(g1)])


def _crossings(v0, a, j, h, target):
    """Fractions tau in (0, 1) of an interval at which |v0 + a*(tau*h) + j*(tau*h)^2/2| = target."""
    out = []
    for sgn in (1.0, -1.0):
        # j/2 t^2 + a t + (v0 - sgn*target) = 0
        A, B, C = 0.5 * j, a, v0 - sgn * target
        if abs(A) * h * h <= 1e-14 * (abs(B) * h + abs(C) + 1e-300):
            roots = [-C / B] if B != 0 else []
        else:
            disc = B * B - 4 * A * C
            if disc < 0:
                continue
            r = np.sqrt(disc)
            roots = [(-B - r) / (2 * A), (-B + r) / (2 * A)]
        out += [t / h for t in roots if 0 < t < h]
    return out


def stiction_samples(move: OptimalMove):
    """(t, s, sdot, sddot) at the instants where a joint's relative speed passes one of
    :data:`STICTION_SAMPLES` times the stiction velocity (multibody model with friction), or None."""
    hand = move._hand_obj
    if move.model != "multibody" or not move.friction or hand.friction is None or len(move.t) < 2:
        return None
    vs = hand.friction.stiction_velocity
    ratios = _joint_speed_ratios(hand, move.s)
    jerk = move.jerk if move.jerk is not None else np.zeros(len(move.t) - 1)
    taus = []
    for k in range(len(move.t) - 1):
        h = move.t[k + 1] - move.t[k]
        if not h > 0:
            continue
        r = np.maximum(ratios[:, k], ratios[:, k + 1])
        for rj in r:
            for target in STICTION_SAMPLES * vs / max(rj, 1e-300):
                taus += [(k, tau) for tau in _crossings(move.sdot[k], move.sddot[k], jerk[k], h, target)]
    if not taus:
        return None
    k = np.array([x[0] for x in taus])
    h = (move.t[k + 1] - move.t[k]) * np.array([x[1] for x in taus])
    j = jerk[k]
    return (move.t[k] + h, move.s[k] + move.sdot[k] * h + 0.5 * move.sddot[k] * h**2 + j * h**3 / 6,
            move.sdot[k] + move.sddot[k] * h + 0.5 * j * h**2, move.sddot[k] + j * h)


def violations(move: OptimalMove, cols: dict) -> dict:
    """The largest relative violation of each limit in the simulated columns ``cols``."""
    lim = move.limits
    v = {
        "force_max": max(0.0, float(np.max(cols["force"]) - lim.force_max) / abs(lim.force_max)),
        "force_min": max(0.0, float(lim.force_min - np.min(cols["force"])) / abs(lim.force_min)),
        "speed_max": max(0.0, float(np.max(cols["sdot"]) - lim.speed_max) / abs(lim.speed_max)),
        "speed_min": max(0.0, float(lim.speed_min - np.min(cols["sdot"])) / abs(lim.speed_min)),
    }
    if lim.accel_max is not None:
        v["accel_max"] = max(0.0, float(np.max(np.abs(cols["sddot"])) - lim.accel_max) / lim.accel_max)
    if move.jerk_max is not None and move.jerk is not None and len(move.jerk):
        v["jerk_max"] = max(0.0, float(np.max(np.abs(move.jerk)) - move.jerk_max) / move.jerk_max)
    return v


def all_violations(move: OptimalMove, refine: int = 10, cols: dict | None = None) -> dict:
    """The largest relative violation of each limit: at ``refine`` samples per interval (``cols``:
    their simulated columns, if at hand), at every interval's end with its own acceleration (it may
    jump at a node), and at the stiction samples (:func:`stiction_samples`)."""
    if cols is None:
        cols = move.simulate(refine).columns()
    v = violations(move, cols)
    extra = [tuple(x[:, -1] for x in move.sample_intervals(1))] if len(move.t) > 1 else []
    st = stiction_samples(move)
    if st is not None:
        extra.append(st)
    for smp in extra:
        more = violations(move, move.simulate_samples(*smp).columns())
        v = {k: max(v[k], more[k]) for k in v}
    return v


def with_violations(move: OptimalMove, refine: int = 10) -> OptimalMove:
    """``move`` with its violations (:func:`all_violations`), its phases and notes; not ``optimal``
    if a limit is violated by more than :data:`VIOLATION_TOLERANCE`."""
    cols = move.simulate(refine).columns()
    v = all_violations(move, refine, cols)
    status, message = move.status, move.message
    worst = max(v, key=v.get)
    if status == "optimal" and v[worst] > VIOLATION_TOLERANCE:
        status = "failed"
        message = f"the solution violates {worst} by {100 * v[worst]:.2f} % on the fine grid"
    ph = phases(move, cols, refine)
    notes = list(move.notes)
    if _unbounded(move, ph) and UNBOUNDED_NOTE not in notes:
        notes.append(UNBOUNDED_NOTE)
    return OptimalMove(**{**move.__dict__, "violation": v, "status": status, "message": message,
                          "phases": tuple(ph), "notes": tuple(notes)})


def _unbounded(move: OptimalMove, ph) -> bool:
    """An acceleration phase that no limit bounds, on an objective that does not bound it either:
    the minimum time (it would accelerate harder if anything but the grid let it), or the least
    energy where the phase is impulsive (at most three intervals)."""
    if move.jerk_max is not None or move.objective not in ("time", "energy"):
        return False
    for p in ph:
        if p["phase"] == "cruise" or p["limit"] != "none":
            continue
        if move.objective == "time" or p["intervals"] <= 3:
            return True
    return False


def phases(move: OptimalMove, cols: dict | None = None, refine: int = 10, active=None) -> list[dict]:
    """The phases of ``move`` (accelerate, cruise, decelerate: runs of intervals with one sign of the
    acceleration along the move), each with its start and end (s), its number of intervals, and the
    limit that binds it: for a cruise a speed limit, for a change of speed a force, acceleration or
    jerk limit, the one active longest; ``none`` where no such limit is active (the objective, or the
    grid, sets the motion). ``active``: the limits active in each interval, where the caller knows them
    (the hydraulic model's), instead of those found from ``cols``."""
    n = len(move.t) - 1
    if n < 1:
        return []
    sigma = 1.0 if move.s[-1] >= move.s[0] else -1.0
    h = np.diff(move.t)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = sigma * np.where(h > 0, np.diff(move.sdot) / h, 0.0)
    umax = float(np.max(np.abs(u))) if len(u) else 0.0
    kind = np.where(u > 1e-2 * umax, "accelerate", np.where(u < -1e-2 * umax, "decelerate", "cruise"))
    # a change of speed by less than 1 % of the largest speed is part of a neighbour (a ripple where
    # the speed limit is reached), and so is a "cruise" of at most two intervals (the start of a
    # jerk-limited ramp)
    vmax = float(np.max(np.abs(move.sdot))) or 1.0
    for _ in range(n):
        runs = _runs(kind)
        if len(runs) < 2:
            break
        small = [(move.t[e + 1] - move.t[b], b, e) for b, e in runs
                 if abs(move.sdot[e + 1] - move.sdot[b]) < 1e-2 * vmax and (kind[b] != "cruise" or e - b < 2)]
        if not small:
            break
        _, b, e = min(small)
        i = runs.index((b, e))
        neighbours = [runs[j] for j in (i - 1, i + 1) if 0 <= j < len(runs)]
        nb, ne = max(neighbours, key=lambda r: move.t[r[1] + 1] - move.t[r[0]])
        kind[b: e + 1] = kind[nb]
    if active is None:
        active = _active_limits(move, cols, refine)
    out = []
    k = 0
    while k < n:
        e = k
        while e + 1 < n and kind[e + 1] == kind[k]:
            e += 1
        weight: dict = {}
        # a speed limit bounds a cruise; the force, acceleration and jerk limits bound the changes of speed
        allowed = SPEED_LIMITS if kind[k] == "cruise" else CHANGE_LIMITS
        for i in range(k, e + 1):
            for name in active[i]:
                if name in allowed:
                    weight[name] = weight.get(name, 0.0) + h[i]
        limit = max(weight, key=weight.get) if weight else "none"
        out.append({"phase": str(kind[k]), "start": float(move.t[k]), "end": float(move.t[e + 1]), "limit": limit,
                    "intervals": e + 1 - k})
        k = e + 1
    return out


def _runs(kind) -> list[tuple[int, int]]:
    """(first, last) interval of every run of equal kinds."""
    out, k = [], 0
    while k < len(kind):
        e = k
        while e + 1 < len(kind) and kind[e + 1] == kind[k]:
            e += 1
        out.append((k, e))
        k = e + 1
    return out


def _active_limits(move: OptimalMove, cols: dict | None, refine: int) -> list[list[str]]:
    """For each interval, the limits the solution touches in it (within ACTIVE_TOLERANCE), from the
    simulated columns ``cols`` of ``move.simulate(refine)``."""
    n = len(move.t) - 1
    lim = move.limits
    if cols is None:
        cols = move.simulate(refine).columns()
    f = cols["force"][:-1].reshape(n, refine)
    v = cols["sdot"][:-1].reshape(n, refine)
    a = cols["sddot"][:-1].reshape(n, refine)
    # the interval's right end too
    f = np.concatenate([f, cols["force"][refine::refine, None]], axis=1)
    v = np.concatenate([v, cols["sdot"][refine::refine, None]], axis=1)
    a = np.concatenate([a, cols["sddot"][refine::refine, None]], axis=1)
    tol = ACTIVE_TOLERANCE
    flags = {}
    if move.jerk_max is not None and move.jerk is not None:
        flags["jerk_max"] = np.abs(move.jerk) >= move.jerk_max * (1 - tol)
    if lim.accel_max is not None:
        flags["accel_max"] = np.max(np.abs(a), axis=1) >= lim.accel_max * (1 - tol)
    flags["force_max"] = np.max(f, axis=1) >= lim.force_max * (1 - tol)
    flags["force_min"] = np.min(f, axis=1) <= lim.force_min * (1 - tol)
    flags["speed_max"] = np.max(v, axis=1) >= lim.speed_max * (1 - tol)
    flags["speed_min"] = np.min(v, axis=1) <= lim.speed_min * (1 - tol)
    out = [[] for _ in range(n)]
    for name, flag in flags.items():
        for k in np.nonzero(flag)[0]:
            out[k].append(name)
    return out


def phase_summary(move: OptimalMove) -> str:
    """One line: each phase with its duration and binding limit."""
    return "; ".join(f"{p['phase']} {p['end'] - p['start']:.4g} s ({p['limit']})" for p in move.phases)

