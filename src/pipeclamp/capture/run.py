"""The capture run: the stand, the hands in their order, events, and what came of it.

:func:`capture` integrates the system of :mod:`.model` with CVODES (BDF of order <= 2, A-stable,
for the stiff contacts) over output steps of ``dt`` s, :data:`CHUNK` of them in one call (the
integration goes on from the chunk's last state where no hand starts within it). The sequence (``sequence``: a list of
:class:`Step`) starts each hand at a time or at an event of the hand before it, detected at the
end of an output step (so to within ``dt``):

* ``contact``: a face of that hand touches the pipe;
* ``centred``: the pipe's axis lies within ``centre_tolerance`` m of that hand's centre (its
  ``pipe_center``) in its plane, with a face in contact;
* ``stopped``: that hand's rod has come to rest (|s'| < ``STOP_SPEED`` for ``STOP_HOLD`` s; a rod
  stopped for a moment by an impact has not) after it started and touched the pipe (or reached
  its stroke end).

The pipe is captured when, at the end, it is centred within the tolerance in every hand's plane
and the last hand's clamping force (the sum of its claws' normal forces) is within
``CLAMP_TOLERANCE`` of its static clamp (:func:`pipeclamp.contact.statics.clamp`; :func:`reference_clamp`:
the pipe seated on both faces of a V-block, its centre free along the line as the hanging stand's is,
else with ``pipe_fixed`` or a claw that has no seat the pipe's centre fixed) at the pressure that holds its bore at the end (:func:`clamping_pressure`: the valve drive's
supply dead-headed, its compensator's setting less the droop; the force drive's supply pressure); the time to clamp is the first
instant from which that holds to the end.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .. import pipes as _pipes
from ..design.schema import PAPER_ORDER
from ..errors import InputError
from ..integration import OPTIONS, guarded
from . import stand as _stand
from .claws import HandPlane
from .model import DRIVES, NEVER, build

#: Events that start the next hand.
EVENTS = ("contact", "centred", "stopped")
#: A rod slower than this for STOP_HOLD s has stopped, m/s and s.
STOP_SPEED = 1e-3
STOP_HOLD = 0.05
#: Tolerance of the final clamping force against the static clamp.
CLAMP_TOLERANCE = 0.02
#: Default centring tolerance, m.
CENTRE_TOLERANCE = 2e-3
#: Default heights of the hands below the elevator: their distance above the stand's lower end, m.
DEFAULT_CLEARANCE = {"adjusting": 3.0, "positioning": 3.6, "master": 4.2}
#: A hand not named above: this far above the stand's lower end, m.
OTHER_CLEARANCE = 4.0
#: Output step, s; the time the run goes on after the last hand has stopped, s; the longest run, s.
DT = 2e-3
SETTLE = 0.3
MAX_DURATION = 30.0
#: The fastest starting speed of the stand, m/s (a stand swinging from the elevator moves far slower).
MAX_SPEED = 10.0
#: Tolerances of the integrator.
RTOL, ATOL = 1e-9, 1e-11
#: Output steps integrated in one call of CVODES, without restarting it between them (a restart at every step
#: took 1.7 times as long); a chunk is cut short where an event starts a hand.
CHUNK = 50


@dataclass(frozen=True)
class Step:
    """One hand of the sequence: it starts at ``time`` s, or at ``event`` of the hand before it."""

    hand: str
    event: str | None = None
    time: float | None = None

    def describe(self) -> str:
        return f"{self.hand} at t = {self.time:g} s" if self.time is not None else f"{self.hand} at the previous hand's {self.event}"


def clamping_pressure(hand, drive: str) -> float:
    """The pressure (Pa) on the bore of ``hand`` once it has clamped and its rod stopped: the valve
    drive's supply dead-headed (:meth:`pipeclamp.drive.Plant.dead_head_pressure`: the compensator's
    setting, or the design's supply pressure, less the compensator's droop), the force drive's the
    hand's supply pressure (:func:`pipeclamp.contact.statics.cylinder_force`)."""
    if drive == "valve":
        from ..drive import Plant

        return Plant(hand).dead_head_pressure()
    from ..contact.statics import cylinder_force

    return cylinder_force(hand)[1]


def reference_clamp(hand, pipe, pressure: float, fixed: bool):
    """The static clamp (:class:`pipeclamp.contact.statics.Clamp`) the run's final clamping force is
    judged against: a pipe free to move (``fixed`` False) seated on both faces of ``hand``'s V-blocks
    (``seated=True``, where the free stand settles: the fixed-centre clamp of a V that touches it by
    one face at ``pipe_center`` is 10-20 % off it); the pipe's centre fixed with ``fixed``, a pad or a
    roller, or where the V has no seat for it within the stroke."""
    from ..errors import InfeasibleError

    if not fixed and hand.claw is not None and hand.claw.kind == "v_block":
        try:
            return hand.clamp(pipe, pressure=pressure, seated=True)
        except InfeasibleError:
            pass
    return hand.clamp(pipe, pressure=pressure)


def parse_sequence(text, hands) -> list[Step]:
    """``adjusting,positioning,master`` (each after the previous one has stopped; the first at 0 s),
    an item ``NAME@EVENT`` (contact, centred, stopped) or ``NAME@T`` (s); ``none``: no hand moves."""
    if text is None:
        text = ",".join(h for h in PAPER_ORDER if h in hands)
    text = str(text).strip()
    if text == "none":
        return []
    out = []
    for k, item in enumerate(x.strip() for x in text.split(",")):
        m = re.fullmatch(r"([^@\s]+)(?:@(\S+))?", item)
        if not m:
            raise InputError(f"sequence: {item!r} is not NAME or NAME@EVENT or NAME@T (events: {', '.join(EVENTS)})")
        name, when = m.group(1), m.group(2)
        if name not in hands:
            raise InputError(f"sequence: no hand {name!r} in the design (hands: {', '.join(hands)})")
        if name in [s.hand for s in out]:
            raise InputError(f"sequence: hand {name!r} named twice")
        if when is None:
            out.append(Step(name, None, 0.0) if k == 0 else Step(name, "stopped"))
        elif when in EVENTS:
            if k == 0:
                raise InputError(f"sequence: the first hand ({name}) has no hand before it; give a time, {name}@0")
            out.append(Step(name, when))
        else:
            try:
                t = float(when)
            except ValueError:
                raise InputError(f"sequence: {when!r} is neither an event ({', '.join(EVENTS)}) nor a time in s") from None
            if not (math.isfinite(t) and 0 <= t <= MAX_DURATION):
                raise InputError(f"sequence: the start time of {name} must be a number from 0 to {MAX_DURATION:g} s "
                                 f"(the longest run), got {when}")
            out.append(Step(name, None, t))
    return out


def hand_height(hand, stand_length: float) -> float:
    """The hand's height below the elevator, m: the design's ``height`` where it gives one, else
    :data:`DEFAULT_CLEARANCE` above the stand's lower end."""
    h = getattr(hand, "height", None)
    if h is None:
        h = stand_length - DEFAULT_CLEARANCE.get(hand.name, OTHER_CLEARANCE)
    if not 0 < h <= stand_length:
        raise InputError(f"hand '{hand.name}': its height {h:g} m below the elevator is not on the stand "
                         f"(0 to {stand_length:g} m)")
    return float(h)


def _pair(v, name):
    if v is None:
        return (0.0, 0.0)
    try:
        a, b = (float(x) for x in v)
    except (TypeError, ValueError):
        raise InputError(f"{name}: give two numbers X,Y") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"{name}: must be finite numbers, got {a!r}, {b!r}")
    return (a, b)


@dataclass
class CaptureResult:
    """A capture run's time series and summary (SI units; see :meth:`as_dict`)."""

    pipe: str
    hands: list
    sequence: list
    t: np.ndarray
    series: dict
    starts: dict
    events: dict
    stand: object
    static_clamp: float | None
    centre_tolerance: float
    drive: str
    fixed: bool
    energy: dict = field(default_factory=dict)
    heights: dict = field(default_factory=dict)
    energy_series: dict = field(default_factory=dict)
    #: each supply's account (:func:`supply_reports`; the valve drive only)
    supplies: list = field(default_factory=list)
    #: per hand, the pipe's centre in its loop frame at each output time, (n, 2) m (HandPlane.to_loop)
    loop_positions: dict = field(default_factory=dict)
    #: the pressure of :attr:`static_clamp` on the bore, Pa (:func:`clamping_pressure`)
    static_clamp_pressure: float | None = None

    def centring_error(self, name: str) -> np.ndarray:
        X = self.series[f"{name}:X"]
        return np.hypot(X[:, 0], X[:, 1])

    def summary(self) -> dict:
        t = self.t
        last = self.sequence[-1].hand if self.sequence else None
        centred = np.all([self.centring_error(h) <= self.centre_tolerance for h in self.hands], axis=0)
        clamp = None
        ok = np.zeros(len(t), dtype=bool)
        if last is not None:
            clamp = np.sum(self.series[f"{last}:claw_normal"], axis=1)
            ok = centred & (np.abs(clamp - self.static_clamp) <= CLAMP_TOLERANCE * self.static_clamp)
        captured = bool(ok[-1]) if len(ok) else False
        t_clamp = None
        if captured:
            bad = np.nonzero(~ok)[0]
            t_clamp = float(t[bad[-1] + 1]) if len(bad) else float(t[0])
        per_hand = {}
        for h in self.hands:
            cn = self.series[f"{h}:claw_normal"]
            claws = []
            for j in range(cn.shape[1]):
                i = int(np.argmax(cn[:, j]))
                claws.append({"peak_contact_force_N": float(cn[i, j]), "peak_time_s": float(t[i])})
            ev = self.events.get(h, {})
            d = {"height_m": self.heights[h], "start_s": self.starts.get(h), "claws": claws,
                 "final_centring_error_m": float(self.centring_error(h)[-1]),
                 **{f"{k}_s": ev.get(k) for k in EVENTS}}
            if f"{h}:p_bore" in self.series:
                d["peak_pressure_bore_Pa"] = float(np.max(self.series[f"{h}:p_bore"]))
                d["peak_pressure_annulus_Pa"] = float(np.max(self.series[f"{h}:p_annulus"]))
            per_hand[h] = d
        return {"captured": captured, "time_to_clamp_s": t_clamp, "reason": self._reason(captured, last, clamp),
                "final_clamp_force_N": None if clamp is None else float(clamp[-1]),
                "static_clamp_force_N": self.static_clamp, "static_clamp_pressure_Pa": self.static_clamp_pressure,
                "clamping_hand": last, "hands": per_hand}

    def _reason(self, captured: bool, last, clamp) -> str | None:
        """Why the pipe is not captured, in one line (None where it is): the first hand it is not centred in,
        else the clamping force's distance from the static clamp."""
        if captured:
            return None
        if last is None:
            return "no hand clamps (sequence none)"
        for h in self.hands:
            e = float(self.centring_error(h)[-1])
            if e > self.centre_tolerance:
                return (f"not centred in hand '{h}': {e * 1e3:.4g} mm from its centre at the end (tolerance "
                        f"{self.centre_tolerance * 1e3:.4g} mm)")
        dev = abs(float(clamp[-1]) / self.static_clamp - 1)
        return (f"hand '{last}' clamps with {float(clamp[-1]) / 1e3:.4g} kN at the end, {100 * dev:.3g} % from its static "
                f"clamp of {self.static_clamp / 1e3:.4g} kN at {self.static_clamp_pressure / 1e6:.6g} MPa (tolerance {100 * CLAMP_TOLERANCE:g} %)")

    def as_dict(self) -> dict:
        sm = self.summary()
        return {
            "pipe": self.pipe, "drive": self.drive, "pipe_fixed": self.fixed,
            "stand_length_m": self.stand.length, "stand_mass_kg": self.stand.mass,
            "sequence": [s.describe() for s in self.sequence],
            "centre_tolerance_m": self.centre_tolerance, **sm,
            "cylinder_work_J": self.energy["cylinder_work_J"], "gravity_work_J": self.energy["gravity_work_J"],
            "energy_residual_J": self.energy["residual_J"], "energy": self.energy,
            "supplies": self.supplies, "t_s": self.t.tolist(),
        } | {"hands": {h: {**sm["hands"][h], "pipe_position_m": self.series[f"{h}:X"].tolist(),
                           "centring_error_m": self.centring_error(h).tolist(),
                           **({"pipe_position_loop_m": self.loop_positions[h].tolist()} if h in self.loop_positions
                              else {})} for h in self.hands}}


def capture(design, pipe="5in", offset=None, velocity=None, sequence=None, stand_length: float = _pipes.STAND_LENGTH,
            centre_tolerance: float = CENTRE_TOLERANCE, duration: float | None = None, drive: str = "valve",
            fixed: bool = False, friction: bool = True, dt: float = DT, hands=None, mass_scale: float = 1.0,
            progress=None) -> CaptureResult:
    """Catch, centre and clamp a hanging stand (module docstring). ``offset``/``velocity``: the stand's
    axis at the hands' mean height, (X, Y) m and m/s in the hands' frame; ``hands``: the hands in the
    capture (default every hand of the sequence, or every hand with a claw for ``sequence="none"``)."""
    if drive not in DRIVES:
        raise InputError(f"drive: must be one of {', '.join(DRIVES)}, got {drive!r}")
    names = [h.name for h in design if h.claw is not None]
    steps = parse_sequence(sequence, names)
    if hands is None:
        hands = [s.hand for s in steps] if steps else names
    for s in steps:
        if s.hand not in hands:
            raise InputError(f"sequence: hand {s.hand!r} is not in the capture")
    if not hands:
        raise InputError("capture: no hand with a claw in the design")
    if not (isinstance(centre_tolerance, (int, float)) and math.isfinite(centre_tolerance) and centre_tolerance > 0):
        raise InputError(f"centre_tolerance: must be a number > 0 m, got {centre_tolerance!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 1e-5 <= dt <= 0.1):
        raise InputError(f"dt: must be a number from 1e-5 to 0.1 s, got {dt!r}")
    if not steps and duration is None:
        raise InputError("duration: give it with sequence none (the stand swings with every hand open), in s")
    if duration is not None and not (isinstance(duration, (int, float)) and math.isfinite(duration)
                                     and 0 < duration <= MAX_DURATION):
        raise InputError(f"duration: must be a number in (0, {MAX_DURATION:g}] s, got {duration!r}")
    st = _stand.make_stand(pipe, stand_length, mass_scale)
    hs = [design.hand(n) for n in hands]
    planes = [HandPlane(h, hand_height(h, st.length)) for h in hs]
    for h in hs:  # the pipe must fit the open claws (else there is no capture to speak of)
        h.contact(st.pipe)
    off, vel = _pair(offset, "offset"), _pair(velocity, "velocity")
    if math.hypot(*vel) > MAX_SPEED:
        raise InputError(f"velocity: the stand's starting speed must be at most {MAX_SPEED:g} m/s, got "
                         f"{math.hypot(*vel):.6g} m/s")
    href = float(np.mean([p.height for p in planes]))
    q0, qd0 = _stand.initial_angles(off, vel, href)
    if fixed:
        qd0 = [0.0, 0.0, 0.0]
    ode, out_fn, models, sizes = build(st, planes, drive, fixed, friction)
    z0 = np.concatenate([q0, qd0, *[m.x0 for m in models], *[s.initial_state(_drawn_at_rest(models, k)) for k, s in enumerate(sizes["supplies"])],
                         np.zeros(sizes["n_int"])])
    # the right-hand side as one SX expression (CVODES' Jacobians then SX too: twice as fast as an MX call of it)
    zs = ca.SX.sym("z", sizes["nz"])
    tl = ca.SX.sym("tl")
    par = ca.SX.sym("p", 1 + len(models))
    dae = {"x": zs, "t": tl, "p": par, "ode": ode(zs, par[0] + tl, par[1:])}
    opts = {**OPTIONS, "reltol": RTOL, "abstol": ATOL, "max_num_steps": 200000, "max_multistep_order": 2}
    n = int(math.ceil((MAX_DURATION if duration is None else duration) / dt - 1e-9))
    size = min(CHUNK, n)  # a short run in one chunk of its own length
    grid = [dt * (j + 1) for j in range(size)]
    integ = guarded(ca.integrator("capture", "cvodes", dae, 0.0, grid, opts), "the capture's integrator (CVODES)",
                    "check the design's masses, the contact's stiffness and the stand's starting state for physically "
                    "sensible values")
    out_chunk = out_fn.map(size)
    first = dict(zip(out_fn.name_out(), (np.asarray(v).ravel() for v in out_fn(z0, 0.0, np.full(len(models), NEVER)))))
    for m in models:
        gap = float(np.min(first[f"{m.plane.hand.name}:contact"]))
        if gap < 0:
            raise InputError(f"offset: the stand overlaps the open claws of hand '{m.plane.hand.name}' by "
                             f"{-gap * 1e3:.4g} mm at the start; start it where it fits between them")
    index = {m.plane.hand.name: i for i, m in enumerate(models)}
    starts = {s.hand: s.time for s in steps if s.time is not None}
    events: dict = {h: {} for h in hands}
    tmax = MAX_DURATION if duration is None else duration
    ts, Z = [0.0], [z0]
    t = 0.0
    stopped_since = None
    slow_since: dict = {}
    k, done, chunk = 0, False, None
    while k < n and not done:
        if chunk is None:  # CHUNK output steps from step k in one call, cut short where a hand starts
            tstart = np.full(len(models), NEVER)
            for name, t0 in starts.items():
                tstart[index[name]] = t0
            Zc = np.asarray(integ(x0=Z[-1], p=np.concatenate([[t], tstart]))["xf"]).reshape(sizes["nz"], size)
            tc = t + np.array(grid)
            oc = [np.asarray(v) for v in out_chunk(Zc, tc.reshape(1, -1), ca.repmat(ca.DM(tstart), 1, size))]
            chunk = 0
        j = chunk
        zf = Zc[:, j]
        t = (k + 1) * dt
        k += 1
        chunk = j + 1 if j + 1 < size else None
        ts.append(t)
        Z.append(zf)
        vals = dict(zip(out_fn.name_out(), (v[:, j] for v in oc)))
        for h in hands:
            ev = events[h]
            started = h in starts and t >= starts[h]
            if "contact" not in ev and np.min(vals[f"{h}:contact"]) <= 0:
                ev["contact"] = t
            if "contact" in ev and "centred" not in ev and math.hypot(*vals[f"{h}:X"]) <= centre_tolerance:
                ev["centred"] = t
            at_end = vals[f"{h}:s"][0] >= design.hand(h).stroke[1] - 1e-6
            slow = started and ("contact" in ev or at_end) and abs(vals[f"{h}:sdot"][0]) < STOP_SPEED
            if not slow:
                slow_since.pop(h, None)
            elif "stopped" not in ev:
                slow_since.setdefault(h, t)
                if t - slow_since[h] >= STOP_HOLD - 1e-12:
                    ev["stopped"] = t
        for i, s in enumerate(steps):
            if s.hand not in starts and i > 0 and s.event in events[steps[i - 1].hand]:
                starts[s.hand] = t
                chunk = None  # the rest of the chunk ran without this start: integrate on from here with it
        if progress is not None:
            progress(t, tmax)
        if duration is None and steps and "stopped" in events[steps[-1].hand]:
            if stopped_since is None:
                stopped_since = t
            if t - stopped_since >= SETTLE:
                done = True
    T = np.array(ts)
    Zs = np.array(Z)
    tstart = np.full(len(models), NEVER)
    for name, t0 in starts.items():
        tstart[index[name]] = t0
    fm = out_fn.map(len(T))
    res = fm(Zs.T, T.reshape(1, -1), ca.repmat(ca.DM(tstart), 1, len(T)))
    series = {k: np.asarray(v).T for k, v in zip(out_fn.name_out(), res)}
    for k in list(series):
        if series[k].ndim == 2 and series[k].shape[1] == 1 and not k.endswith(":X") and not k.endswith(":claw_normal") \
                and not k.endswith(":contact"):
            series[k] = series[k][:, 0]
    ints = Zs[:, 6 + sizes["n_drive"]:]
    nh = len(models)
    cyl = sum(ints[:, 3 * i] for i in range(nh))
    seal = sum(ints[:, 3 * i + 1] for i in range(nh))
    stop = sum(ints[:, 3 * i + 2] for i in range(nh))
    closs, floss = ints[:, 3 * nh], ints[:, 3 * nh + 1]
    grav = series["potential"][0] - series["potential"]
    lhs = cyl - seal + stop + grav
    rhs = series["kinetic"] - series["kinetic"][0] + series["contact_energy"] + closs + floss
    energy = {"cylinder_work_J": float(cyl[-1]), "seal_loss_J": float(seal[-1]), "stop_work_J": float(stop[-1]),
              "gravity_work_J": float(grav[-1]), "kinetic_energy_J": float(series["kinetic"][-1]),
              "initial_kinetic_energy_J": float(series["kinetic"][0]),
              "contact_energy_J": float(series["contact_energy"][-1]), "contact_loss_J": float(closs[-1]),
              "friction_loss_J": float(floss[-1]), "residual_J": float(lhs[-1] - rhs[-1]),
              "largest_residual_J": float(np.max(np.abs(lhs - rhs)))}
    static = p_static = None
    if steps:
        last = design.hand(steps[-1].hand)
        p_static = clamping_pressure(last, drive)
        static = reference_clamp(last, st.pipe, p_static, fixed).clamp_force
    result = CaptureResult(st.pipe.name, list(hands), steps, T, series, starts, events, st, static, centre_tolerance,
                           drive, fixed, energy, static_clamp_pressure=p_static)
    result.supplies = supply_reports(sizes["supplies"], hs, T, series, ints[:, 3 * nh + 2:]) if drive == "valve" else []
    result.heights = {p.hand.name: p.height for p in planes}
    result.loop_positions = {p.hand.name: np.column_stack(p.to_loop(series[f"{p.hand.name}:X"][:, 0],
                                                                     series[f"{p.hand.name}:X"][:, 1]))
                             for p in planes if f"{p.hand.name}:X" in series}
    result.energy_series = {"cylinder work": cyl, "gravity work": grav, "kinetic energy": series["kinetic"],
                            "contact energy": series["contact_energy"], "contact loss": closs,
                            "friction loss": floss, "residual": lhs - rhs}
    return result


def moving_overlaps(t, moving: dict) -> list[dict]:
    """The intervals (s) in which two or more of the hands move at once: ``moving`` maps each hand
    to a boolean array over the times ``t``; each interval with the hands that move in it."""
    names = list(moving)
    count = np.sum([moving[h] for h in names], axis=0) if names else np.zeros(len(t))
    both = count >= 2
    out = []
    k = 0
    while k < len(t):
        if not both[k]:
            k += 1
            continue
        j = k
        while j + 1 < len(t) and both[j + 1]:
            j += 1
        out.append({"start_s": float(t[k]), "end_s": float(t[j]),
                    "hands": [h for h in names if np.any(moving[h][k:j + 1])]})
        k = j + 1
    return out


def _drawn_at_rest(models, k):
    """The flow (m^3/s) the valves of the hands on the shared supply ``k`` draw at their initial states
    with the supply at the pressure p (their leakage), as a function of p."""
    from ..supply.shared import P_SUPPLY

    members = [m for m in models if m.supply == k]

    def draw(p):
        total = 0.0
        for m in members:
            x = np.array(m.x0, dtype=float)
            x[P_SUPPLY] = p
            total += m.plant.rhs(x, 0.0)["q_supply"]
        return total

    return draw


def supply_reports(shared, hands, t, series, integrals) -> list[dict]:
    """Each supply of the run's hands (valve drive): a shared one (``shared``: the build's
    :class:`pipeclamp.supply.shared.SharedSupply` list, ``integrals`` their flows' integrals), a
    hand's own, or an ideal named one (once, with every hand on it): its lowest pressure (Pa) and when (s), its setting, the intervals in which two of its
    hands move at once (|s'| >= ``STOP_SPEED``), its pressure over time and, shared, its volume balance."""
    from ..supply import hand_supply
    from ..supply.shared import INTEGRALS, volume_balance

    out = []
    in_shared = {h for s in shared for h in s.hands}
    groups = [(s.name, list(s.hands), series[f"supply.{s.name}:p_supply"], k) for k, s in enumerate(shared)]
    named: dict = {}  # an ideal named supply of several hands: one entry (no state of its own: each hand's at p_s)
    for h in hands:
        if h.name in in_shared:
            continue
        name = getattr(h, "supply", None)
        if name and name in named:
            named[name][1].append(h.name)
            continue
        groups.append((name, [h.name], series[f"{h.name}:p_supply"], None))
        if name:
            named[name] = groups[-1]
    by_name = {h.name: h for h in hands}
    for name, members, p, k in groups:
        sup = hand_supply(by_name[members[0]])
        i = int(np.argmin(p))
        moving = {h: np.abs(series[f"{h}:sdot"]) >= STOP_SPEED for h in members}
        d = {"name": name, "hands": members, "shared": k is not None, "kind": sup.kind,
             "max_flow_m3_per_s": sup.max_flow, "pressure_setting_Pa": sup.pressure,
             "lowest_pressure_Pa": float(p[i]), "lowest_pressure_time_s": float(t[i]),
             "pressure_drop_Pa": float(sup.pressure - p[i]), "overlaps": moving_overlaps(t, moving),
             "pressure_Pa": np.asarray(p, dtype=float).tolist()}
        if k is not None:
            d["volume_balance"] = volume_balance(shared[k], np.asarray(p), integrals[:, 4 * k:4 * k + len(INTEGRALS)])
        out.append(d)
    return out
