"""A position controller on the drive: feedforward from the inverse model, feedback on position and speed.

At every control tick (period ``dt``, the command held in between, as a digital controller does)::

    u = clip(u_ff(s_ref, sdot_ref, sddot_ref, M) + k_s (s_ref - s) + k_v (sdot_ref - sdot), -1, 1)

``u_ff`` is the generated inverse model (``<loop>_drive_feedforward``): the force the reference
motion needs (equivalent model and seal friction) is the load, and the valve opening that passes
the reference flow ``A * sdot_ref`` through both active edges against it follows from the orifice
law. The default gains put the position loop's crossover ``k_s * v_max`` (v_max: the no-load
speed at full opening) at the smallest of 0.3 times the valve's bandwidth, 0.2 times the lowest
hydraulic natural frequency (on 401 points of the stroke) and 0.25 / dt; ``k_v = 0.5 / v_max``. The same controller is written
in C against the generated header in ``example_drive.c``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GeneratedCodeError, InputError
from ..profiles import Profile, from_csv, sampled_profile
from .plant import INTEGRALS, Plant
from ..integration import guarded
from .run import _positive, check_moment, check_run_grid, finish_run, no_load_speed


@dataclass(frozen=True)
class Gains:
    """Feedback gains: ``position`` (1/m: command per m of position error), ``speed`` (s/m)."""

    position: float
    speed: float


def default_gains(plant: Plant, dt: float) -> Gains:
    """The default gains (see the module docstring)."""
    v_max = no_load_speed(plant, 1.0)
    if v_max <= 0:
        raise InputError(f"hand '{plant.hand.name}': the valve cannot move the rod against its seal friction")
    w_valve = 2 * math.pi * plant.values["bandwidth"]
    w_h = float(np.min(plant.omega_h(np.linspace(*plant.hand.stroke, 401))))
    crossover = min(0.3 * w_valve, 0.2 * w_h, 0.25 / dt)
    return Gains(crossover / v_max, 0.5 / v_max)


class Reference:
    """A reference motion s(t), sdot(t), sddot(t): a profile's closed form where it has one, else a
    cubic Hermite interpolation of its samples of s and sdot (exact for motions of constant
    acceleration or jerk between samples, as the optimizer's); held at rest at its end."""

    def __init__(self, profile: Profile):
        self.profile = profile
        self.t = np.asarray(profile.t, dtype=float)
        self.s = np.asarray(profile.s, dtype=float)
        self.v = np.asarray(profile.sdot, dtype=float)

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def __call__(self, tt):
        tt = np.asarray(tt, dtype=float)
        inside = tt <= self.t[-1]
        tc = np.clip(tt, self.t[0], self.t[-1])
        if self.profile.motion is not None:
            s, v, a = (np.broadcast_to(np.asarray(x, dtype=float), tt.shape).copy() for x in self.profile.motion(tc))
        else:
            i = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2)
            h = self.t[i + 1] - self.t[i]
            x = (tc - self.t[i]) / h
            s0, s1, v0, v1 = self.s[i], self.s[i + 1], self.v[i] * h, self.v[i + 1] * h
            s = (2 * x**3 - 3 * x**2 + 1) * s0 + (x**3 - 2 * x**2 + x) * v0 + (-2 * x**3 + 3 * x**2) * s1 + (x**3 - x**2) * v1
            v = ((6 * x**2 - 6 * x) * s0 + (3 * x**2 - 4 * x + 1) * v0 + (-6 * x**2 + 6 * x) * s1 + (3 * x**2 - 2 * x) * v1) / h
            a = ((12 * x - 6) * s0 + (6 * x - 4) * v0 + (-12 * x + 6) * s1 + (6 * x - 2) * v1) / h**2
        v = np.where(inside, v, 0.0)
        a = np.where(inside, a, 0.0)
        return s, v, a


class PositionController:
    """The controller of the module docstring for one plant, period ``dt`` (s)."""

    def __init__(self, plant: Plant, dt: float, gains: Gains | None = None, moment: float = 0.0):
        self.plant = plant
        self.dt = dt
        self.gains = gains or default_gains(plant, dt)
        self.moment = moment

    def feedforward(self, s_ref, v_ref, a_ref) -> np.ndarray:
        return self.plant.feedforward(np.clip(s_ref, *self.plant.hand.stroke), v_ref, a_ref, self.moment)["u"]

    def command(self, u_ff: float, s_ref: float, v_ref: float, s: float, v: float) -> float:
        g = self.gains
        return float(min(1.0, max(-1.0, u_ff + g.position * (s_ref - s) + g.speed * (v_ref - v))))


#: Substeps of the plant's implicit step per control period (a substep of 0.1 ms at 1 kHz).
SUBSTEP = 1e-4


def track(hand, profile: Profile, moment: float = 0.0, dt: float = 1e-3, gains: Gains | None = None,
          settle: float = 0.0, integrator: str = "auto"):
    """Follow ``profile`` with the position controller; a :class:`~pipeclamp.drive.run.DriveRun` with
    the reference (``s_ref``, ``sdot_ref``) and the tracking error ``s_ref - s``.

    The run starts at rest at the profile's first position (the chambers holding the load) and
    lasts the profile's duration plus ``settle`` (s); ``dt`` (s) is the control period. Between
    ticks the plant is integrated by ``integrator``: ``"c"``, the compiled C library's implicit
    step (SDIRK2, substeps of at most 0.1 ms: the method of ``pipeclamp_<hand>_drive_step``),
    ``"casadi"`` the same method in CasADi, ``"cvodes"`` CVODES (slower, to its tolerance), or
    ``"auto"`` (C where a compiler works, else CasADi).
    """
    from .compiled import compiled_step

    moment = check_moment(moment)
    dt = _positive("dt", dt, "s")
    if isinstance(settle, bool) or not isinstance(settle, (int, float)) or not math.isfinite(settle) or settle < 0:
        raise InputError(f"settle: must be a finite number >= 0 s, got {settle!r}")
    if integrator not in ("auto", "c", "casadi", "cvodes"):
        raise InputError(f"integrator: must be auto, c, casadi or cvodes, got {integrator!r}")
    profile.check_stroke(hand)
    plant = Plant(hand)
    ref = Reference(profile)
    check_run_grid(plant, ref.duration - float(ref.t[0]) + settle, dt, "the control period")
    ctl = PositionController(plant, dt, gains, moment)
    n = max(1, int(math.ceil((ref.duration - float(ref.t[0]) + settle) / dt - 1e-9)))
    t = float(ref.t[0]) + dt * np.arange(n + 1)
    s_ref, v_ref, a_ref = ref(t)
    u_ff = ctl.feedforward(s_ref, v_ref, a_ref)
    substeps = max(1, int(math.ceil(dt / SUBSTEP - 1e-9)))
    step = None
    if integrator in ("auto", "c"):
        step = compiled_step(plant, dt, substeps)
        if step is None and integrator == "c":
            raise InputError("integrator c: no compiled C library of the drive (no C compiler, or PIPECLAMP_BACKEND=casadi)")
    if step is None and integrator != "cvodes":
        fn = plant.implicit_step(dt, substeps)

        def step(x, q, u, m):
            r = fn(x=x, integrals=q, u=u, moment=m)
            return np.asarray(r["x_next"]).ravel(), np.asarray(r["integrals_next"]).ravel()
    elif integrator == "cvodes":
        integ = guarded(plant.integrator(dt, key="zoh"), f"hand '{hand.name}': the drive's integrator (CVODES)")

        def step(x, q, u, m):
            return plant.unpack(np.asarray(integ(x0=plant.pack(x, q), p=[u, m])["xf"]).ravel())
    x = plant.initial_state(float(np.clip(s_ref[0], *hand.stroke)), moment)
    q = np.zeros(len(INTEGRALS))
    X = np.empty((n + 1, len(x)))
    I = np.empty((n + 1, len(INTEGRALS)))
    U = np.empty(n + 1)
    for k in range(n + 1):
        X[k], I[k] = x, q
        U[k] = ctl.command(u_ff[k], s_ref[k], v_ref[k], x[0], x[1])
        if k == n:
            break
        try:
            x, q = step(x, q, U[k], moment)
        except (RuntimeError, GeneratedCodeError) as exc:
            raise InputError(f"hand '{hand.name}': the drive's integrator failed at t = {t[k]:.6g} s "
                             f"({str(exc).splitlines()[0]})") from None
        if not np.all(np.isfinite(x)):
            raise InputError(f"hand '{hand.name}': the drive's integrator failed at t = {t[k]:.6g} s (not finite)")
    reference = {"s": s_ref, "sdot": v_ref, "sddot": a_ref, "u_ff": u_ff}
    notes = (f"gains: {ctl.gains.position:.6g} 1/m on position, {ctl.gains.speed:.6g} s/m on speed; "
             f"control period {dt:g} s",)
    return finish_run(plant, f"track:{profile.name}", t, X, U, I, moment, reference, notes)


def track_profile(hand, name: str, dt: float = 1e-3, ramp: float = 0.05) -> Profile:
    """A profile to track by name: ``table1``, ``table1-smooth``, ``table1-smooth5``, ``optimal`` (the
    minimum-time move over the stroke under the default limits), or a file: ``*.csv`` (columns t,
    s and optionally sdot, sddot) or ``*.json`` (the output of ``pipeclamp optimize --json``)."""
    from ..simulate import make_profile

    if name in ("table1", "table1-smooth", "table1-smooth5"):
        return make_profile(hand, name, dt, ramp)
    if name == "optimal":
        move = hand.optimize("time")
        if move.status != "optimal":
            raise InputError(f"--track optimal: the minimum-time move of hand '{hand.name}' is {move.status}: {move.message}")
        return _move_profile(hand, "optimal", move.t, move.s, move.sdot, move.sddot)
    p = Path(name)
    if p.suffix.lower() == ".csv":
        return from_csv(hand, p)
    if p.suffix.lower() == ".json":
        from ..infile import read_text

        text = read_text(p, "--track", 64 << 20, noun="a track file")  # a regular file only, never a FIFO or a device
        try:
            d = json.loads(text)
        except (ValueError, RecursionError):
            raise InputError(f"--track {name!r}: not a JSON file") from None
        if not isinstance(d, dict) or not all(k in d for k in ("t", "s", "sdot")):
            raise InputError(f"--track {name!r}: needs a JSON object with arrays t (s), s (m), sdot (m/s), "
                             "as `pipeclamp optimize --json` writes")
        # validated as the same motion in a CSV file is (finite, t from 0 and increasing, s inside the stroke)
        prof = sampled_profile(hand, f"json:{p.name}", d["t"], d["s"], d["sdot"], None, f"--track {name!r}")
        return _move_profile(hand, prof.name, prof.t, prof.s, prof.sdot, np.gradient(prof.sdot, prof.t))
    raise InputError(f"--track: must be table1, table1-smooth, table1-smooth5, optimal, or a .csv or .json file, "
                     f"got {name!r}")


def _move_profile(hand, name, t, s, v, a) -> Profile:
    s = np.clip(np.asarray(s, dtype=float), *hand.stroke)
    return Profile(name, np.asarray(t, dtype=float), s, np.asarray(v, dtype=float), np.asarray(a, dtype=float)).check_stroke(hand)
