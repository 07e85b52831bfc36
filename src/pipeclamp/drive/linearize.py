"""The drive's linear state-space model about a steady operating point (issue 22).

``dx = A dx + B du``, ``dy = C dx + D du`` with

* ``A = d xdot / d x`` and ``B = d xdot / d (u, moment)``: the generated Jacobians
  (``<loop>_drive_jacobian``, CasADi's ``jacobian`` of the plant's right-hand side, derived in
  ``derive/drive.py``) at the operating point;
* outputs y: the rod position ``s`` (m), its speed ``sdot`` (m/s) and the bore pressure ``p_bore``
  (Pa), each a state, so C selects them and D = 0.

The operating point (:func:`operating_point`): the rod at ``s`` moving steadily at ``sdot`` (rest:
0) under the moment M, every other state's rate zero (the rod's own position drifts with sdot, as it
must). Either the speed is given and the valve command found (default), or the command is given and
the speed found; Newton's method on the nine other rates with the generated Jacobian. At rest it
starts from the valve's null point under the load (:func:`rest_guess`: the pressures hold the whole
load, the seal friction being nil at sdot = 0, their sum the supply's plus the tank's, the command
the small opening of either sign whose flow matches the piston's leakage); a load beyond what the
supply holds (:func:`stall_forces`) is refused with one line naming it and the range.

From A: the poles (its eigenvalues); the hydraulic natural frequency and damping ratio are read
off the complex pole pair whose (state-scaled) eigenvector lies mostly in the rod's speed and the
oil's pressures, not in the spool or the pump (their own pairs). None where there is no such pair:
at rest the smooth seal friction's slope at zero speed (the stiction) damps the rod past
oscillation. ``zeros``: the transmission zeros of the command to each
output (the generalized eigenvalues of the Rosenbrock matrix).

``drive="force"``: the equivalent model alone (Eq. 9-11) with the cylinder force as the input,
x = (s, sdot), from central differences of its inverse dynamics (no oil, no valve).

On a heeled deck (``tilt_deg``, :mod:`pipeclamp.gravity`) the links' weight joins the load: in the
operating point (the pressures that hold or move it) and in A, whose column of s takes the
weight's change along the stroke (:class:`~pipeclamp.drive.plant.Plant` with the heel; the force
drive's inverse dynamics with it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .plant import STATE, Plant

#: Units of the drive's states and inputs.
STATE_UNITS = ("m", "m/s", "1", "1/s", "Pa", "Pa", "Pa", "m^3/s", "Pa", "Pa")
INPUTS = (("u", "1"), ("moment", "N*m"))
OUTPUTS = (("s", "m"), ("sdot", "m/s"), ("p_bore", "Pa"))
NEWTON_STEPS = 200


@dataclass(frozen=True)
class LinearModel:
    """A, B, C, D with named states, inputs and outputs (SI units); the operating point ``x0``, ``u0``;
    ``poles`` (1/s, complex), ``zeros`` (output name -> complex zeros of the command to it), the
    hydraulic natural frequency ``omega_h`` (rad/s) and damping ratio ``zeta`` read off the poles,
    and ``omega_h_formula`` (rad/s: the hand's :meth:`natural_frequency` at s)."""

    hand: str
    drive: str
    states: tuple
    inputs: tuple
    outputs: tuple
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    poles: np.ndarray
    zeros: dict
    omega_h: float | None
    zeta: float | None
    omega_h_formula: float | None
    notes: tuple = field(default=())

    def state_space(self):
        """The model as a ``control.StateSpace`` (python-control, the ``control`` extra)."""
        try:
            import control
        except ImportError:
            raise InputError("control.StateSpace needs python-control: pip install 'pipeclamp[control]'") from None
        return control.ss(self.A, self.B, self.C, self.D, states=[n for n, _ in self.states],
                          inputs=[n for n, _ in self.inputs], outputs=[n for n, _ in self.outputs])

    def frequency_response(self, w, output: str, input: str = "u") -> np.ndarray:
        """G(j w) from ``input`` to ``output`` at the angular frequencies ``w`` (rad/s)."""
        i = [n for n, _ in self.inputs].index(input)
        o = [n for n, _ in self.outputs].index(output)
        n = self.A.shape[0]
        out = np.empty(len(w), dtype=complex)
        for k, wk in enumerate(np.asarray(w, dtype=float)):
            out[k] = self.C[o] @ np.linalg.solve(1j * wk * np.eye(n) - self.A, self.B[:, i]) + self.D[o, i]
        return out

    def as_dict(self) -> dict:
        def cplx(z):
            return [{"re_per_s": float(np.real(v)), "im_per_s": float(np.imag(v))} for v in z]

        return {
            "hand": self.hand,
            "drive": self.drive,
            "states": [{"name": n, "unit": u} for n, u in self.states],
            "inputs": [{"name": n, "unit": u} for n, u in self.inputs],
            "outputs": [{"name": n, "unit": u} for n, u in self.outputs],
            "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
            "operating_point": {_key(n, u): float(v) for (n, u), v in
                                zip((*self.states, *self.inputs), (*self.x0, *self.u0))},
            "poles": cplx(self.poles),
            "zeros": {k: cplx(v) for k, v in self.zeros.items()},
            "natural_frequency_rad_per_s": self.omega_h,
            "natural_frequency_Hz": None if self.omega_h is None else self.omega_h / (2 * math.pi),
            "damping_ratio": self.zeta,
            "natural_frequency_formula_rad_per_s": self.omega_h_formula,
            "notes": list(self.notes),
        }


#: The JSON key suffix of each unit (a number of unit 1 goes by its name).
_SUFFIX = {"m": "_m", "m/s": "_m_per_s", "1": "", "1/s": "_per_s", "Pa": "_Pa", "m^3/s": "_m3_per_s", "N*m": "_N_m",
           "N": "_N"}


def _key(name, unit):
    return name + _SUFFIX[unit]


def _finite(name, x, unit):
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise InputError(f"{name}: must be a finite number" + ("" if unit == "1" else f" in {unit}") + f", got {x!r}")
    return float(x)


def operating_point(plant: Plant, s: float, sdot: float = 0.0, command: float | None = None,
                    moment: float = 0.0) -> tuple[np.ndarray, float]:
    """(x0, u0): the steady state at ``s`` (see the module docstring). The spool rests at the command
    (spool = u, spool_rate = 0); the unknowns are the speed or the command, the pressures, the pump's
    flow; the equations, the rates of the speed, the pressures and the pump's flow. Damped Newton."""
    scale = plant.state_scale
    given_speed = command is None
    load = holding_force(plant, s, moment)
    if given_speed and sdot == 0.0:
        x, u = rest_guess(plant, s, moment)
    else:
        x = plant.initial_state(s, moment)
        u = float(plant.feedforward(s, sdot, 0.0, moment)["u"]) if given_speed else command
        x[1] = sdot if given_speed else 0.0
    eqs = [STATE.index(n) for n in ("sdot", "p_supply", "p_bore", "p_annulus", "q_pump", "p_line_bore",
                                    "p_line_annulus")]
    rest = eqs[1:]
    sp, sr = STATE.index("spool"), STATE.index("spool_rate")
    for _ in range(NEWTON_STEPS):
        x[sp], x[sr] = u, 0.0
        r = plant.rhs(x, u, moment)["xdot"]
        res = r[eqs] / scale[eqs]
        if np.max(np.abs(res)) < 1e-12 * 2 * math.pi * plant.values["bandwidth"]:
            break
        A, B = plant.jacobian(x, u, moment)
        first = (A[eqs, sp] + B[eqs, 0]) if given_speed else A[eqs, 1] * scale[1]
        J = np.column_stack([first / scale[eqs], A[np.ix_(eqs, rest)] * scale[rest][None, :] / scale[eqs][:, None]])
        if not (np.all(np.isfinite(J)) and np.all(np.isfinite(res))):  # numbers beyond the model (sdot 1e308)
            break
        step = np.linalg.lstsq(J, -res, rcond=None)[0]
        step *= min(1.0, 0.2 / max(np.max(np.abs(step)), 1e-300))  # at most 20 % of a state's scale per step
        if given_speed:
            u = float(np.clip(u + step[0], -1.0, 1.0))
        else:
            x[1] += step[0] * scale[1]
        x[rest] += step[1:] * scale[rest]
    x[sp], x[sr] = u, 0.0
    r = plant.rhs(x, u, moment)["xdot"]
    if not np.max(np.abs(r[eqs] / scale[eqs])) <= 1e-6 * 2 * math.pi * plant.values["bandwidth"]:  # NaN: none
        lo, hi = stall_forces(plant.values)
        raise InputError(f"hand '{plant.hand.name}': no steady operating point at s = {s:g} m, sdot = {sdot:g} m/s"
                         + (f", command {command:g}" if command is not None else "")
                         + f" (the valve cannot hold it there: the load needs {load / 1e3:.4g} kN of the cylinder, "
                           f"the supply gives {lo / 1e3:.4g} to {hi / 1e3:.4g} kN at rest less what the leakage takes; "
                           "or a speed beyond the valve's or the pump's)")
    return x, u


def holding_force(plant: Plant, s: float, moment: float = 0.0) -> float:
    """The cylinder force ``p_bore A_bore - p_annulus A_annulus`` (N) that holds the rod at rest at ``s``
    under ``moment`` (the links' weight under a heel included): minus ``m_eq`` times the acceleration
    without pressure. Negative: the load pushes toward extension and the annulus holds it."""
    v = plant.values
    r = plant.rhs([s, 0.0, 0.0, 0.0, v["p_s"], 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, moment)
    return float(-r["m_eq"] * r["xdot"][1])


def stall_forces(v: dict) -> tuple[float, float]:
    """(least, greatest) cylinder force at rest (N), the valve fully open either way: ``p_t A_bore - p_s
    A_annulus`` and ``p_s A_bore - p_t A_annulus`` (the leakages take a little of it); ``v``: the
    drive's values by name (:attr:`Plant.values`, :func:`~pipeclamp.drive.parameters.drive_values`)."""
    return (v["p_t"] * v["A_bore"] - v["p_s"] * v["A_annulus"], v["p_s"] * v["A_bore"] - v["p_t"] * v["A_annulus"])


def rest_guess(plant: Plant, s: float, moment: float = 0.0) -> tuple[np.ndarray, float]:
    """(x, u): the start of the search for the rest point at ``s`` (the rod still, ``sdot = 0``).

    The seal friction is nil at rest (smooth through sdot = 0, no stiction band), so the pressures hold
    the whole load F (:func:`holding_force`): ``p_bore A_bore - p_annulus A_annulus = F``. Steady, the
    internal leakage ``G_leak (p_bore - p_annulus)`` is what the valve passes, through the edge from
    the supply into the higher chamber and through the edge from the lower chamber to tank, equal
    flows through one orifice law and one opening: ``p_P - p_high = p_low - p_t``, so ``p_bore +
    p_annulus = p_P + p_t`` (the null point of a critically centred valve; the hoses' drop at the
    leakage's flow is left to Newton's method). The command is the leakage over the edge's flow at
    full opening (the model's own ``q_supply`` at spool +-1): small, of the sign of ``p_bore -
    p_annulus`` (positive where the load needs more than half the supply on the area difference).
    (A valve closed exactly, u = 0, with no centre leakage, also holds a load toward retraction on
    trapped oil at any p_bore = p_annulus: a family with no pressure level of its own, which this
    point is the limit of as the command goes to zero.) A load outside :func:`stall_forces` raises
    :class:`~pipeclamp.errors.InputError` naming the load and the range."""
    v = plant.values
    f = holding_force(plant, s, moment)
    lo, hi = stall_forces(v)
    if not lo < f < hi:
        way = "extension" if f < 0 else "retraction"
        # the holding force is linear in the moment: the moments the supply holds here
        f0 = holding_force(plant, s, 0.0)
        k = holding_force(plant, s, 1.0) - f0
        m_lo, m_hi = sorted(((lo - f0) / k, (hi - f0) / k))
        raise InputError(f"hand '{plant.hand.name}': no steady operating point at s = {s:g} m at rest: the load "
                         f"toward {way} needs {f / 1e3:.4g} kN of the cylinder, beyond what the supply holds at rest "
                         f"({lo / 1e3:.4g} to {hi / 1e3:.4g} kN: p_s {v['p_s'] / 1e6:.4g} MPa on the annulus or the "
                         f"bore); moment: within ({m_lo:.6g}, {m_hi:.6g}) N*m here")
    p_P, p_t, A_b, A_a = v["p_s"], v["p_t"], v["A_bore"], v["A_annulus"]
    p_b = (f + (p_P + p_t) * A_a) / (A_b + A_a)
    p_a = p_P + p_t - p_b
    x = np.array([s, 0.0, 0.0, 0.0, p_P, p_b, p_a, 0.0, p_b, p_a])
    leak = v["G_leak"] * (p_b - p_a)
    if leak == 0.0:
        return x, 0.0
    side = math.copysign(1.0, leak)
    xs = x.copy()
    xs[2] = side
    edge = plant.rhs(xs, side, moment)["q_supply"]  # the supply's edge at full opening toward that side
    u = side * min(abs(leak) / edge, 1.0) if edge > 0 else side
    return x, u


def _hydraulic_pair(A, poles, vectors, scale):
    """(omega, zeta) of the complex pair whose state-scaled eigenvector lies most in the rod and the oil."""
    best, share = None, 0.0
    oil = [STATE.index(n) for n in ("sdot", "p_bore", "p_annulus", "p_line_bore", "p_line_annulus")]
    own = [STATE.index(n) for n in ("spool", "spool_rate", "p_supply", "q_pump")]
    for k, lam in enumerate(poles):
        if lam.imag <= 0:
            continue
        v = np.abs(vectors[:, k]) / scale
        f = np.linalg.norm(v[oil])
        if f > 2 * np.linalg.norm(v[own]) and f > share:  # the rod on its oil, not the spool's or the pump's mode
            best, share = lam, f
    if best is None:
        return None, None
    w = abs(best)
    return float(w), float(-best.real / w)


#: The states of each mode a pole can belong to (by the share of its state-scaled eigenvector).
MODES = {
    "rod": ("sdot", "p_bore", "p_annulus", "p_line_bore", "p_line_annulus"),
    "pump": ("p_supply", "q_pump"),
    "spool": ("spool", "spool_rate"),
}


def instability(plant: Plant, x0, u0: float, moment: float, poles, vectors) -> str | None:
    """One line naming the unstable poles (real part > 0) and the mechanism, or None when every pole
    but the rod's position (the pole of least modulus: the drive has no stiffness on s) is stable.

    The mode is the one of :data:`MODES` in which the pole's state-scaled eigenvector lies most. For the
    rod's mode, where the seal friction falls with the speed (its slope dF_seal/dsdot, a central
    difference of the generated ``seal_force``, is negative: the Stribeck branch between breakaway
    and Coulomb friction) that negative damping is what outweighs the valve's, the leakage's and the
    viscous damping (friction-induced oscillation, the stick-slip of cylinders at low speed)."""
    order = np.argsort(np.abs(poles))
    bad = [k for k in order[1:] if poles[k].real > 0 and poles[k].imag >= 0]
    if not bad:
        return None
    k = max(bad, key=lambda j: poles[j].real)
    lam = poles[k]
    v = np.abs(vectors[:, k]) / plant.state_scale
    share = {m: np.linalg.norm(v[[STATE.index(n) for n in names]]) for m, names in MODES.items()}
    mode = max(share, key=share.get)
    w = abs(lam)
    if lam.imag > 0:
        what = (f"the pole pair {lam.real:.5g}+-{lam.imag:.5g}j 1/s ({lam.imag / (2 * math.pi):.4g} Hz, damping "
                f"ratio {-lam.real / w:.3g})")
    else:
        what = f"the real pole {lam.real:.5g} 1/s"
    if mode == "rod":
        h = 1e-6 * max(abs(x0[1]), plant.values["v_stribeck"])
        xp, xm = np.array(x0, dtype=float), np.array(x0, dtype=float)
        xp[1] += h
        xm[1] -= h
        slope = (plant.rhs(xp, u0, moment)["seal_force"] - plant.rhs(xm, u0, moment)["seal_force"]) / (2 * h)
        if slope < 0:
            why = (f"the rod on its oil: the seal friction's falling Stribeck branch, dF_seal/dsdot = {slope:.4g} "
                   f"N*s/m at {x0[1]:g} m/s, against the valve's and the viscous damping")
        else:
            why = "the rod on its oil, against the valve's and the seal's damping"
    elif mode == "pump":
        why = "the pump's compensator against the valve's flow"
    else:
        why = "the spool's own dynamics"
    return f"unstable: {what} ({why})"


def transmission_zeros(A, b, c) -> np.ndarray:
    """The finite zeros of c (sI - A)^-1 b: generalized eigenvalues of [[A, b], [c, 0]] against diag(I, 0)."""
    from scipy.linalg import eigvals

    n = A.shape[0]
    M = np.block([[A, b.reshape(n, 1)], [c.reshape(1, n), np.zeros((1, 1))]])
    N = np.zeros((n + 1, n + 1))
    N[:n, :n] = np.eye(n)
    z = eigvals(M, N)
    return np.sort_complex(z[np.isfinite(z) & (np.abs(z) < 1e12)])


def linearize(hand, s, sdot=0.0, command=None, moment=0.0, drive="valve", tilt_deg: float = 0.0) -> LinearModel:
    """The linear model of ``hand``'s drive about the steady point at ``s`` (m) and ``sdot`` (m/s; or
    the valve ``command`` in [-1, 1], whose steady speed is found), under the ``moment`` (N*m per arm);
    ``drive``: ``valve`` (the hydraulic drive) or ``force`` (the equivalent model alone);
    ``tilt_deg``: the deck's heel, deg within (-45, 45) (the module docstring)."""
    from ..gravity import check_tilt
    from ..model import check_stroke

    tilt_deg = check_tilt(tilt_deg)
    heel = (f"deck heel {tilt_deg:g} deg: the links' weight in the operating point and in A (its change along "
            "the stroke)",) if tilt_deg else ()

    s = float(check_stroke(hand, _finite("s", s, "m"), "s"))
    sdot = _finite("sdot", sdot, "m/s")
    moment = _finite("moment", moment, "N*m")
    if command is not None:
        command = _finite("command", command, "1")
        if not -1.0 <= command <= 1.0:
            raise InputError(f"command: the valve command must be in [-1, 1], got {command:g}")
        if sdot != 0.0:
            raise InputError("command: give the speed (--sdot) or the valve command (--command), not both")
    if drive == "force":
        if command is not None:
            raise InputError("command: the valve command only with the valve drive (--drive valve); the force "
                             "drive takes the speed (--sdot)")
        m = _linearize_force(hand, s, sdot, moment, tilt_deg)
        return replace(m, notes=m.notes + heel + _beyond_the_supply(hand, m.u0[0]))
    if drive != "valve":
        raise InputError(f"drive: must be valve or force, got {drive!r}")
    plant = Plant(hand, tilt_deg)
    x0, u0 = operating_point(plant, s, sdot, command, moment)
    A, B = plant.jacobian(x0, u0, moment)
    idx = [STATE.index(n) for n, _ in OUTPUTS]
    C = np.zeros((len(OUTPUTS), len(STATE)))
    C[range(len(idx)), idx] = 1.0
    D = np.zeros((len(OUTPUTS), len(INPUTS)))
    poles, vectors = np.linalg.eig(A)
    w, zeta = _hydraulic_pair(A, poles, vectors, plant.state_scale)
    zeros = {n: transmission_zeros(A, B[:, 0], C[i]) for i, (n, _) in enumerate(OUTPUTS)}
    notes = list(heel)
    unstable = instability(plant, x0, u0, moment, poles, vectors)
    if unstable:
        notes.append(unstable)
    if abs(u0) < 1e-12:
        notes.append("the valve at centre: its flow gain is that of the edge toward positive commands")
    return LinearModel(hand.name, "valve", tuple(zip(STATE, STATE_UNITS)), INPUTS, OUTPUTS, A, B, C, D, x0,
                       np.array([u0, moment]), np.sort_complex(poles), zeros, w, zeta, float(hand.natural_frequency(s)),
                       tuple(notes))


def _beyond_the_supply(hand, force: float) -> tuple:
    """The force drive's note where its force lies beyond what the hand's supply gives the cylinder
    (:func:`stall_forces`; none without a hydraulic supply): the force drive has no oil and takes it."""
    if hand.hydraulics is None:
        return ()
    from .parameters import drive_values

    lo, hi = stall_forces(drive_values(hand))
    if lo < force < hi:
        return ()
    return (f"the force {force / 1e3:.4g} kN is beyond what the supply gives the cylinder ({lo / 1e3:.4g} to "
            f"{hi / 1e3:.4g} kN): the valve drive has no steady point here",)


def _linearize_force(hand, s, sdot, moment, tilt_deg: float = 0.0) -> LinearModel:
    """x = (s, sdot), inputs (force N, moment N*m): sddot = a(s, sdot, F, M) of the equivalent model,
    from its inverse dynamics F = m_eq(s) sddot + c(s) sdot^2 + d(s) M (- Q_g(s) under a heel) by
    central differences."""
    def force(si, vi, ai, mi):
        return float(hand.state(si, vi, ai, mi, tilt_deg=tilt_deg).force)

    f0 = force(s, sdot, 0.0, moment)
    m_eq = force(s, sdot, 1.0, moment) - f0
    hs = 1e-6 * (hand.stroke[1] - hand.stroke[0])
    lo, hi = max(s - hs, hand.stroke[0]), min(s + hs, hand.stroke[1])
    hv = 1e-6 * max(abs(sdot), 1e-3)
    # at the steady point F = f0, sddot = 0: d sddot = (dF - dF_inverse/dx dx) / m_eq
    dfs = (force(hi, sdot, 0.0, moment) - force(lo, sdot, 0.0, moment)) / (hi - lo)
    dfv = (force(s, sdot + hv, 0.0, moment) - force(s, sdot - hv, 0.0, moment)) / (2 * hv)
    dfm = (force(s, sdot, 0.0, moment + 1.0) - force(s, sdot, 0.0, moment - 1.0)) / 2.0
    A = np.array([[0.0, 1.0], [-dfs / m_eq, -dfv / m_eq]])
    B = np.array([[0.0, 0.0], [1.0 / m_eq, -dfm / m_eq]])
    C = np.eye(2)
    poles = np.sort_complex(np.linalg.eigvals(A))
    return LinearModel(hand.name, "force", (("s", "m"), ("sdot", "m/s")), (("force", "N"), ("moment", "N*m")),
                       (("s", "m"), ("sdot", "m/s")), A, B, C, np.zeros((2, 2)), np.array([s, sdot]),
                       np.array([f0, moment]), poles, {"s": np.array([]), "sdot": np.array([0.0])}, None, None, None,
                       ("the equivalent model alone (no oil): its Jacobian by central differences of the inverse "
                        "dynamics",))


def bode_figure(model: LinearModel, path, dpi: int = 150) -> None:
    """The frequency response from the valve command to the rod position and the bore pressure: magnitude
    (dB) and phase (deg) against frequency (Hz), the hydraulic natural frequency marked (the shared
    figure style, :mod:`pipeclamp.figstyle`)."""
    from .. import figstyle as fs

    wh = model.omega_h or 2 * math.pi * 100.0
    w = np.logspace(math.log10(wh) - 3, math.log10(wh) + 1.5, 600)
    f = w / (2 * math.pi)
    fig, axes = fs.new_figure(2, 2)
    for col, (name, unit) in enumerate((("s", "m"), ("p_bore", "Pa"))):
        g = model.frequency_response(w, name)
        mag, ph = axes[col], axes[2 + col]
        mag.semilogx(f, 20 * np.log10(np.abs(g)), **fs.trace_style(0))
        mag.set_ylabel(fs.label(f"|{name} / u| re 1 {unit} per unit command", "dB"))
        ph.semilogx(f, np.degrees(np.unwrap(np.angle(g))), **fs.trace_style(0))
        ph.set_ylabel(fs.label("phase", "deg"))
        ph.set_xlabel(fs.label("frequency", "Hz"))
        mag.set_title(f"valve command u to {name}")
        ph.sharex(mag)
        if model.omega_h:
            fh = model.omega_h / (2 * math.pi)
            for ax in (mag, ph):
                ax.axvline(fh, **fs.limit_style())
            fs.note(mag, f"dashed: the natural frequency, {fh:.4g} Hz", where="lower left")
        for ax in (mag, ph):
            ax.grid(True, which="both", lw=0.3)
    fs.suptitle(fig, f"hand {model.hand}: the drive linearized at s = {model.x0[0]:.6g} m, "
                     f"sdot = {model.x0[1]:.4g} m/s")
    fs.save(fig, path, dpi=dpi, option="--bode")
