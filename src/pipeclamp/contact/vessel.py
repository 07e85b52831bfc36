"""The grip as the vessel moves: slip margins per pipe size and the supply pressure they need.

Assumptions (SI units, angles in rad unless the name says deg):

* The manipulator's frame moves with the vessel: roll phi about the vessel's longitudinal x axis
  (athwartships inclination), pitch theta about its transverse y axis, heave z along the
  vertical; its attitude is R = Rx(phi) Ry(theta). Each motion is a harmonic
  ``amplitude * sin(2 pi t / period)`` (all starting at t = 0 in phase), or a time series from a
  CSV file (columns ``t`` in s and any of ``roll_deg``, ``pitch_deg``, ``heave_m``; rates by
  second-order central differences, so sample it finely).
* The pipe stands along the vessel's z axis, held by the claws alone (a guide arm that shares the
  sideways load would lower the demand: this is conservative), its centre of mass ``height`` m
  above the roll and pitch axes. It is a stand of ``stand_length`` m (default a triple stand,
  28 m) of the catalogue's nominal mass per length. Its rotational inertia about its own centre
  (a moment, which a single grip cannot take by friction) is left to the racker's other arm.
* The claws supply F = m (a - g) to the pipe, a its centre of mass's acceleration and g gravity;
  in the vessel's frame F splits into an axial load (along the pipe) and a load in the claws'
  plane (the tilt's gravity component and the inertia). The claws' faces carry the in-plane load by
  their normal forces as the geometry allows (:func:`carry_in_plane`: a V by its faces; a face that
  would pull lifts off), friction mu * sum(N) the axial load and whatever the faces cannot take: the
  grip holds while the load left to friction, hypot(axial, remainder), is at most mu * sum(N), and the
  slip margin is their ratio. The same resolution serves the static heel and every instant of the
  motion (:func:`grip_margins`). The hands' plane lies in the vessel's: the loop frame's x along the
  vessel's transverse y (athwartships, so that a roll's in-plane load runs along the loop frame's x,
  as the heel's in :mod:`pipeclamp.gravity`: a positive heel pulls the pipe along -x) and its y along
  the vessel's -x (a pitch's load runs across the hands' symmetry line).
* Two conditions, after the inclination criteria commonly used for machinery on floating units:
  a static heel (default 15 deg, constant, no inertia) and the dynamic motion (default a roll of
  22.5 deg amplitude athwartships with a period of 10 s, a typical natural roll period; shorter
  periods load more). Reported per pipe: the lowest margin over a cycle of the motion and the
  supply pressure (Pa) that gives the required margin (default 2) in both conditions.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .. import pipes as _pipes
from ..csvio import read_columns
from ..errors import InfeasibleError, InputError
from ..gravity import check_tilt

STATIC_TILT_DEG = 15.0
DYNAMIC_ROLL_DEG = 22.5
DEFAULT_ROLL_PERIOD = 10.0
#: Default height of the pipe's centre of mass above the vessel's roll and pitch axes, m.
DEFAULT_HEIGHT = 30.0
#: Default required slip margin.
DEFAULT_MARGIN = 2.0
#: Samples per shortest period of a harmonic motion, and most samples of a motion.
SAMPLES_PER_PERIOD = 720
MAX_SAMPLES = 1_000_000


#: The largest height of the pipe's centre of mass above (or below) the roll and pitch axes, m, and the
#: largest required slip margin: beyond them the loads and the pressure a margin needs leave double precision.
MAX_HEIGHT = 1000.0
MAX_MARGIN = 1000.0


def _finite(name, x, unit, low=None, inclusive=False) -> float:
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x):
        raise InputError(f"{name}: must be a finite number{' in ' + unit if unit else ''}, got {x!r}")
    if low is not None and (x < low or (x == low and not inclusive)):
        raise InputError(f"{name}: must be {'>=' if inclusive else '>'} {low:g}{' ' + unit if unit else ''}, got {x!r}")
    return float(x)


@dataclass(frozen=True)
class Harmonic:
    """``amplitude * sin(2 pi t / period)``: amplitude in rad (roll, pitch) or m (heave), period in s."""

    amplitude: float
    period: float

    def sample(self, t):
        w = 2 * math.pi / self.period
        return (self.amplitude * np.sin(w * t), self.amplitude * w * np.cos(w * t),
                -self.amplitude * w * w * np.sin(w * t))


@dataclass(frozen=True)
class VesselMotion:
    """Roll, pitch and heave of the vessel: harmonics, or a sampled series ``(t, roll, pitch, heave)``
    (s, rad, rad, m)."""

    roll: Harmonic | None = None
    pitch: Harmonic | None = None
    heave: Harmonic | None = None
    series: tuple | None = None

    @classmethod
    def harmonic(cls, roll_deg=None, roll_period=None, pitch_deg=None, pitch_period=None, heave_m=None,
                 heave_period=None) -> "VesselMotion":
        """From amplitudes (deg, deg, m) and periods (s); with none given, the default dynamic roll."""
        if all(x is None for x in (roll_deg, roll_period, pitch_deg, pitch_period, heave_m, heave_period)):
            roll_deg, roll_period = DYNAMIC_ROLL_DEG, DEFAULT_ROLL_PERIOD
        parts = {}
        for name, amp, per, unit, conv in (("roll", roll_deg, roll_period, "deg", math.radians),
                                           ("pitch", pitch_deg, pitch_period, "deg", math.radians),
                                           ("heave", heave_m, heave_period, "m", float)):
            if amp is None and per is None:
                continue
            if amp is None or per is None:
                raise InputError(f"{name}: give both its amplitude ({unit}) and its period (s)")
            a = _finite(f"{name} amplitude", amp, unit)
            if unit == "deg" and abs(a) >= 90:
                raise InputError(f"{name} amplitude: must be within (-90, 90) deg, got {a:g} deg")
            parts[name] = Harmonic(conv(a), _finite(f"{name} period", per, "s", low=0.0))
        return cls(**parts)

    @classmethod
    def from_csv(cls, path) -> "VesselMotion":
        cols = read_columns(path, ("t",), ("roll_deg", "pitch_deg", "heave_m"), "motion file")
        t = cols["t"]
        if len(t) < 3 or np.any(np.diff(t) <= 0):
            raise InputError(f"motion file {str(path)!r}: needs at least 3 rows with t (s) increasing strictly")
        if not any(k in cols for k in ("roll_deg", "pitch_deg", "heave_m")):
            raise InputError(f"motion file {str(path)!r}: needs at least one of the columns roll_deg, pitch_deg, heave_m")
        z = np.zeros_like(t)
        return cls(series=(t, np.radians(cols.get("roll_deg", z)), np.radians(cols.get("pitch_deg", z)),
                           cols.get("heave_m", z)))

    def describe(self) -> str:
        if self.series is not None:
            return f"a time series of {len(self.series[0])} samples over {self.series[0][-1] - self.series[0][0]:g} s"
        parts = []
        for name, h, unit in (("roll", self.roll, "deg"), ("pitch", self.pitch, "deg"), ("heave", self.heave, "m")):
            if h is not None:
                amp = math.degrees(h.amplitude) if unit == "deg" else h.amplitude
                parts.append(f"{name} {amp:g} {unit}, period {h.period:g} s")
        return "; ".join(parts) if parts else "no motion"

    def sample(self, duration: float | None = None, dt: float | None = None) -> dict:
        """t and each motion with its first and second time derivatives, on a time grid."""
        if self.series is not None:
            if duration is not None or dt is not None:
                raise InputError("duration, dt: a motion time series sets its own time span and steps (give neither)")
            t, roll, pitch, heave = self.series

            def d(x):
                return np.gradient(x, t, edge_order=2)

            out = {"t": t}
            for k, x in (("roll", roll), ("pitch", pitch), ("heave", heave)):
                v = d(x)
                out[k], out[k + "_rate"], out[k + "_accel"] = x, v, d(v)
            return out
        periods = [h.period for h in (self.roll, self.pitch, self.heave) if h is not None]
        if not periods:
            periods = [1.0]
        duration = max(periods) if duration is None else _finite("duration", duration, "s", low=0.0)
        dt = min(periods) / SAMPLES_PER_PERIOD if dt is None else _finite("dt", dt, "s", low=0.0)
        if duration / dt > MAX_SAMPLES:
            raise InputError(f"duration: {duration:g} s in steps of {dt:.3g} s is more than the {MAX_SAMPLES} samples a "
                             f"motion may have; use a duration <= {MAX_SAMPLES * dt:.4g} s")
        t = np.linspace(0.0, duration, max(2, int(math.ceil(duration / dt)) + 1))
        out = {"t": t}
        for k, h in (("roll", self.roll), ("pitch", self.pitch), ("heave", self.heave)):
            x = h.sample(t) if h is not None else (0 * t, 0 * t, 0 * t)
            out[k], out[k + "_rate"], out[k + "_accel"] = x
        return out


def _rx(a):
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return (np.array([[o, z, z], [z, c, -s], [z, s, c]]), np.array([[z, z, z], [z, -s, -c], [z, c, -s]]),
            np.array([[z, z, z], [z, -c, s], [z, -s, -c]]))


def _ry(a):
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return (np.array([[c, z, s], [z, o, z], [-s, z, c]]), np.array([[-s, z, c], [z, z, z], [-c, z, -s]]),
            np.array([[-c, z, -s], [z, z, z], [s, z, -c]]))


def pipe_loads(samples: dict, mass: float, height: float) -> dict:
    """The load the claws supply to the pipe, N: ``axial`` (along the pipe, > 0 carrying its weight),
    ``in_plane`` (in the claws' plane) and ``demand`` = |F| (module docstring), at each sample."""
    g = _pipes.GRAVITY
    X, X1, X2 = _rx(samples["roll"])
    Y, Y1, Y2 = _ry(samples["pitch"])
    w1, a1 = samples["roll_rate"], samples["roll_accel"]
    w2, a2 = samples["pitch_rate"], samples["pitch_accel"]

    def mm(A, B):
        return np.einsum("ijt,jkt->ikt", A, B)

    R = mm(X, Y)
    R2 = mm(X2, Y) * w1**2 + mm(X1, Y) * a1 + 2 * mm(X1, Y1) * (w1 * w2) + mm(X, Y2) * w2**2 + mm(X, Y1) * a2
    r = np.array([0.0, 0.0, height])
    acc = np.einsum("ijt,j->it", R2, r)
    acc[2] += samples["heave_accel"]
    F = mass * (acc + np.array([0.0, 0.0, g])[:, None])
    Fv = np.einsum("jit,jt->it", R, F)  # R^T F: in the vessel's frame
    return {"axial": Fv[2], "in_plane": np.hypot(Fv[0], Fv[1]), "demand": np.sqrt(np.sum(F * F, axis=0)),
            "vessel": Fv}


def loop_frame_loads(Fv) -> np.ndarray:
    """The external in-plane load on the pipe in the hands' loop frame (N, shape (n, 2)) from the
    claws' force on it in the vessel's frame ``Fv`` (N, shape (3, n)): minus its in-plane part, with
    the loop frame's x along the vessel's y and its y along the vessel's -x (module docstring)."""
    Fv = np.asarray(Fv, dtype=float).reshape(3, -1)
    return np.stack([-Fv[1], Fv[0]], axis=-1)


def carry_in_plane(normals, preloads, load):
    """The claws' faces carrying an in-plane load on the pipe by their normal forces.

    ``normals``: unit vectors (loop frame) along which each face pushes the pipe; ``preloads``: the
    clamp's normal forces, N (>= 0); ``load``: the external in-plane force on the pipe, N (2-vector).
    The faces are equally stiff along their normals and the pipe rigid: a small displacement u of the
    pipe changes face i's force by ``-k n_i . u``, so the increments are ``dN_i = -n_i . K^-1 load``
    with ``K = sum n_i n_i^T`` over the faces in contact (for two faces, the determinate split by the
    geometry). A face whose force would go negative lifts off (its force and its preload drop out, the
    preload's share joining the load) and the rest is solved again. What the faces cannot take (the
    remaining faces span one direction or none) is left to friction.

    Returns ``(forces, remainder)``: the faces' normal forces, N, and the in-plane load left to
    friction, N (2-vector). One load of :func:`carry_in_plane_many`.
    """
    forces, rem = carry_in_plane_many(normals, preloads, np.asarray(load, dtype=float).reshape(1, 2))
    return forces[0], rem[0]


def carry_in_plane_many(normals, preloads, loads):
    """:func:`carry_in_plane` for many loads at once (``loads`` of shape (n, 2), N): each load with its
    own faces in contact. Returns ``(forces, remainder)`` of shapes (n, faces) and (n, 2), N."""
    n = np.asarray(normals, dtype=float).reshape(-1, 2)
    N0 = np.asarray(preloads, dtype=float).reshape(-1)
    L = np.asarray(loads, dtype=float).reshape(-1, 2)
    m, f = L.shape[0], len(N0)
    pushes = N0[:, None] * n
    active = np.tile(N0 > 0.0, (m, 1))
    forces, rem = np.zeros((m, f)), np.zeros((m, 2))
    todo = np.ones(m, dtype=bool)
    for _ in range(f + 1):
        idx = np.nonzero(todo)[0]
        if not idx.size:
            return forces, rem
        act = active[idx]
        # a face that lifted off: its preload's push joins the load
        ext = L[idx] + (~act & (N0 > 0.0)).astype(float) @ pushes
        K = np.einsum("kf,fi,fj->kij", act.astype(float), n, n)
        rank = np.linalg.matrix_rank(K)
        u, r = np.zeros_like(ext), np.zeros_like(ext)
        two, one, none = rank == 2, rank == 1, rank == 0
        if np.any(two):
            u[two] = np.linalg.solve(K[two], ext[two][..., None])[..., 0]
        if np.any(one):  # one direction: the faces take the load's component along it
            w, V = np.linalg.eigh(K[one])
            d = V[:, :, 1]
            p = np.sum(d * ext[one], axis=1)
            u[one] = d * (p / w[:, 1])[:, None]
            r[one] = ext[one] - d * p[:, None]
        r[none] = ext[none]  # no face left: friction takes it all
        fr = np.where(act, N0[None, :] - u @ n.T, 0.0)
        ok = np.all(np.where(act, fr >= 0.0, True), axis=1) | none
        forces[idx[ok]], rem[idx[ok]] = fr[ok], r[ok]
        todo[idx[ok]] = False
        bad = idx[~ok]
        if bad.size:
            active[bad, np.argmin(np.where(act[~ok], fr[~ok], np.inf), axis=1)] = False
    if np.any(todo):  # pragma: no cover - every round lifts one face off
        raise InfeasibleError("carry_in_plane: the faces' lift-off did not settle")
    return forces, rem


def grip_margins(grip_friction: float, normals, preloads, loads, axial):
    """The slip margins under in-plane ``loads`` (N, (n, 2), loop frame: the external load on the pipe)
    and ``axial`` loads (N, n): the faces' normal forces carry the in-plane load as
    :func:`carry_in_plane_many` finds them, friction ``grip_friction * sum(N)`` the axial load and
    what the faces cannot take. Returns ``(margin, forces, remainder, demand)``: the margins (1),
    the faces' forces (N, (n, faces)), the in-plane load left to friction (N, (n, 2)) and the load
    friction carries, hypot(axial, |remainder|) (N)."""
    forces, rem = carry_in_plane_many(normals, preloads, loads)
    demand = np.hypot(np.asarray(axial, dtype=float).reshape(-1), np.hypot(rem[:, 0], rem[:, 1]))
    return grip_friction * np.sum(forces, axis=1) / demand, forces, rem, demand


def _claw_normals(hand, cl) -> tuple[list, list]:
    """Every face's normal (both claws; the second the first's mirror about the symmetry line, the
    rod's direction) and its clamp force."""
    from ..gravity import link_points

    e = np.asarray(link_points(hand, cl.contact.s_contact)["e"], dtype=float).reshape(2)
    R = 2 * np.outer(e, e) - np.eye(2)
    normals, pre = [], []
    for k, forces in enumerate(cl.normal_forces):
        for face, N in zip(cl.contact.faces, forces):
            nv = np.asarray(face["normal"], dtype=float)
            normals.append(nv if k == 0 else R @ nv)
            pre.append(float(N))
    return normals, pre


def _least_margin(cl, normals, pre, scale, loads, axial) -> float:
    """The least slip margin over the loads with the clamp's normal forces scaled by ``scale`` (the
    clamp is linear in the cylinder force)."""
    return float(np.min(grip_margins(cl.grip_friction, normals, scale * np.asarray(pre, dtype=float), loads, axial)[0]))


def _static_force(cl, normals, pre, load, axial, margin) -> float:
    """The cylinder force, N, at which the static heel's slip margin is ``margin`` (:func:`_force_for_margin`
    of one load)."""
    return _force_for_margin(cl, normals, pre, np.reshape(load, (1, 2)), [axial], margin)


def _force_for_margin(cl, normals, pre, loads, axial, margin) -> float:
    """The cylinder force, N, at which the least slip margin over the loads is ``margin`` (bisection on
    the clamp's scale: every margin grows with it, the faces' share of a load not)."""
    lo, hi = 0.0, 1.0
    for _ in range(200):
        if _least_margin(cl, normals, pre, hi, loads, axial) >= margin:
            break
        lo, hi = hi, 2 * hi
    else:  # pragma: no cover - the margin grows about linearly with the scale
        raise InfeasibleError("sea-state: no clamp force reaches the required margin")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _least_margin(cl, normals, pre, mid, loads, axial) >= margin:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-13 * hi:
            break
    return hi * cl.force


@dataclass(frozen=True)
class SlipResult:
    """One pipe in one hand under the vessel's motion (SI; see :func:`slip_margins`)."""

    pipe: _pipes.Pipe
    reachable: bool
    message: str
    mass: float | None = None
    clamp_force: float | None = None
    capacity: float | None = None
    static: dict | None = None
    dynamic: dict | None = None
    min_margin: float | None = None
    required_pressure: float | None = None
    within_supply: bool | None = None
    within_relief: bool | None = None
    #: the grip's friction coefficient, every face's normal (loop frame) and its clamp force (N), for
    #: :meth:`margins`
    grip: tuple | None = None

    def margins(self, samples: dict, height: float) -> np.ndarray:
        """The slip margin (1) at every instant of ``samples`` (:meth:`VesselMotion.sample`), the pipe's
        centre of mass ``height`` m above the roll and pitch axes (:func:`grip_margins`)."""
        mu, normals, pre = self.grip
        loads = pipe_loads(samples, self.mass, height)
        return grip_margins(mu, normals, pre, loop_frame_loads(loads["vessel"]), loads["axial"])[0]

    def as_dict(self) -> dict:
        return {"pipe": self.pipe.name, "pipe_od": self.pipe.od, "reachable": self.reachable, "message": self.message,
                "mass": self.mass, "clamp_force": self.clamp_force, "capacity": self.capacity, "static": self.static,
                "dynamic": self.dynamic, "min_margin": self.min_margin, "required_pressure": self.required_pressure,
                "within_supply": self.within_supply, "within_relief": self.within_relief}


def slip_margins(hand, pipes, motion: VesselMotion | None = None, pressure: float | None = None,
                 height: float = DEFAULT_HEIGHT, stand_length: float = _pipes.STAND_LENGTH,
                 static_tilt_deg: float = STATIC_TILT_DEG, margin: float = DEFAULT_MARGIN, friction: bool = False,
                 duration: float | None = None, dt: float | None = None) -> list[SlipResult]:
    """Slip margins of ``hand``'s grip on each of ``pipes`` (names, diameters or Pipe objects).

    ``pressure``: supply pressure, Pa (default the design's); ``height``, ``stand_length`` in m;
    ``static_tilt_deg``: the static heel, deg (it splits the weight into the axial and the in-plane
    load; the in-plane load, along the loop frame's -x as in :mod:`pipeclamp.gravity`, is carried by the
    faces' normal forces as :func:`carry_in_plane` finds them, friction mu * sum(N) the axial load and
    what the faces cannot take, so the static margin depends on it); under the ``motion`` the same at
    every instant (:func:`grip_margins`), the dynamic margin the least over the motion; ``margin``: the
    required slip margin; ``friction``:
    joint friction in the clamp; ``duration``/``dt``: the time grid of a harmonic motion, s.
    """
    from .statics import clamp, pressure_for_force

    motion = motion or VesselMotion.harmonic()
    height = _finite("height", height, "m")
    if abs(height) > MAX_HEIGHT:  # 1e308 m made every load infinite
        raise InputError(f"height: must be within +-{MAX_HEIGHT:g} m of the roll and pitch axes, got {height:g} m")
    stand_length = _pipes.check_stand_length(stand_length)
    tilt = check_tilt(static_tilt_deg, "static_tilt_deg")  # the heels every command accepts
    margin = _finite("margin", margin, "", low=0.0)
    if margin > MAX_MARGIN:
        raise InputError(f"margin: must be at most {MAX_MARGIN:g} (a required slip margin), got {margin:g}")
    samples = motion.sample(duration, dt)
    supply = pressure if pressure is not None else (hand.hydraulics.supply_pressure if hand.hydraulics else None)
    relief = None
    if hand.hydraulics is not None:  # the hand's relief pressure (as clamp flags it): above it, out of reach
        from ..supply import hand_supply

        relief = hand_supply(hand).relief_pressure
    out = []
    for p in pipes:
        pipe = _pipes.get(p)
        if pipe.mass_per_length is None:
            raise InputError(f"pipe: {pipe.name} is not in the catalogue, so its weight is unknown; give a catalogue size")
        try:
            cl = clamp(hand, pipe, pressure=pressure, friction=friction)
        except InfeasibleError as exc:
            out.append(SlipResult(pipe, False, str(exc)))
            continue
        mass = pipe.mass(stand_length)
        cap = cl.grip_friction * cl.clamp_force
        g = _pipes.GRAVITY
        ts = math.radians(tilt)
        axial, in_plane = mass * g * math.cos(ts), mass * g * math.sin(ts)
        normals, pre = _claw_normals(hand, cl)
        mu = cl.grip_friction
        # the static heel is a constant roll: the claws hold the weight, (0, m g sin, m g cos) in the vessel's frame
        static_load = loop_frame_loads(np.array([[0.0], [in_plane], [axial]]))
        if tilt == 0.0:
            static = {"tilt_deg": tilt, "axial": axial, "in_plane": 0.0, "demand": mass * g, "margin": cap / (mass * g)}
        else:  # the in-plane weight on the faces' normal forces, friction on the axial load and the rest
            sm, _, _, sd = grip_margins(mu, normals, pre, static_load, [axial])
            static = {"tilt_deg": tilt, "axial": axial, "in_plane": abs(in_plane), "demand": float(sd[0]),
                      "margin": float(sm[0])}
        # the motion: at every instant the in-plane load on the faces, friction the axial load and the rest
        loads = pipe_loads(samples, mass, height)
        moving = loop_frame_loads(loads["vessel"])
        dm, _, _, dd = grip_margins(mu, normals, pre, moving, loads["axial"])
        k = int(np.argmin(dm))
        dyn = {"min_margin": float(dm[k]), "time": float(samples["t"][k]),
               "axial": float(loads["axial"][k]), "in_plane": float(loads["in_plane"][k]),
               "demand": float(dd[k]), "roll_deg": math.degrees(float(samples["roll"][k])),
               "pitch_deg": math.degrees(float(samples["pitch"][k])), "heave_accel": float(samples["heave_accel"][k])}
        # the faces' share does not scale with the clamp: the cylinder force for the margin by bisection
        force = _force_for_margin(cl, normals, pre, moving, loads["axial"], margin)
        if tilt == 0.0:
            force = max(force, margin * static["demand"] / (mu * cl.mechanical_advantage))
        else:
            force = max(force, _force_for_margin(cl, normals, pre, static_load, [axial], margin))
        req = pressure_for_force(hand, force)
        out.append(SlipResult(pipe, True, "; ".join(cl.contact.warnings), mass, cl.clamp_force, cap, static, dyn,
                              min(static["margin"], dyn["min_margin"]), req,
                              None if supply is None else bool(req <= supply),
                              None if relief is None else bool(req <= relief), (mu, normals, pre)))
    return out
