"""A position controller on the drive: feedforward from the inverse model, feedback on position and speed.

At every control tick (period ``dt``, the command held in between, as a digital controller does)::

    u = clip(u_ff(s_ref, sdot_ref, sddot_ref, M) + k_s (s_ref - s) + k_v (sdot_ref - sdot), -1, 1)

``u_ff`` is the generated inverse model (``<loop>_drive_feedforward``): the force the reference
motion needs (equivalent model and seal friction) is the load, and the valve opening that passes
the reference flow ``A * sdot_ref`` through both active edges against it follows from the orifice
law.

The default gains (:func:`designed_gains`, issue 22) come from the plant linearized at mid-stroke
(:func:`pipeclamp.drive.linearize.linearize`), moving at half the speed the supply allows (at rest the
seal's stiction makes the linear plant overdamped, not representative), by this rule:

1. the speed feedback ``k_v``: the largest of 0.5, 0.25, 0.1, 0.05 times ``1 / v_max`` (v_max: the
   steady speed at full opening, the pump's flow over the bore where that is less), else 0, with
   which the inner loop is stable and its least damped pole pair no less damped than the plant's
   (:func:`speed_gain`); it closes the inner loop, ``G_i = G_s / (1 + k_v G_v)`` (G_s, G_v: the
   command's transfer functions to the rod's position and speed);
2. the position gain ``k_s`` puts the outer loop ``L = k_s G_i exp(-j w dt / 2)`` (the hold of a
   digital controller of period dt as half a period's delay) at a phase margin of 60 deg, and lower
   where that leaves less than 10 dB of gain margin (the lightly damped oil column's resonance).

:func:`loop_margins` reports the closed loop's margins and bandwidth (python-control where it is
installed, else the same numbers from the frequency response). :func:`crossover_gains` is the
earlier fixed rule (crossover ``k_s v_max`` at the least of 0.3 times the valve's bandwidth, 0.2
times the lowest omega_h and 0.25 / dt), which the C library's ``example_drive.c`` computes.
"""

from __future__ import annotations

import dataclasses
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


#: The design targets of :func:`designed_gains`.
PHASE_MARGIN_DEG = 60.0
GAIN_MARGIN_DB = 10.0


def _design_plant(plant: Plant):
    """The linear plant the gains are designed on, and the largest steady speed (m/s)."""
    from .linearize import linearize

    v_max = no_load_speed(plant, 1.0)
    if v_max <= 0:
        raise InputError(f"hand '{plant.hand.name}': the valve cannot move the rod against its seal friction")
    if plant.values["Q_pump"] > 0:
        v_max = min(v_max, plant.values["Q_pump"] / plant.values["A_bore"])
    s_mid = 0.5 * sum(plant.hand.stroke)
    return linearize(plant.hand, s_mid, sdot=0.5 * v_max), v_max


def _inner(model, k_v, w):
    gs, gv = model.frequency_response(w, "s"), model.frequency_response(w, "sdot")
    return gs / (1 + k_v * gv)


def speed_gain(model, v_max: float) -> float:
    """The largest of 0.5, 0.25, 0.1, 0.05 times 1 / v_max (else 0) with which the inner speed loop is stable
    and its least damped pole pair no less damped than the open plant's."""
    from numpy.linalg import eigvals

    def least_damping(A):
        lam = eigvals(A)
        osc = lam[np.abs(lam.imag) > 1e-9]
        return -np.max(lam.real), (np.min(-osc.real / np.abs(osc)) if osc.size else 1.0)

    _, zeta0 = least_damping(model.A)
    v = [n for n, _ in model.outputs].index("sdot")
    for f in (0.5, 0.25, 0.1, 0.05):
        k = f / v_max
        margin, zeta = least_damping(model.A - k * np.outer(model.B[:, 0], model.C[v]))
        if margin > 0 and zeta >= min(zeta0, 1.0) * (1 - 1e-9):
            return k
    return 0.0


def designed_gains(plant: Plant, dt: float) -> Gains:
    """The gains of the module docstring's rule, from the plant linearized at mid-stroke."""
    model, v_max = _design_plant(plant)
    k_v = speed_gain(model, v_max)
    w_top = min(math.pi / dt, 20 * (model.omega_h or 2 * math.pi * plant.values["bandwidth"]))
    w = np.logspace(math.log10(w_top) - 5, math.log10(w_top), 4000)
    g = _inner(model, k_v, w) * np.exp(-0.5j * w * dt)
    phase = np.unwrap(np.angle(g))
    # the phase at low frequency is -90 deg (the rod integrates the flow); the first crossings
    k_pm = k_gm = math.inf
    target = math.radians(-180.0 + PHASE_MARGIN_DEG)
    i = np.nonzero(phase <= target)[0]
    if i.size:
        k_pm = 1.0 / abs(g[i[0]])
    j = np.nonzero(phase <= -math.pi)[0]
    if j.size:
        k_gm = 10 ** (-GAIN_MARGIN_DB / 20) / abs(g[j[0]])
    k_s = min(k_pm, k_gm)
    if not math.isfinite(k_s):
        return crossover_gains(plant, dt)
    return Gains(float(k_s), k_v)


def loop_margins(plant: Plant, gains: Gains, dt: float) -> dict:
    """The position loop's gain margin (dB) and where (Hz: the phase at -180 deg), phase margin (deg) and
    the crossover (Hz: |L| = 1), and the closed loop's -3 dB bandwidth (Hz) with ``gains``, on the plant linearized as :func:`designed_gains` does:
    by python-control (``control.margin``, ``control.bandwidth``) where it is installed."""
    model, _ = _design_plant(plant)
    w = np.logspace(-1, math.log10(math.pi / dt), 6000)
    L = gains.position * _inner(model, gains.speed, w) * np.exp(-0.5j * w * dt)
    try:
        import control

        resp = control.frd(L, w)
        gm, pm, wg, wp = control.margin(resp)
        T = resp / (1 + resp)
        mag = np.abs(T.eval(w) if hasattr(T, "eval") else T(1j * w)).ravel()
        how = "python-control"
    except ImportError:
        mag = np.abs(L / (1 + L))
        ph = np.unwrap(np.angle(L))
        c = np.nonzero(np.abs(L) <= 1.0)[0]
        k = c[0] if c.size else len(w) - 1
        pm, wp = 180.0 + math.degrees(ph[k]), w[k]
        c = np.nonzero(ph <= -math.pi)[0]
        gm, wg = (1 / abs(L[c[0]]), w[c[0]]) if c.size else (math.inf, math.nan)
        how = "the frequency response"
    low = mag[0]
    below = np.nonzero(mag < low / math.sqrt(2))[0]
    bw = w[below[0]] if below.size else math.nan
    to_hz = 1 / (2 * math.pi)
    return {"gain_margin_dB": float(20 * math.log10(gm)) if gm and math.isfinite(gm) else None,
            "gain_margin_frequency_Hz": float(wg * to_hz) if math.isfinite(wg) else None,
            "phase_margin_deg": float(pm) if math.isfinite(pm) else None,
            "crossover_Hz": float(wp * to_hz) if math.isfinite(wp) else None,
            "bandwidth_Hz": float(bw * to_hz) if math.isfinite(bw) else None, "computed_by": how}


def default_gains(plant: Plant, dt: float) -> Gains:
    """The default gains: :func:`designed_gains`."""
    return designed_gains(plant, dt)


def crossover_gains(plant: Plant, dt: float) -> Gains:
    """The earlier fixed rule (see the module docstring), which ``example_drive.c`` computes in C."""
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
          settle: float = 0.0, integrator: str = "auto", tilt_deg: float = 0.0):
    """Follow ``profile`` with the position controller; a :class:`~pipeclamp.drive.run.DriveRun` with
    the reference (``s_ref``, ``sdot_ref``) and the tracking error ``s_ref - s``.

    The run starts at rest at the profile's first position (the chambers holding the load) and
    lasts the profile's duration plus ``settle`` (s); ``dt`` (s) is the control period. Between
    ticks the plant is integrated by ``integrator``: ``"c"``, the compiled C library's implicit
    step (SDIRK2, substeps of at most 0.1 ms: the method of ``pipeclamp_<hand>_drive_step``),
    ``"casadi"`` the same method in CasADi, ``"cvodes"`` CVODES (slower, to its tolerance), or
    ``"auto"`` (C where a compiler works, else CasADi). ``tilt_deg``: the deck's heel, deg (the links'
    weight, :class:`~pipeclamp.drive.plant.Plant`: in the plant and in the feedforward); the C step
    takes a moment held over each step, so a heel runs on CasADi's step (``"c"`` refuses it).
    """
    from .compiled import compiled_step

    moment = check_moment(moment)
    dt = _positive("dt", dt, "s")
    if isinstance(settle, bool) or not isinstance(settle, (int, float)) or not math.isfinite(settle) or settle < 0:
        raise InputError(f"settle: must be a finite number >= 0 s, got {settle!r}")
    if integrator not in ("auto", "c", "casadi", "cvodes"):
        raise InputError(f"integrator: must be auto, c, casadi or cvodes, got {integrator!r}")
    profile.check_stroke(hand)
    plant = Plant(hand, tilt_deg)
    if plant.tilt_deg and integrator == "c":
        raise InputError("integrator c: the compiled drive step holds the moment over each step and cannot carry the "
                         "links' weight under a heel (tilt_deg); use casadi or cvodes")
    ref = Reference(profile)
    check_run_grid(plant, ref.duration - float(ref.t[0]) + settle, dt, "the control period")
    ctl = PositionController(plant, dt, gains, moment)
    n = max(1, int(math.ceil((ref.duration - float(ref.t[0]) + settle) / dt - 1e-9)))
    t = float(ref.t[0]) + dt * np.arange(n + 1)
    s_ref, v_ref, a_ref = ref(t)
    u_ff = ctl.feedforward(s_ref, v_ref, a_ref)
    substeps = max(1, int(math.ceil(dt / SUBSTEP - 1e-9)))
    step = None
    if integrator in ("auto", "c") and not plant.tilt_deg:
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
             f"control period {dt:g} s" + ("" if gains is not None else
                                           f" (designed for {PHASE_MARGIN_DEG:g} deg of phase margin, at least "
                                           f"{GAIN_MARGIN_DB:g} dB of gain margin)"),)
    try:
        lm = loop_margins(plant, ctl.gains, dt)
    except InputError:
        lm = None
    if lm is not None:
        def num(x, fmt, unit):
            return "none" if x is None else f"{x:{fmt}} {unit}"

        notes += (f"position loop (linearized at mid-stroke, {lm['computed_by']}): gain margin "
                  f"{num(lm['gain_margin_dB'], '.3g', 'dB')} at {num(lm['gain_margin_frequency_Hz'], '.4g', 'Hz')}, "
                  f"phase margin {num(lm['phase_margin_deg'], '.3g', 'deg')} at the crossover "
                  f"{num(lm['crossover_Hz'], '.4g', 'Hz')}; closed-loop bandwidth {num(lm['bandwidth_Hz'], '.4g', 'Hz')}",)
    run = finish_run(plant, f"track:{profile.name}", t, X, U, I, moment, reference, notes)
    return run if lm is None else dataclasses.replace(run, position_loop=lm)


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
