"""Work-cycle simulation: a hand following a motion profile (inverse dynamics), or driven by a force.

:func:`simulate` evaluates a profile (:mod:`pipeclamp.profiles`) through the equivalent or the
multibody model at every time step; :func:`simulate_cycle` runs the three hands one after the
other on one time axis, in the paper's order (adjusting, positioning, master);
:func:`simulate_forward` integrates the equivalent model under a given force
(:mod:`pipeclamp.forward`). Each result has equal-length arrays (:meth:`Simulation.columns`) and
a :meth:`Simulation.summary`: stroke reached, whether the rod returns to its start, the peak force,
the peak reaction at each joint, the energy used.

With a pipe (``pipe=``, a catalogue name or an outside diameter in m), a profile's move ends where
the claws touch it (the contact stroke of :func:`pipeclamp.contact.contact`; the arm's speed there
is reported), and a forward run goes on after contact with the claws pressing on the pipe
(:mod:`pipeclamp.contact.dynamics`): the clamping force, the pipe's moment on each arm and the
energy balance join the columns and the summary.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import profiles as P
from .design.schema import PAPER_ORDER
from .errors import InputError
from .forward import forward

if TYPE_CHECKING:
    from .design import Hand

#: Column units.
UNITS = {
    "t": "s", "s": "m", "sdot": "m/s", "sddot": "m/s^2", "phi1": "rad", "phi2": "rad", "dphi1": "rad/s",
    "dphi2": "rad/s", "ddphi1": "rad/s^2", "ddphi2": "rad/s^2", "force": "N",
    "reaction_pivot": "N", "reaction_arm_coupler": "N", "reaction_coupler_rod": "N", "reaction_rod_guide": "N",
    "friction_power": "W", "moment": "N*m", "clamp_force": "N", "contact_moment": "N*m",
}
#: Tolerance for "the rod returns to its start", m.
RETURN_TOLERANCE = 1e-9
#: A piston speed at which a run counts as at rest (its kinetic energy below 1e-15 J), m/s.
REST_SPEED = 1e-9
#: The note of a run without a load: the force is then only the mechanism's inertia.
NO_LOAD = ("no load applied (no moment, no pipe, no gravity): the force is only what the links' inertia needs; "
           "add one with --moment M (N*m per arm) or --pipe SIZE")


@dataclass(frozen=True)
class Simulation:
    """One hand's run: time grid, piston motion, kinematics, force (and reactions for multibody).

    Every column of :meth:`columns` is also an attribute: ``run.force``, ``run.s``, ``run.dphi1``
    (SI units); ``run.hand`` is the hand's description (:class:`~pipeclamp.design.Hand`: ``run.hand.name``,
    ``run.hand.stroke``).
    """

    hand: "Hand"
    model: str
    friction: bool
    source: str  # profile name, or "force"
    t: np.ndarray
    state: object  # HandState or MultibodyState of arrays
    stroke: tuple[float, float]
    events: tuple[float, ...] = ()
    notes: tuple[str, ...] = field(default=())
    end: str = ""
    #: further columns (name -> array on t), e.g. the clamping force of a run with a pipe
    extra: dict = field(default_factory=dict)
    #: what happened at the pipe (see :meth:`summary`), None without a pipe
    contact: dict | None = None
    #: a forward run's energy terms from its integrator (J, at the end; see :func:`energy_account`)
    energy_terms: dict | None = None
    #: the deck's heel, deg (:mod:`pipeclamp.gravity`): the links' weight in the force and the energy
    tilt_deg: float = 0.0

    def __getattr__(self, name):
        if name.startswith("_") or name in ("state", "extra", "t"):
            raise AttributeError(name)
        cols = self.columns()
        if name in cols:
            return cols[name]
        raise AttributeError(f"'Simulation' has no attribute {name!r} (columns: {', '.join(cols)})")

    def __repr__(self) -> str:
        return (f"Simulation({self.hand.name!r}, {self.source}, {self.model} model, t = {self.t[0]:.4g} .. "
                f"{self.t[-1]:.4g} s, {len(self.t)} steps)")

    def columns(self) -> dict[str, np.ndarray]:
        """Equal-length arrays by name, SI units (:data:`UNITS`): ``t``, ``s``, ``sdot``, ``sddot``, the
        angles and their rates, ``force``; for the multibody model ``reaction_<joint>`` (N per claw) and
        ``friction_power`` (W); with a pipe ``clamp_force``, ``contact_moment`` and ``moment``."""
        st = self.state
        cols = {"t": self.t}
        for k in ("s", "sdot", "sddot", "phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force"):
            cols[k] = np.asarray(getattr(st, k), dtype=float)
        if hasattr(st, "reactions"):
            for k in st.reactions._fields:
                cols[f"reaction_{k}"] = np.asarray(getattr(st.reactions, k), dtype=float)
            cols["friction_power"] = np.asarray(st.friction_power, dtype=float)
        for k, v in self.extra.items():
            cols[k] = np.asarray(v, dtype=float)
        return cols

    def summary(self) -> dict:
        """The run in numbers (SI units, in the keys' names): duration, stroke reached, whether a cycle
        returns to its start (None for a run that is not a cycle), peak force and when, the energy
        used and the net work (top-level shorthands of ``energy``, the run's one energy account: see
        :meth:`energy_account`), the peak reaction at each joint and the friction loss (multibody),
        where and why a forward run stopped, the contact (with a pipe), and notes (what was adjusted,
        the speed jumps of Table 1, a run without a load)."""
        c = self.columns()
        s0, s1 = self.stroke
        energy = self.energy_account()
        i = int(np.argmax(np.abs(c["force"])))
        out = {
            "hand": self.hand.name,
            "model": self.model,
            "friction": self.friction if self.model == "multibody" else None,
            "source": self.source,
            "duration_s": float(self.t[-1] - self.t[0]),
            "stroke_reached_m": float(np.max(c["s"]) - s0),
            "stroke_length_m": float(s1 - s0),
            "returns_to_start": bool(abs(c["s"][-1] - c["s"][0]) <= RETURN_TOLERANCE) if self.is_cycle else None,
            "end_offset_m": float(c["s"][-1] - c["s"][0]),
            "peak_force_N": float(abs(c["force"][i])),
            "peak_force_time_s": float(self.t[i]),
            # what bounded the speed, as every model names it (pipeclamp.supply.limits): a profile's own
            # motion (the reference it prescribes), or the force of a forward run (an ideal force source)
            "speed_limited_by": ("none" if float(np.max(np.abs(c["s"] - c["s"][0]))) <= 1e-12
                                 else "force" if self.source == "force" else "reference"),
            "energy_used_J": energy["supply_work_J"],
            "net_work_J": energy["cylinder_work_J"],
            "energy": energy,
            "notes": list(self.notes),
        }
        if self.events:
            out["notes"].append(
                "the speed jumps at t = " + ", ".join(f"{e:g}" for e in self.events)
                + " s: the force there is an impulse, which the sampled force does not hold"
            )
        if "friction_power" in c:
            out["peak_reactions_N"] = {k[len("reaction_"):]: float(np.max(c[k])) for k in c if k.startswith("reaction_")}
            out["friction_loss_J"] = energy["friction_loss_J"]
        if self.end:
            out["end"] = self.end
            out["end_time_s"] = float(self.t[-1])
        if self.contact is not None:
            out["contact"] = dict(self.contact)
        if self.contact is None and not np.any(np.asarray(self.state.moment)) and not self.tilt_deg:
            out["notes"].append(NO_LOAD)
        if self.tilt_deg:
            out["notes"].append(f"deck heel {self.tilt_deg:g} deg: the links' weight does {self.gravity_work():.6g} J of "
                                "work, in the force and in the energy balance (gravity_work_J)")
        return out

    def gravity_work(self) -> float:
        """The work of the links' weight over the run, J: V(start) - V(end) from the link positions
        (:func:`pipeclamp.gravity.potential_energy`); 0 on a level deck."""
        from .gravity import gravity_work

        s = np.asarray(self.state.s, dtype=float).reshape(-1)
        return float(gravity_work(self.hand, s[[0, -1]], self.tilt_deg)[-1])

    def energy_account(self) -> dict:
        """The run's one energy account (J), its terms summing to the total:

        * ``supply_work_J = cylinder_work_J + returned_work_J``: the cylinder delivers ``supply_work_J``
          while its power F*sdot is positive (the energy a supply gives that recovers nothing; the
          summary's ``energy_used_J``), and the load gives ``returned_work_J`` back to it while its
          power is negative (throttled away at the valve); ``cylinder_work_J`` is the net work (the
          summary's ``net_work_J``);
        * ``cylinder_work_J + moment_work_J = kinetic_energy_change_J + contact_energy_J +
          contact_loss_J + friction_loss_J + balance_error_J``: the work of the cylinder and of Eq. 9's
          moment on the arms (``-claws*M*dphi1``) goes into the mechanism's kinetic energy, the energy
          stored in a pipe contact, the contact's damping loss and the joint friction's loss
          (multibody); ``balance_error_J`` is what the numbers leave over (the integrator's tolerance
          for a forward run, the output grid's quadrature error for a profile).

        With a deck heel (``tilt_deg``) ``gravity_work_J``, the work of the links' weight
        (:meth:`gravity_work`), joins the left-hand side.

        ``method``: ``integrator`` (a forward run: every term a quadrature of its integrator) or
        ``trapezoid`` (a profile: the power on the output grid, split where it changes sign). The
        multibody model's kinetic energy includes the coupler's, which the equivalent model leaves
        out: its change is given only where the run starts and ends at rest (0, at :data:`REST_SPEED`),
        else None, and then so is the balance."""
        c = self.columns()
        claws = self.hand.claws
        gravity = self.gravity_work()
        zero = {"contact_energy_J": 0.0, "contact_loss_J": 0.0, "friction_loss_J": 0.0}
        if self.energy_terms is not None:
            e = {**zero, **self.energy_terms, "method": "integrator"}
        else:
            power = c["force"] * c["sdot"]
            pos, neg = _signed_integrals(power, self.t)
            e = {**zero, "supply_work_J": pos, "returned_work_J": neg, "cylinder_work_J": pos - neg,
                 "moment_work_J": _integral(-claws * np.asarray(self.state.moment, dtype=float) * c["dphi1"]
                                            * np.ones_like(self.t), self.t),
                 "method": "trapezoid"}
            if "friction_power" in c:
                e["friction_loss_J"] = -_integral(c["friction_power"], self.t)
            at_rest = abs(c["sdot"][0]) <= REST_SPEED and abs(c["sdot"][-1]) <= REST_SPEED
            if self.model == "equivalent":
                meq = claws * self.hand.J1 * np.asarray(self.state.dphi1_ds, dtype=float) ** 2 + self.hand.m_rod
                ke = 0.5 * meq * c["sdot"] ** 2 * np.ones_like(self.t)
                e["kinetic_energy_change_J"] = float(ke[-1] - ke[0])
            else:
                e["kinetic_energy_change_J"] = 0.0 if at_rest else None
        if e["kinetic_energy_change_J"] is None:
            e["balance_error_J"] = None
        else:
            e["balance_error_J"] = float(e["cylinder_work_J"] + e["moment_work_J"] + gravity - e["kinetic_energy_change_J"]
                                         - e["contact_energy_J"] - e["contact_loss_J"] - e["friction_loss_J"])
        order = ("supply_work_J", "returned_work_J", "cylinder_work_J", "moment_work_J", "kinetic_energy_change_J",
                 "contact_energy_J", "contact_loss_J", "friction_loss_J", "balance_error_J", "method")
        if self.tilt_deg:
            e["gravity_work_J"] = gravity
            order = order[:4] + ("gravity_work_J",) + order[4:]
        return {k: (e[k] if k == "method" or e[k] is None else float(e[k])) for k in order}

    @property
    def is_cycle(self) -> bool:
        """Whether the run is a work cycle meant to return to its start (a Table 1 profile to its end)."""
        return self.source.startswith("table1") and self.contact is None

    def as_dict(self, summary: bool = True) -> dict:
        """JSON-ready: equal-length arrays under their names, the multibody model's reactions as an
        object of arrays per joint (N), and the ``summary``."""
        out: dict = {}
        for k, v in self.columns().items():
            if k.startswith("reaction_"):
                out.setdefault("reactions", {})[k[len("reaction_"):]] = v.tolist()
            else:
                out[k] = v.tolist()
        if summary:
            out["summary"] = self.summary()
        return out


def _integral(y, t) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def _signed_integrals(y, t) -> tuple[float, float]:
    """The trapezoidal integrals of max(y, 0) and max(-y, 0) of a piecewise linear y(t), each interval
    split where y changes sign: their difference is the trapezoidal integral of y."""
    y = np.asarray(y, dtype=float)
    if len(t) < 2:
        return 0.0, 0.0
    a, b, h = y[:-1], y[1:], np.diff(t)
    same = a * b >= 0
    # an interval with a sign change: the zero at fraction a/(a-b); the parts a*f*h/2 and b*(1-f)*h/2
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(same, 0.0, a / (a - b))
    part_a = np.where(same, 0.5 * (a + b) * h, 0.5 * a * f * h)
    part_b = np.where(same, 0.0, 0.5 * b * (1 - f) * h)
    parts = np.concatenate([part_a, part_b])
    return float(np.sum(np.maximum(parts, 0.0))), float(np.sum(np.maximum(-parts, 0.0)))


def make_profile(hand, name: str, dt: float = P.DEFAULT_DT, ramp: float = P.DEFAULT_RAMP) -> P.Profile:
    """A named profile: ``table1``, ``table1-smooth`` (STEP ramps) or ``table1-smooth5`` (STEP5)."""
    if name == "table1":
        return P.table1(hand, dt)
    if name == "table1-smooth":
        return P.table1_smooth(hand, ramp, "step", dt)
    if name == "table1-smooth5":
        return P.table1_smooth(hand, ramp, "step5", dt)
    raise InputError(f"profile: must be table1, table1-smooth or table1-smooth5, got {name!r}")


def simulate(hand, profile, model: str = "equivalent", friction: bool = True, moment: float = 0.0,
             t_offset: float = 0.0, pipe=None, end_arm_speed: float | None = None, dt: float = P.DEFAULT_DT,
             ramp: float = P.DEFAULT_RAMP, tilt_deg: float = 0.0) -> Simulation:
    """Inverse dynamics along ``profile``: the force (and reactions) needed at every time step.

    ``tilt_deg``: the deck's heel, deg within (-45, 45): the links' weight in the hands' plane
    (:mod:`pipeclamp.gravity`), in both models.

    ``profile``: a :class:`~pipeclamp.profiles.Profile`, or a name (``table1``, ``table1-smooth``,
    ``table1-smooth5``: :func:`make_profile` with ``dt`` and ``ramp``, s).

    ``moment``: N*m per arm, as in Eq. 9 a generalized force -moment on phi1 (in the reference hands
    phi1 falls as s grows, so a positive moment assists the extension); ``pipe``: the move ends where
    the claws touch it; ``end_arm_speed`` (rad/s): the summary says whether the arm reaches the pipe
    at most this fast.
    """
    if isinstance(profile, str):
        profile = make_profile(hand, profile, dt, ramp)
    elif not isinstance(profile, P.Profile):
        raise InputError(f"profile: expected a profile or its name (table1, table1-smooth, table1-smooth5), got {profile!r}")
    profile.check_stroke(hand)
    contact, notes = None, tuple(profile.notes)
    if pipe is not None:
        from .contact.solve import contact as solve_contact

        ct = solve_contact(hand, pipe)
        profile, contact = _until_contact(hand, profile, ct, end_arm_speed)
        notes += ct.warnings
    st = hand.state(profile.s, profile.sdot, profile.sddot, moment, model=model, friction=friction,
                    tilt_deg=tilt_deg)
    return Simulation(hand, model, friction, profile.name, profile.t + t_offset, st, hand.stroke,
                      tuple(e + t_offset for e in profile.events), notes, contact=contact, tilt_deg=float(tilt_deg))


def _until_contact(hand, profile: P.Profile, ct, end_arm_speed):
    """The profile up to where the claws touch the pipe of contact ``ct`` (found exactly on a
    closed-form profile, by linear interpolation between samples otherwise), and what happened there."""
    sc = ct.s_contact
    info = {"pipe": ct.pipe.name, "pipe_od_m": ct.pipe.od, "s_contact_m": sc, "t_contact_s": None,
            "piston_speed_at_contact_m_s": None, "arm_speed_at_contact_rad_s": None}
    reached = np.nonzero(profile.s >= sc)[0]
    if len(reached) == 0:
        info["note"] = (f"the profile stops {1e3 * (sc - float(np.max(profile.s))):.4g} mm short of the pipe "
                        f"({ct.pipe.name}, contact at s = {sc:.6g} m)")
        return profile, info
    i = int(reached[0])
    if i == 0:
        tc, (s_, v, a) = float(profile.t[0]), (profile.s[0], profile.sdot[0], profile.sddot[0])
    else:
        t0, t1 = float(profile.t[i - 1]), float(profile.t[i])
        if profile.motion is not None:
            lo, hi = t0, t1
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if float(profile.motion(mid)[0]) >= sc:
                    hi = mid
                else:
                    lo = mid
                if hi - lo <= 1e-15 * max(1.0, hi):
                    break
            tc = hi
            s_, v, a = (float(x) for x in profile.motion(tc))
        else:
            w = (sc - profile.s[i - 1]) / (profile.s[i] - profile.s[i - 1])
            tc = t0 + w * (t1 - t0)
            v = profile.sdot[i - 1] + w * (profile.sdot[i] - profile.sdot[i - 1])
            a = profile.sddot[i - 1] + w * (profile.sddot[i] - profile.sddot[i - 1])
        s_ = sc
    cut = P.Profile(profile.name, np.append(profile.t[:i], tc), np.append(profile.s[:i], min(s_, sc)),
                    np.append(profile.sdot[:i], v), np.append(profile.sddot[:i], a),
                    tuple(e for e in profile.events if e <= tc), profile.notes + (f"the move ends at the contact with "
                                                                                   f"{ct.pipe.name}",))
    arm = abs(float(hand.state(sc).dphi1_ds) * float(v))
    info.update(t_contact_s=float(tc), piston_speed_at_contact_m_s=float(v), arm_speed_at_contact_rad_s=arm)
    if end_arm_speed is not None:
        info["end_arm_speed_rad_s"] = float(end_arm_speed)
        info["within_end_arm_speed"] = bool(arm <= end_arm_speed)
    return cut, info


def simulate_cycle(design, profile: str = "table1", model: str = "equivalent", friction: bool = True,
                   dt: float = P.DEFAULT_DT, ramp: float = P.DEFAULT_RAMP, moment: float = 0.0, pipe=None,
                   end_arm_speed: float | None = None, tilt_deg: float = 0.0) -> list[Simulation]:
    """The three hands in the paper's order on one time axis, each starting when the one before ends
    (``tilt_deg``: the deck's heel, deg, as :func:`simulate` takes it)."""
    missing = [n for n in PAPER_ORDER if n not in design.hands]
    if missing:
        raise InputError(f"--all needs the hands {', '.join(PAPER_ORDER)}; the design lacks {', '.join(missing)}")
    runs, t0 = [], 0.0
    for name in PAPER_ORDER:
        h = design.hand(name)
        run = simulate(h, make_profile(h, profile, dt, ramp), model, friction, moment, t_offset=t0, pipe=pipe,
                       end_arm_speed=end_arm_speed, tilt_deg=tilt_deg)
        runs.append(run)
        t0 = float(run.t[-1])
    return runs


def simulate_forward(hand, force, duration: float, moment: float = 0.0, dt: float = P.DEFAULT_DT,
                     pipe=None, tilt_deg: float = 0.0) -> Simulation:
    """Forward dynamics (equivalent model) from rest at the stroke start under ``force``; with a
    ``pipe`` the claws press on it after contact (the moment column is then the user's moment plus
    the pipe's reaction on each arm); ``tilt_deg``: the deck's heel, deg (the links' weight, in the
    motion and in the energy balance, with or without a pipe)."""
    from .gravity import generalized_force

    r = forward(hand, force, duration, moment, dt, pipe=pipe, tilt_deg=tilt_deg)
    e = r.energy
    terms = {"supply_work_J": float(e["supply_work"][-1]), "cylinder_work_J": float(e["cylinder_work"][-1]),
             "moment_work_J": float(e["moment_work"][-1]),
             "kinetic_energy_change_J": float(e["kinetic_energy"][-1] - e["kinetic_energy"][0])}
    # the work the load did back on the cylinder: the supply's minus the net (both quadratures, so >= 0 up
    # to the integrator's tolerance)
    terms["returned_work_J"] = max(terms["supply_work_J"] - terms["cylinder_work_J"], 0.0)
    if r.contact is None:
        st = hand.state(np.clip(r.s, *hand.stroke), r.sdot, r.sddot, moment, tilt_deg=tilt_deg)
        return Simulation(hand, "equivalent", False, "force", r.t, st, hand.stroke, end=r.end,
                          energy_terms=terms, tilt_deg=float(tilt_deg))
    c = r.contact
    terms.update(contact_energy_J=float(c["contact_energy"][-1]), contact_loss_J=float(c["contact_loss"][-1]))
    total = moment + c["contact_moment"]
    st = hand.state(np.clip(r.s, *hand.stroke), r.sdot, r.sddot, total, tilt_deg=tilt_deg)
    extra = {"moment": total, "clamp_force": c["clamp_force"], "contact_moment": c["contact_moment"]}
    balance = c["cylinder_work"][-1] + c["moment_work"][-1] + c["gravity_work"][-1] - c["kinetic_energy"][-1] \
        - c["contact_energy"][-1] - c["contact_loss"][-1]
    info = {"pipe": c["pipe"].name, "pipe_od_m": c["pipe"].od, "s_contact_m": c["s_contact"],
            "t_contact_s": c["t_contact"], "piston_speed_at_contact_m_s": c["sdot_contact"],
            "arm_speed_at_contact_rad_s": None if c["sdot_contact"] is None
            else abs(float(hand.state(c["s_contact"]).dphi1_ds) * c["sdot_contact"]),
            "peak_clamp_force_N": float(np.max(c["clamp_force"])), "final_clamp_force_N": float(c["clamp_force"][-1]),
            "static_clamp_force_N": None,
            "cylinder_work_J": float(c["cylinder_work"][-1]), "moment_work_J": float(c["moment_work"][-1]),
            "kinetic_energy_J": float(c["kinetic_energy"][-1]), "contact_energy_J": float(c["contact_energy"][-1]),
            "contact_loss_J": float(c["contact_loss"][-1]), "energy_balance_error_J": float(balance)}
    if tilt_deg:
        info["gravity_work_J"] = float(c["gravity_work"][-1])
    # the static clamp at the final force; under a heel the links' weight adds Q_g (at the contact) to
    # the cylinder's force on s
    f = float(r.force[-1]) + (float(generalized_force(hand, c["s_contact"], tilt_deg)) if tilt_deg else 0.0)
    if moment == 0.0 and f > 0:
        from .contact.statics import clamp

        info["static_clamp_force_N"] = clamp(hand, c["pipe"], force=f).clamp_force
    return Simulation(hand, "equivalent", False, "force", r.t, st, hand.stroke, end=r.end, extra=extra,
                      contact=info, energy_terms=terms, notes=tuple(c["warnings"]), tilt_deg=float(tilt_deg))


def write_csv(runs, path, option: str = "--csv") -> None:
    """All runs into one CSV: a column ``hand``, then the columns of each run (units in the header).

    Written to a temporary file beside ``path`` and renamed: ``path`` is whole or untouched."""
    from .outdir import atomic_output

    cols = list(runs[0].columns())
    for r in runs[1:]:
        cols += [k for k in r.columns() if k not in cols]
    with atomic_output(path, option, newline="") as f:
        w = csv.writer(f)
        w.writerow(["hand"] + [f"{k} ({UNITS[k]})" for k in cols])
        for r in runs:
            c = r.columns()
            for i in range(len(r.t)):
                w.writerow([r.hand.name] + [repr(float(c[k][i])) if k in c else "" for k in cols])


def peak_force_convergence(hand, profile: str, model: str = "equivalent", dt: float = P.DEFAULT_DT) -> float:
    """Relative change of the peak force when the time step is halved."""
    a = simulate(hand, make_profile(hand, profile, dt), model).summary()["peak_force_N"]
    b = simulate(hand, make_profile(hand, profile, dt / 2), model).summary()["peak_force_N"]
    return abs(a - b) / max(abs(b), 1e-300) if math.isfinite(a) else math.inf
