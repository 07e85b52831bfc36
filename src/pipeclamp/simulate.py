"""Work-cycle simulation: a hand following a motion profile (inverse dynamics), or driven by a force.

:func:`simulate` evaluates a profile (:mod:`pipeclamp.profiles`) through the equivalent or the
multibody model at every time step; :func:`simulate_cycle` runs the three hands one after the
other on one time axis, in the paper's order (positioning, adjusting, master);
:func:`simulate_forward` integrates the equivalent model under a given force
(:mod:`pipeclamp.forward`). Each result has equal-length arrays (:meth:`Simulation.columns`) and
a :meth:`Simulation.summary`: stroke reached, whether the rod returns to its start, the peak force,
the peak reaction at each joint, the energy used.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np

from . import profiles as P
from .errors import InputError
from .forward import forward

#: The paper's order of the clamping sequence.
PAPER_ORDER = ("positioning", "adjusting", "master")
#: Column units.
UNITS = {
    "t": "s", "s": "m", "sdot": "m/s", "sddot": "m/s^2", "phi1": "rad", "phi2": "rad", "dphi1": "rad/s",
    "dphi2": "rad/s", "ddphi1": "rad/s^2", "ddphi2": "rad/s^2", "force": "N",
    "reaction_pivot": "N", "reaction_arm_coupler": "N", "reaction_coupler_rod": "N", "reaction_rod_guide": "N",
    "friction_power": "W",
}
#: Tolerance for "the rod returns to its start", m.
RETURN_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Simulation:
    """One hand's run: time grid, piston motion, kinematics, force (and reactions for multibody)."""

    hand: str
    model: str
    friction: bool
    source: str  # profile name, or "force"
    t: np.ndarray
    state: object  # HandState or MultibodyState of arrays
    stroke: tuple[float, float]
    events: tuple[float, ...] = ()
    notes: tuple[str, ...] = field(default=())
    end: str = ""

    def columns(self) -> dict[str, np.ndarray]:
        st = self.state
        cols = {"t": self.t}
        for k in ("s", "sdot", "sddot", "phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force"):
            cols[k] = np.asarray(getattr(st, k), dtype=float)
        if hasattr(st, "reactions"):
            for k in st.reactions._fields:
                cols[f"reaction_{k}"] = np.asarray(getattr(st.reactions, k), dtype=float)
            cols["friction_power"] = np.asarray(st.friction_power, dtype=float)
        return cols

    def summary(self) -> dict:
        c = self.columns()
        s0, s1 = self.stroke
        power = c["force"] * c["sdot"]
        i = int(np.argmax(np.abs(c["force"])))
        out = {
            "hand": self.hand,
            "model": self.model,
            "friction": self.friction if self.model == "multibody" else None,
            "source": self.source,
            "duration_s": float(self.t[-1] - self.t[0]),
            "stroke_reached_m": float(np.max(c["s"]) - s0),
            "stroke_length_m": float(s1 - s0),
            "returns_to_start": bool(abs(c["s"][-1] - c["s"][0]) <= RETURN_TOLERANCE),
            "end_offset_m": float(c["s"][-1] - c["s"][0]),
            "peak_force_N": float(abs(c["force"][i])),
            "peak_force_time_s": float(self.t[i]),
            "energy_used_J": _integral(np.maximum(power, 0.0), self.t),
            "net_work_J": _integral(power, self.t),
            "notes": list(self.notes),
        }
        if self.events:
            out["notes"].append(
                "the speed jumps at t = " + ", ".join(f"{e:g}" for e in self.events)
                + " s: the force there is an impulse, which the sampled force does not hold"
            )
        if "friction_power" in c:
            out["peak_reactions_N"] = {k[len("reaction_"):]: float(np.max(c[k])) for k in c if k.startswith("reaction_")}
            out["friction_loss_J"] = -_integral(c["friction_power"], self.t)
        if self.end:
            out["end"] = self.end
            out["end_time_s"] = float(self.t[-1])
        return out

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


def make_profile(hand, name: str, dt: float = P.DEFAULT_DT, ramp: float = P.DEFAULT_RAMP) -> P.Profile:
    """A named profile: ``table1``, ``table1-smooth`` (STEP ramps) or ``table1-smooth5`` (STEP5)."""
    if name == "table1":
        return P.table1(hand, dt)
    if name == "table1-smooth":
        return P.table1_smooth(hand, ramp, "step", dt)
    if name == "table1-smooth5":
        return P.table1_smooth(hand, ramp, "step5", dt)
    raise InputError(f"profile: must be table1, table1-smooth or table1-smooth5, got {name!r}")


def simulate(hand, profile: P.Profile, model: str = "equivalent", friction: bool = True, moment: float = 0.0,
             t_offset: float = 0.0) -> Simulation:
    """Inverse dynamics along ``profile``: the force (and reactions) needed at every time step."""
    profile.check_stroke(hand)
    st = hand.state(profile.s, profile.sdot, profile.sddot, moment, model=model, friction=friction)
    return Simulation(hand.name, model, friction, profile.name, profile.t + t_offset, st, hand.stroke,
                      tuple(e + t_offset for e in profile.events), profile.notes)


def simulate_cycle(design, profile: str = "table1", model: str = "equivalent", friction: bool = True,
                   dt: float = P.DEFAULT_DT, ramp: float = P.DEFAULT_RAMP, moment: float = 0.0) -> list[Simulation]:
    """The three hands in the paper's order on one time axis, each starting when the one before ends."""
    missing = [n for n in PAPER_ORDER if n not in design.hands]
    if missing:
        raise InputError(f"--all needs the hands {', '.join(PAPER_ORDER)}; the design lacks {', '.join(missing)}")
    runs, t0 = [], 0.0
    for name in PAPER_ORDER:
        h = design.hand(name)
        run = simulate(h, make_profile(h, profile, dt, ramp), model, friction, moment, t_offset=t0)
        runs.append(run)
        t0 = float(run.t[-1])
    return runs


def simulate_forward(hand, force, duration: float, moment: float = 0.0, dt: float = P.DEFAULT_DT) -> Simulation:
    """Forward dynamics (equivalent model) from rest at the stroke start under ``force``."""
    r = forward(hand, force, duration, moment, dt)
    st = hand.state(np.clip(r.s, *hand.stroke), r.sdot, r.sddot, moment)
    return Simulation(hand.name, "equivalent", False, "force", r.t, st, hand.stroke, end=r.end)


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
                w.writerow([r.hand] + [repr(float(c[k][i])) if k in c else "" for k in cols])


def peak_force_convergence(hand, profile: str, model: str = "equivalent", dt: float = P.DEFAULT_DT) -> float:
    """Relative change of the peak force when the time step is halved."""
    a = simulate(hand, make_profile(hand, profile, dt), model).summary()["peak_force_N"]
    b = simulate(hand, make_profile(hand, profile, dt / 2), model).summary()["peak_force_N"]
    return abs(a - b) / max(abs(b), 1e-300) if math.isfinite(a) else math.inf
