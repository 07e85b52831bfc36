"""Forward runs of the drive: a valve command in, the rod's motion, pressures and flows out.

:func:`simulate_valve` integrates the plant (:mod:`.plant`) under a constant valve command, a
command table (t, u) interpolated linearly, or a CasADi Function of time; the result is a
:class:`DriveRun` with equal-length arrays (SI units) and a summary: stroke reached and when,
peak pressures, the energy from the supply and where it went.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ..csvio import read_columns, time_series
from ..errors import InputError
from ..integration import DESIGN_ADVICE, EvaluationBudget, guarded
from .plant import INTEGRALS, STATE, Plant, check_command

if TYPE_CHECKING:
    from ..design import Hand

#: The JSON arrays of a run, in order, with their units.
COLUMNS = {
    "t": "s", "s": "m", "sdot": "m/s", "sddot": "m/s^2", "phi1": "rad", "dphi1": "rad/s", "u": "1", "spool": "1",
    "p_bore": "Pa", "p_annulus": "Pa", "q_bore": "m^3/s", "q_annulus": "m^3/s", "force": "N",
}
#: Extra arrays of a tracking run.
TRACK_COLUMNS = {"s_ref": "m", "sdot_ref": "m/s", "tracking_error": "m"}
#: Extra arrays of a run with a pipe.
CONTACT_COLUMNS = {"clamp_force": "N", "contact_moment": "N*m"}
#: Further columns in the CSV file.
CSV_EXTRA = {"p_supply": "Pa", "seal_force": "N", "stop_force": "N", "q_supply": "m^3/s", "q_tank": "m^3/s"}
#: The rod counts as at a stroke end within this distance of it, m.
END_TOLERANCE = 1e-6
#: Longest default duration of a constant-command run, s.
MAX_DEFAULT_DURATION = 60.0
#: Longest run of the drive, s (its command table's last time included), and most output steps.
MAX_DURATION = 600.0
MAX_STEPS = 100_000
#: The output grid (and a controller's period) has at least this many steps over the run, and is at
#: most this many of the longest hydraulic period 2 pi / omega_h (over the stroke).
MIN_STEPS = 10
MAX_DT_PERIODS = 20.0
#: Most evaluations of the model's right-hand side over a whole run (the longest run of a reference
#: hand takes about 2.5e4).
MAX_RHS_EVALUATIONS = 200_000


@dataclass(frozen=True)
class DriveRun:
    """One run of a hand's drive (SI units): time grid ``t`` (n), states ``x`` (n, 7: s, sdot, spool,
    spool_rate, p_supply, p_bore, p_annulus), command ``u`` (n), ``integrals`` (n, 11: the energies
    in J and volumes in m^3 of :data:`~pipeclamp.drive.plant.INTEGRALS` from t = 0) and the
    bookkeeping outputs ``aux`` (name -> n values); ``hand`` the hand's description (``run.hand.name``)."""

    hand: "Hand"
    source: str
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    integrals: np.ndarray
    aux: dict
    phi1: np.ndarray
    dphi1: np.ndarray
    stroke: tuple[float, float]
    moment: float
    omega_h_min: float
    reference: dict | None = None
    notes: tuple[str, ...] = field(default=())
    model: str = "equivalent"
    #: with a pipe: where the claws touched it, the clamping force (N) and the pipe's moment (N*m per
    #: arm) along the grid under ``arrays``, the contact's energy and loss (J)
    contact: dict | None = None
    #: the limit that bounded the speed (:mod:`pipeclamp.supply.limits`: pump_flow, valve_opening, ...)
    speed_limited_by: str = "none"
    #: the deck's heel, deg (:mod:`pipeclamp.gravity`): the links' weight in the motion; the integral
    #: ``moment_work`` then holds its work too, and the summary gives it alone (``gravity_work_J``)
    tilt_deg: float = 0.0
    #: a tracking run's position loop (:func:`pipeclamp.drive.control.loop_margins`): gain margin (dB)
    #: and its frequency (Hz), phase margin (deg), crossover (Hz), closed-loop bandwidth (Hz); None else
    position_loop: dict | None = None

    def state(self, name: str) -> np.ndarray:
        return self.x[:, STATE.index(name)]

    def gravity_work(self) -> float:
        """The work of the links' weight over the run, J: V(start) - V(end) from the link positions
        (:func:`pipeclamp.gravity.gravity_work`, s clipped onto the stroke as the model's
        kinematics); 0 on a level deck."""
        from ..gravity import gravity_work

        return float(gravity_work(self.hand, self.state("s")[[0, -1]], self.tilt_deg)[-1])

    def integral(self, name: str) -> np.ndarray:
        """The integral ``name`` (a value of INTEGRALS, e.g. ``supply_energy``) against time."""
        return self.integrals[:, list(INTEGRALS.values()).index(name)]

    def columns(self) -> dict[str, np.ndarray]:
        """The JSON arrays: :data:`COLUMNS`, and :data:`TRACK_COLUMNS` for a tracking run."""
        c = {"t": self.t, "s": self.state("s"), "sdot": self.state("sdot"), "sddot": self.aux["sddot"],
             "phi1": self.phi1, "dphi1": self.dphi1, "u": self.u, "spool": self.state("spool"),
             "p_bore": self.state("p_bore"), "p_annulus": self.state("p_annulus"), "q_bore": self.aux["q_bore"],
             "q_annulus": self.aux["q_annulus"], "force": self.aux["force"]}
        if self.reference is not None:
            c["s_ref"] = self.reference["s"]
            c["sdot_ref"] = self.reference["sdot"]
            c["tracking_error"] = self.reference["s"] - self.state("s")
        if self.contact is not None:
            c.update(self.contact["arrays"])
        return c

    def summary(self) -> dict:
        s = self.state("s")
        s_min, s_max = self.stroke
        start = float(s[0])
        travel = s - start
        direction = 1.0 if np.max(travel) >= -np.min(travel) else -1.0
        reached = float(np.max(direction * travel))
        far_end = s_max if direction > 0 else s_min
        at_end = direction * (s - far_end) >= -END_TOLERANCE
        reached_end = bool(np.any(at_end)) and abs(far_end - start) > END_TOLERANCE
        if reached_end:
            k = int(np.argmax(at_end))
            t_reach = _crossing(self.t, s, k, far_end - direction * END_TOLERANCE)
        else:
            k = int(np.argmax(direction * travel >= reached - END_TOLERANCE))
            t_reach = float(self.t[k])
        e = {name: float(self.integral(name)[-1]) for name in INTEGRALS.values()}
        balance = e["supply_energy"] - e["piston_work"] - e["throttling_loss"] - e["compression_energy"]
        force = self.aux["force"]
        i = int(np.argmax(np.abs(force)))
        out = {
            "hand": self.hand.name,
            "model": self.model,
            "drive": "valve",
            "source": self.source,
            "moment_Nm": self.moment,
            "duration_s": float(self.t[-1] - self.t[0]),
            "start_m": start,
            "stroke_length_m": float(s_max - s_min),
            "stroke_reached_m": reached,
            "reached_end": reached_end,
            "time_to_reach_s": t_reach,
            "peak_speed_m_s": float(np.max(np.abs(self.state("sdot")))),
            "speed_limited_by": self.speed_limited_by,
            "peak_force_N": float(abs(force[i])),
            "peak_force_time_s": float(self.t[i]),
            "peak_pressure_bore_Pa": float(np.max(self.state("p_bore"))),
            "peak_pressure_annulus_Pa": float(np.max(self.state("p_annulus"))),
            "lowest_pressure_Pa": float(min(np.min(self.state("p_bore")), np.min(self.state("p_annulus")))),
            "supply_energy_J": e["supply_energy"],
            "throttling_loss_J": e["throttling_loss"],
            "mechanical_work_J": e["piston_work"],
            "seal_friction_loss_J": e["seal_friction_loss"],
            "compression_energy_J": e["compression_energy"],
            "energy_balance_residual_J": balance,
            "end_stop_work_J": e["stop_work"],
            "lowest_natural_frequency_Hz": self.omega_h_min / (2 * math.pi),
            "notes": list(self.notes),
        }
        if self.tilt_deg:
            out["gravity_work_J"] = self.gravity_work()
            out["notes"].append(f"deck heel {self.tilt_deg:g} deg: the links' weight does {out['gravity_work_J']:.6g} J "
                                "of work, in the motion (gravity_work_J)")
        if self.reference is not None:
            err = self.reference["s"] - s
            j = int(np.argmax(np.abs(err)))
            out.update({
                "tracking_error_max_m": float(abs(err[j])),
                "tracking_error_max_time_s": float(self.t[j]),
                "tracking_error_rms_m": float(np.sqrt(np.mean(err**2))),
                "tracking_error_end_m": float(err[-1]),
                "command_saturated_fraction": float(np.mean(np.abs(self.u) >= 1.0 - 1e-12)),
            })
            if self.position_loop is not None:
                out["position_loop"] = dict(self.position_loop)
        if self.contact is not None:
            c = {k: v for k, v in self.contact.items() if k != "arrays"}
            # the pipe's work on the mechanism (part of the moment's) went into the contact's energy and loss
            c["pressure_bore_final_Pa"] = float(self.state("p_bore")[-1])
            c["cylinder_force_final_N"] = float(self.aux["force"][-1])
            out["contact"] = c
        return _finite(out)

    def as_dict(self) -> dict:
        """JSON-ready: the arrays of :meth:`columns` and the ``summary``."""
        out = {k: v.tolist() for k, v in self.columns().items()}
        out["summary"] = self.summary()
        return out

    def write_csv(self, path, option: str = "--csv") -> None:
        """Every time step to a CSV file, units in the header (written aside and renamed into place)."""
        from ..outdir import atomic_output

        cols = self.columns()
        extra = {"p_supply": self.state("p_supply"), **{k: self.aux[k] for k in CSV_EXTRA if k in self.aux}}
        cols.update(extra)
        units = {**COLUMNS, **TRACK_COLUMNS, **CONTACT_COLUMNS, **CSV_EXTRA}
        with atomic_output(path, option, newline="") as f:
            w = csv.writer(f)
            w.writerow([f"{k} ({units[k]})" for k in cols])
            for i in range(len(self.t)):
                w.writerow([repr(float(cols[k][i])) for k in cols])


def _crossing(t, s, k: int, level: float) -> float:
    """The time where s crosses ``level`` between samples k-1 and k (linear interpolation)."""
    if k == 0:
        return float(t[0])
    a, b = s[k - 1] - level, s[k] - level
    return float(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b)) if a != b else float(t[k])


def _finite(d):
    if isinstance(d, dict):
        return {k: _finite(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_finite(v) for v in d]
    if isinstance(d, float) and not math.isfinite(d):
        return None
    return d


def _positive(name: str, x, unit: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or x <= 0:
        raise InputError(f"{name}: must be a finite number > 0 {unit}, got {x!r}")
    return float(x)


def check_moment(moment) -> float:
    if isinstance(moment, bool) or not isinstance(moment, (int, float)) or not math.isfinite(moment):
        raise InputError(f"moment: must be a finite number in N*m, got {moment!r}")
    return float(moment)


def command_table(t, u) -> tuple[np.ndarray, np.ndarray]:
    """Validate a valve command table: t (s) from 0 or later, increasing; u in [-1, 1]."""
    t, u = time_series(t, u, "the valve command table", "u")
    if t[-1] > MAX_DURATION:
        raise InputError(f"the valve command table: t must end by {MAX_DURATION:g} s (the longest run of the drive), "
                         f"got {t[-1]:g} s")
    if np.any(np.abs(u) > 1.0):
        bad = float(u[np.abs(u) > 1.0][0])
        raise InputError(f"the valve command table: u must be in [-1, 1], got {bad:g}")
    return t, u


def read_command_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """A valve command table from a CSV file with the columns t (s) and u (1, in [-1, 1])."""
    cols = read_columns(path, ("t", "u"), (), "valve command file")
    return command_table(cols["t"], cols["u"])


def no_load_speed(plant: Plant, u: float) -> float:
    """Steady rod speed (m/s) at command ``u`` against the Coulomb seal friction alone (turbulent law)."""
    v = plant.values
    A_b, A_a, K = v["A_bore"], v["A_annulus"], v["Q_rated"] / math.sqrt(v["dp_rated"])
    f = v["F_coulomb"] * (1 if u > 0 else -1)
    if u > 0:
        y2 = (v["p_s"] * A_b - v["p_t"] * A_a - f) / (A_b**3 + A_a**3)
    else:
        y2 = (f - v["p_t"] * A_b + v["p_s"] * A_a) / (A_b**3 + A_a**3)
    return K * abs(u) * math.sqrt(max(y2, 0.0))


def simulate_valve(hand, command, duration: float | None = None, moment: float = 0.0, dt: float = 1e-3,
                   s0: float | None = None, model: str = "equivalent", source: str | None = None,
                   friction: bool = True, pipe=None, tilt_deg: float = 0.0) -> DriveRun:
    """Integrate the drive of ``hand`` under a valve command, from rest.

    ``command``: a constant in [-1, 1]; a table ``(t, u)`` (s, 1), interpolated linearly and held
    at its end values beyond; or a CasADi Function of t (s) -> u. ``duration`` (s): default, for a
    constant command, 1.5 times the time to cross the stroke at the steady no-load speed plus 0.1 s
    (1 s for a closed valve, at most 60 s), for a table its last time. ``moment`` (N*m per arm),
    ``dt`` (s) the output grid. ``s0`` (m): the start, default the stroke start, or the stroke end
    when the command first opens the valve toward retraction. ``model``: ``"equivalent"`` (CVODES)
    or ``"multibody"`` (every link, joint friction unless ``friction=False``; a DAE for IDAS, see
    :mod:`pipeclamp.drive.multibody`). ``pipe`` (a catalogue name, an outside diameter in m, or a
    :class:`~pipeclamp.pipes.Pipe`; equivalent model): the claws close on it and press on it through
    the stiff, damped contact of :mod:`pipeclamp.contact.dynamics`, so that the clamping force rises
    with the chamber pressure; the run reports the contact (:attr:`DriveRun.contact`). ``tilt_deg``: the
    deck's heel, deg within (-45, 45): the links' weight in the hands' plane (:mod:`pipeclamp.gravity`;
    in the multibody model in every link's Newton-Euler equations), the run starting at rest held
    against it; the summary gives its work (``gravity_work_J``).
    """
    if pipe is not None and model != "equivalent":
        raise InputError("pipe: the valve-driven contact runs on the equivalent model (omit model)")
    if model == "multibody":
        from .multibody import simulate_valve_multibody

        return simulate_valve_multibody(hand, command, duration, moment, dt, s0, source, friction, tilt_deg)
    if model != "equivalent":
        raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")
    plant, moment, dt, fn, label, duration, s0 = run_setup(hand, command, duration, moment, dt, s0, source, tilt_deg)
    n = max(1, int(math.ceil(duration / dt - 1e-9)))
    grid = np.linspace(0.0, duration, n + 1)
    x0 = plant.initial_state(s0, moment)
    contact = None
    if pipe is not None:
        from ..contact.dynamics import contact_model

        contact = contact_model(hand, pipe)
    u_const = float(command) if fn is None else 0.0
    z0 = plant.pack(x0) if contact is None else np.append(plant.pack(x0), 0.0)
    zf = integrate_bounded(plant, grid, fn, contact, z0, [u_const, moment])
    X, I = plant.unpack(zf[: len(STATE) + len(INTEGRALS)])
    X = np.vstack([x0, X])
    I = np.vstack([np.zeros(len(INTEGRALS)), I])
    U = np.full(len(grid), u_const) if fn is None else np.asarray(fn.map(len(grid))(grid.reshape(1, -1))).ravel()
    if contact is None:
        return finish_run(plant, label, grid, X, U, I, moment)
    loss = np.concatenate([[0.0], zf[-1] * plant.energy_scale])
    info = contact_along(hand, contact, grid, X, loss)
    return finish_run(plant, label, grid, X, U, I, moment, contact=info)


def integrate_bounded(plant: Plant, grid, command, contact, z0, p) -> np.ndarray:
    """CVODES over ``grid`` (from grid[0] = 0), the scaled states at grid[1:] (columns); InputError
    (one line) once the model has been evaluated :data:`MAX_RHS_EVALUATIONS` times (a stiff contact
    or a tiny mass: the work would be unbounded), or when the integrator fails
    (:func:`pipeclamp.integration.guarded`)."""
    what = f"hand '{plant.hand.name}': the drive's integrator (CVODES)"
    budget = EvaluationBudget(MAX_RHS_EVALUATIONS)
    raw = plant.integrator(grid[1:], command=command, contact=contact, budget=budget)
    try:
        res = guarded(raw, what)(x0=z0, p=p)
    except InputError:
        if budget.spent:
            raise InputError(f"{what} failed: it needed more than {MAX_RHS_EVALUATIONS} evaluations of the model by "
                             f"t = {budget.t:.6g} s of the {grid[-1]:.6g} s run (dynamics far faster than the drive's: "
                             f"a stiff contact or a tiny mass); {DESIGN_ADVICE}") from None
        raise
    return np.asarray(res["xf"]).reshape(len(z0), -1)


def contact_along(hand, contact, t, X, loss) -> dict:
    """The contact of a valve-driven run along its grid: clamping force (N, both claws), the pipe's
    moment on each arm (N*m, Eq. 9's M), the contact's energy and loss (J), and where it began."""
    from ..contact.solve import contact as solve_contact

    s, v = ca.MX.sym("s"), ca.MX.sym("sdot")
    terms = contact.terms(s, v)
    fn = ca.Function("contact", [s, v], [ca.vertcat(*terms["normal"]), terms["moment"], terms["energy"]])
    normal, moment, energy = (np.asarray(a) for a in fn.map(len(t))(X[:, 0].reshape(1, -1), X[:, 1].reshape(1, -1)))
    s_contact = solve_contact(hand, contact.pipe).s_contact
    touching = X[:, 0] >= s_contact
    k = int(np.argmax(touching)) if np.any(touching) else None
    t_c = v_c = None
    if k is not None:
        t_c = _crossing(t, X[:, 0], k, s_contact) if k > 0 else float(t[0])
        v_c = float(np.interp(t_c, t, X[:, 1]))
    clamp_force = hand.claws * np.sum(normal, axis=0)
    return {
        "pipe": contact.pipe.name, "pipe_od_m": contact.pipe.od, "s_contact_m": s_contact,
        "t_contact_s": t_c, "piston_speed_at_contact_m_s": v_c,
        "arm_speed_at_contact_rad_s": None if v_c is None else abs(float(hand.state(s_contact).dphi1_ds) * v_c),
        "peak_clamp_force_N": float(np.max(clamp_force)), "final_clamp_force_N": float(clamp_force[-1]),
        "contact_energy_J": float(energy.ravel()[-1]), "contact_loss_J": float(loss[-1]),
        "arrays": {"clamp_force": clamp_force, "contact_moment": moment.ravel()},
    }


def run_setup(hand, command, duration, moment, dt, s0, source, tilt_deg: float = 0.0):
    """The checked arguments of a run under a valve command: (plant, moment, dt, command function or
    None, label, duration, s0); see :func:`simulate_valve` for their defaults (``tilt_deg``: the
    plant's heel, :class:`~pipeclamp.drive.plant.Plant`)."""
    from ..model import check_stroke

    plant = Plant(hand, tilt_deg)
    moment = check_moment(moment)
    dt = _positive("dt", dt, "s")
    fn, label, first = _command(command, source)
    if duration is None:
        duration = _default_duration(plant, command)
    duration = _positive("duration", duration, "s")
    check_run_grid(plant, duration, dt)
    if s0 is None:
        s0 = hand.stroke[1] if first < 0 else hand.stroke[0]
    s0 = float(check_stroke(hand, s0, "s0"))
    return plant, moment, dt, fn, label, duration, s0


def check_run_grid(plant: Plant, duration: float, dt: float, what: str = "the output grid") -> None:
    """Bound the work of a run before it starts: ``duration`` (s) at most :data:`MAX_DURATION`, and
    ``dt`` (s) within [duration / MAX_STEPS, min(duration / MIN_STEPS, MAX_DT_PERIODS times the
    longest hydraulic period)]; InputError naming the option and the range otherwise."""
    if duration > MAX_DURATION:
        raise InputError(f"duration: {duration:g} s is longer than the {MAX_DURATION:g} s a run of the drive may last")
    period = 2 * math.pi / lowest_natural_frequency(plant.hand, plant)[0]
    lo, hi = duration / MAX_STEPS, min(duration / MIN_STEPS, MAX_DT_PERIODS * period)
    if not lo <= dt <= hi:
        raise InputError(f"dt: {dt:g} s is outside [{lo:.3g}, {hi:.3g}] s for {what} of a {duration:.6g} s run "
                         f"(at most {MAX_STEPS} steps, at least {MIN_STEPS}, and at most {MAX_DT_PERIODS:g} periods "
                         f"of the hydraulic natural frequency, {period:.3g} s)")


def finish_run(plant: Plant, label: str, t, X, U, I, moment, reference=None, notes=(), model="equivalent",
               contact=None) -> DriveRun:
    """A :class:`DriveRun` from the integrated arrays: bookkeeping outputs and the arm's kinematics.
    ``moment``: the given moment, N*m per arm; ``contact``: what :func:`contact_along` reports (the
    pipe's moment then adds to the given one)."""
    hand = plant.hand
    total = moment if contact is None else moment + contact["arrays"]["contact_moment"]
    aux = plant.outputs(X, np.clip(U, -1.0, 1.0), total)
    aux.pop("xdot")
    s_k = np.clip(X[:, 0], *hand.stroke)
    st = hand.state(s_k, X[:, 1], 0.0, total)
    om = lowest_natural_frequency(hand, plant)[0]
    from ..supply.limits import drive_run_speed_limit

    run = DriveRun(hand, label, np.asarray(t, dtype=float), X, np.asarray(U, dtype=float), I, aux,
                   np.asarray(st.phi1), np.asarray(st.dphi1), hand.stroke, moment, om, reference, tuple(notes), model,
                   contact)
    return dataclasses.replace(run, speed_limited_by=drive_run_speed_limit(run, plant.values), tilt_deg=plant.tilt_deg)


def _command(command, source):
    """(CasADi Function of t or None for a constant, label, first nonzero value)."""
    if isinstance(command, ca.Function):
        first = float(command(0.0))
        return command, source or "valve command function", first
    if isinstance(command, tuple):
        t, u = command_table(*command)
        kind = "linear"
        f = ca.interpolant("valve_command", kind, [t], u)
        tt = ca.MX.sym("t")
        fn = ca.Function("command", [tt], [f(ca.fmin(ca.fmax(tt, t[0]), t[-1]))], ["t"], ["u"])
        nz = u[u != 0]
        return fn, source or "valve command table", float(nz[0]) if nz.size else 0.0
    u = check_command(command, "command")
    return None, source or f"valve u = {u:g}", u


def _default_duration(plant: Plant, command) -> float:
    if isinstance(command, ca.Function):
        raise InputError("duration: give the duration (s) of a run under a command function")
    if isinstance(command, tuple):
        return float(np.asarray(command[0], dtype=float)[-1])
    u = float(command)
    v = no_load_speed(plant, u) if u != 0 else 0.0
    if plant.values["Q_pump"] > 0 and v > 0:  # the pump's flow caps the speed
        v = min(v, plant.values["Q_pump"] / plant.values["A_bore" if u > 0 else "A_annulus"])
    length = plant.hand.stroke[1] - plant.hand.stroke[0]
    if v <= 0:
        return 1.0
    return min(1.5 * length / v + 0.1, MAX_DEFAULT_DURATION)


def natural_frequency(hand, s, plant: Plant | None = None):
    """omega_h(s), rad/s: the hydraulic natural frequency (see :meth:`pipeclamp.design.Hand.natural_frequency`)."""
    from ..model import check_stroke

    s_arr = check_stroke(hand, s)
    w = (plant or Plant(hand)).omega_h(s_arr)
    return float(w) if np.ndim(s) == 0 else w


_LOWEST: dict = {}


def lowest_natural_frequency(hand, plant: Plant | None = None, points: int = 401) -> tuple[float, float]:
    """(omega_h in rad/s, s in m): the lowest hydraulic natural frequency over the stroke and where,
    from a grid of ``points`` refined by golden-section search around its smallest value."""
    key = (hand.digest, hand.hydraulics)
    if key in _LOWEST:
        return _LOWEST[key]
    p = plant or Plant(hand)
    s = np.linspace(*hand.stroke, points)
    w = p.omega_h(s)
    k = int(np.argmin(w))
    lo, hi = s[max(k - 1, 0)], s[min(k + 1, points - 1)]
    g = (math.sqrt(5) - 1) / 2
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = float(p.omega_h(a)), float(p.omega_h(b))
    for _ in range(60):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = float(p.omega_h(a))
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = float(p.omega_h(b))
    cands = [(float(w[k]), float(s[k])), (fa, a), (fb, b)]
    _LOWEST[key] = min(cands)
    return _LOWEST[key]
