"""The result of an optimal-motion problem, :class:`OptimalMove`, and what its arrays mean.

Every array is on the solution's nodes (n + 1 of them for n intervals), except ``jerk`` (one
value per interval). :data:`TIME_BASE` says, for each, which instant or interval a value
belongs to; ``as_dict`` carries it into the JSON output.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .limits import Limits
from .move import moment_values

#: Most samples of :meth:`OptimalMove.at_rate`.
MAX_SAMPLES = 2_000_000
#: Which instant (or interval) each array of a result belongs to.
TIME_BASE = {
    "t": "s, at node k (t[0] = 0, t[n] = duration)",
    "s": "m, at node k",
    "sdot": "m/s, at node k",
    "sddot": "m/s^2, at node k; where the acceleration is constant per interval (minimum time over the stroke) "
             "the value in the interval after node k (the last node: the interval before it)",
    "force": "N, at node k, with sddot[k]",
    "jerk": "m/s^3, in the interval from node k to node k + 1 (time-domain and jerk-limited solutions only)",
    "drive": "u (1), p_bore, p_annulus (Pa), pressure_force (N): at node k, with sddot[k] (the hydraulic model only)",
}


class MoveSamples(NamedTuple):
    """The move at given instants (:meth:`OptimalMove.at`): t (s), s (m), sdot (m/s), sddot (m/s^2),
    jerk (m/s^3), force (N), arrays of one length."""

    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    jerk: np.ndarray
    force: np.ndarray

    def as_dict(self, dt: float | None = None) -> dict:
        out = {k: getattr(self, k).tolist() for k in self._fields}
        return out if dt is None else {"dt_s": dt, **out}


@dataclass(frozen=True)
class OptimalMove:
    """The result of an optimal-motion problem (SI units; arrays on the solution's nodes, see
    :data:`TIME_BASE`).

    To feed a controller, ask for the move at its instants: :meth:`at` gives s, sdot, sddot, jerk
    and the model's force at any times, exactly on the move's own pieces (constant acceleration, or
    constant jerk, per interval), and :meth:`at_rate` on a uniform grid of a control period.

    ``status``: ``optimal``, ``infeasible`` or ``failed`` (with the reason in ``message``);
    ``method``: ``reachability`` (the compiled phase-plane planner) or ``ipopt``; ``violation``:
    the largest relative violation of each limit on a finer grid; ``phases``: the move's phases
    (accelerate, cruise, decelerate) with the limit that binds in each; ``notes``: one-line
    remarks (a grid-dependent force, a fallback).
    """

    hand: str
    objective: str
    status: str
    message: str
    duration: float  # s
    objective_value: float
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    force: np.ndarray
    solve_time: float  # s
    limits: Limits
    violation: dict = field(default_factory=dict)
    _hand_obj: object = field(default=None, repr=False, compare=False)
    _moment: object = 0.0
    model: str = "equivalent"
    friction: bool = True
    #: jerk in each interval (m/s^3) for time-domain solutions; None where the acceleration is
    #: constant in each interval (the over-the-stroke minimum-time solutions)
    jerk: np.ndarray | None = None
    method: str = "ipopt"
    notes: tuple = ()
    phases: tuple = ()
    jerk_max: float | None = None
    #: with a pipe: where the move meets it (pipe, pipe_od, s_contact in m, the arm's and the
    #: piston's speed there in rad/s and m/s)
    contact: dict | None = None
    #: the hydraulic model's (:mod:`.hydraulic`): the valve command ``u`` (1) and the chamber
    #: pressures ``p_bore``, ``p_annulus`` (Pa) of steady flow and the pressure force (N) at the
    #: nodes, the pressure limit (Pa), their units
    drive: dict | None = None
    #: the deck's heel, deg, where the move's model carries the links' weight itself (the multibody
    #: model: in every link's Newton-Euler equations); 0 where it is in ``_moment`` (a moment table)
    tilt_deg: float = 0.0

    @property
    def speed_limited_by(self) -> str:
        """The limit that bounded the move's speed (:mod:`pipeclamp.supply.limits`): ``pump_flow``,
        ``valve_opening``, ``speed_limit``, ``force``, ... from its cruise phase."""
        from ..supply.limits import move_speed_limit

        return move_speed_limit(self)

    def at(self, times) -> MoveSamples:
        """The move at the instants ``times`` (s, any shape of array, any order): s, sdot, sddot and
        jerk exactly from each interval's polynomial (its constant jerk, or its constant
        acceleration where the move has no jerk: the minimum time over the stroke), and the force
        (N) of the move's model at that state (:meth:`simulate_samples`). Before t = 0: the start;
        after the end: coasting at the end speed (at rest where the move ends at rest), no
        acceleration. ``pipeclamp_move_at`` in C is the same."""
        from ..numeric import real_array

        tq = real_array(times, "times", "s", finite=False)  # no complex, dates, booleans or text
        if tq.size and not np.all(np.isfinite(tq)):
            from ..errors import InputError

            raise InputError("times: every instant must be a finite number in s")
        if len(self.t) < 2:
            from ..errors import InputError

            raise InputError(f"the move is {self.status}: there is nothing to sample")
        flat = tq.ravel()
        n = len(self.t) - 1
        k = np.clip(np.searchsorted(self.t, flat, side="right") - 1, 0, n - 1)
        h = np.clip(flat - self.t[k], 0.0, None)
        j = np.zeros(n) if self.jerk is None else np.asarray(self.jerk, dtype=float)
        jk, a0 = j[k], self.sddot[k]
        s = self.s[k] + h * (self.sdot[k] + h * (0.5 * a0 + h * jk / 6.0))
        v = self.sdot[k] + h * (a0 + 0.5 * h * jk)
        a = a0 + h * jk
        before, after = flat <= self.t[0], flat >= self.t[-1]
        s = np.where(before, self.s[0], s)
        v = np.where(before, self.sdot[0], v)
        a = np.where(before, self.sddot[0], a)
        late = flat - self.t[-1]
        s = np.where(after, self.s[-1] + self.sdot[-1] * late, s)
        v = np.where(after, self.sdot[-1], v)
        a = np.where(after, 0.0, a)
        jk = np.where(after, 0.0, jk)
        lo, hi = self._hand_obj.stroke
        s = np.clip(s, lo, hi)
        force = np.asarray(self.simulate_samples(flat, s, v, a).force, dtype=float) if flat.size else flat.copy()
        shape = tq.shape
        return MoveSamples(*(x.reshape(shape) for x in (flat, s, v, a, jk, force)))

    def at_rate(self, dt: float) -> MoveSamples:
        """The move on the uniform grid 0, dt, 2*dt, ... up to its end (the end itself the last
        instant where the grid steps over it), :meth:`at`; ``dt`` in s."""
        import numbers

        from ..errors import InputError

        if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(dt) or dt <= 0:
            raise InputError(f"sample_dt: must be a finite number > 0 s, got {dt!r}")
        T = float(self.t[-1]) if len(self.t) else math.nan
        if not math.isfinite(T):
            raise InputError(f"the move is {self.status}: there is nothing to sample")
        ratio = T / dt  # infinite for a step of 1e-308 s: refused as too many samples, not converted
        if not ratio < MAX_SAMPLES:
            raise InputError(f"sample_dt: {dt:g} s gives {ratio + 1:.4g} samples over the move's {T:g} s; at most "
                             f"{MAX_SAMPLES} (a larger step)")
        count = int(math.floor(ratio * (1 + 1e-12))) + 1
        if count > MAX_SAMPLES:
            raise InputError(f"sample_dt: {dt:g} s gives {count} samples over the move's {T:g} s; at most "
                             f"{MAX_SAMPLES} (a larger step)")
        times = np.arange(count) * float(dt)
        if times[-1] < T:
            times = np.append(times, T)
        return self.at(times)

    def write_samples_csv(self, path, samples: MoveSamples, option: str = "--csv") -> None:
        """Samples of the move (:meth:`at`, :meth:`at_rate`) as CSV, the columns of :data:`CSV_COLUMNS`."""
        import csv

        from ..outdir import atomic_output

        with atomic_output(path, option, newline="") as f:
            w = csv.writer(f)
            w.writerow([f"{k} ({u})" for k, u in self.CSV_COLUMNS])
            for row in zip(*(getattr(samples, k) for k, _ in self.CSV_COLUMNS)):
                w.writerow([repr(float(x)) for x in row])

    def sample(self, refine: int = 10):
        """(t, s, sdot, sddot) on a grid ``refine`` times finer, exact for the solution's
        interpolation (constant acceleration, or constant jerk, per interval)."""
        return self.sample_at(np.arange(refine) / refine)

    def _within(self, tau) -> tuple:
        """(t, s, sdot, sddot), each of shape (n, len(tau)): every interval at the fractions ``tau`` of
        its duration, exact for the solution's interpolation (the acceleration the interval's own)."""
        tau = np.asarray(tau, dtype=float)
        h = np.diff(self.t)[:, None] * tau[None, :]
        a = self.sddot[:-1, None]
        j = 0.0 if self.jerk is None else self.jerk[:, None]
        t = self.t[:-1, None] + h
        s = self.s[:-1, None] + self.sdot[:-1, None] * h + 0.5 * a * h**2 + j * h**3 / 6
        v = self.sdot[:-1, None] + a * h + 0.5 * j * h**2
        return t, s, v, a + j * h

    def sample_at(self, tau) -> tuple:
        """(t, s, sdot, sddot) at the fractions ``tau`` (in [0, 1)) of every interval's duration,
        then the last node."""
        last = (self.t[-1], self.s[-1], self.sdot[-1], self.sddot[-1])
        return tuple(np.concatenate([x.ravel(), [end]]) for x, end in zip(self._within(tau), last))

    def sample_intervals(self, refine: int = 10) -> tuple:
        """(t, s, sdot, sddot), each of shape (n, refine + 1): every interval from its start to its
        end inclusive (the end's acceleration is the interval's own, where it jumps at a node)."""
        return self._within(np.linspace(0.0, 1.0, refine + 1))

    def simulate(self, refine: int = 10):
        """The move through the simulator (inverse dynamics) on a grid ``refine`` times finer."""
        return self.simulate_samples(*self.sample(refine))

    def simulate_samples(self, t, s, v, a):
        """The simulator (inverse dynamics, the move's model) at the given samples of the move."""
        from ..profiles import Profile
        from ..simulate import simulate

        h = self._hand_obj
        s = np.clip(s, *h.stroke)
        # the hydraulic model moves the mechanism of the equivalent model
        model = "equivalent" if self.model == "hydraulic" else self.model
        return simulate(h, Profile(f"optimal-{self.objective}", t, s, v, a), model=model,
                        friction=self.friction, moment=moment_values(h, self._moment, s), tilt_deg=self.tilt_deg)

    #: The columns of :meth:`write_csv`, with their units.
    CSV_COLUMNS = (("t", "s"), ("s", "m"), ("sdot", "m/s"), ("sddot", "m/s^2"), ("jerk", "m/s^3"), ("force", "N"))

    def write_csv(self, path, option: str = "--csv") -> None:
        """The move's nodes as CSV, units in the header: t, s, sdot, sddot, the jerk of the interval
        that starts at the node (empty at the last node, and where the acceleration is constant in
        each interval: 0), the force. Written aside and renamed: ``path`` is whole or untouched."""
        import csv

        from ..outdir import atomic_output

        n = len(self.t)
        jerk = np.zeros(max(n - 1, 0)) if self.jerk is None else np.asarray(self.jerk, dtype=float)
        with atomic_output(path, option, newline="") as f:
            w = csv.writer(f)
            w.writerow([f"{k} ({u})" for k, u in self.CSV_COLUMNS])
            for i in range(n):
                j = repr(float(jerk[i])) if i < n - 1 else ""
                w.writerow([repr(float(self.t[i])), repr(float(self.s[i])), repr(float(self.sdot[i])),
                            repr(float(self.sddot[i])), j, repr(float(self.force[i]))])

    def as_dict(self) -> dict:
        def num(x):
            return None if not math.isfinite(x) else x

        out = {
            "hand": self.hand,
            "status": self.status,
            "message": self.message,
            "method": self.method,
            "model": self.model,
            "objective_name": self.objective,
            "objective": num(self.objective_value),
            "duration": num(self.duration),
            "t": self.t.tolist(),
            "s": self.s.tolist(),
            "sdot": self.sdot.tolist(),
            "sddot": self.sddot.tolist(),
            "force": self.force.tolist(),
            "solve_time": self.solve_time,
            "limits": self.limits.as_dict(),
            "violation": self.violation,
            "phases": list(self.phases),
            "speed_limited_by": self.speed_limited_by,
            "notes": list(self.notes),
            "time_base": {k: v for k, v in TIME_BASE.items()
                          if (k != "jerk" or self.jerk is not None) and (k != "drive" or self.drive is not None)},
            "contact": self.contact,
        }
        if self.jerk is not None:
            out["jerk"] = self.jerk.tolist()
        if self.drive is not None:
            out["drive"] = self.drive
        return out


#: IPOPT's return statuses, in the user's words: what happened and what to try.
_SOLVER_STATUS = {
    "Infeasible_Problem_Detected": "the solver found no move within the limits on this grid; loosen a limit or give "
                                   "more --intervals",
    "Maximum_Iterations_Exceeded": "the solver did not converge within its iteration limit; try other --intervals "
                                   "or looser limits",
    "Restoration_Failed": "the solver lost feasibility; try other --intervals or looser limits",
    "Search_Direction_Becomes_Too_Small": "the solver stalled; try other --intervals",
    "Error_In_Step_Computation": "the solver stalled on a singular step; try other --intervals",
    "Diverging_Iterates": "the solver diverged; check that the limits are consistent",
    "Invalid_Number_Detected": "the model gave a number that is not finite along the way; check the limits and moment",
}


def solver_failure(status: str) -> str:
    """One line for the user from IPOPT's return status: what happened and what to try (never a
    hint to CasADi's debugging tools)."""
    return _SOLVER_STATUS.get(status, f"the solver stopped without a solution ({status}); try other --intervals "
                                      "or looser limits")


def failed(hand, status, message, limits, t0, moment, objective: str = "time", **extra) -> OptimalMove:
    """A result without a move (``infeasible`` or ``failed``), with the reason in ``message``."""
    e = np.zeros(0)
    return OptimalMove(hand.name, objective, status, message, math.nan, math.nan, e, e, e, e, e,
                       _time.perf_counter() - t0, limits, {}, hand, moment, **extra)
