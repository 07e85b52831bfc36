"""Forward dynamics of the equivalent model: the piston motion under a given cylinder force.

The equivalent one-degree-of-freedom model (paper Eq. 9-11, whole hand), with s as coordinate:

    (claws*J1*g**2 + m_rod) * sddot + claws*J1*g*g' * sdot**2 + claws*M*g = F(t),

g = dphi1/ds and g' = d2phi1/ds2 from the loop's generated ``ratio`` function. It is integrated
with a CasADi integrator (CVODES) from rest at the stroke start, on a time grid; when the rod
reaches an end of its stroke the run stops there, the instant found by Newton's method on the
length of the last step.

With a pipe (``pipe=``), the claws touch it at the contact stroke and then press on it through a
stiff, damped, unilateral contact (:mod:`pipeclamp.contact.dynamics`): its generalized force on s
joins the equation of motion, and the contact's loss is integrated along for the energy balance.

In every run the energy terms are quadratures of the same integrator (exact to its tolerance, not
sums over the output grid): the cylinder's work (net), the work it delivers where its power is
positive (supply work), and the moment's work (:attr:`ForwardResult.energy`).

A force given as samples carries the sampling's error into the motion: the force of a Table 1
profile with cubic STEP ramps (whose acceleration has kinks) sampled every 1 ms brings the profile
back to about 1e-5 m, every 0.25 ms to about 1e-6 m. :func:`profile_force` gives the force of a
closed-form profile as a function of time, which brings it back to the integrator's tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .csvio import read_columns, time_series
from .errors import InputError
from .functions import loop_functions
from .integration import OPTIONS as INTEGRATOR_OPTIONS, guarded
from .numeric import MAX_FORCE
from .params import parameter_vector

#: Relative and absolute tolerances of the integrator.
RTOL, ATOL = 1e-12, 1e-14
#: Most output steps of a forward run (each is one integrator call): its time budget.
MAX_STEPS = 100_000
#: Fewest output steps of a forward run (a dt longer than the run's half means nothing).
MIN_STEPS = 2
#: The same with a contact (stiff and only piecewise smooth).
CONTACT_RTOL, CONTACT_ATOL = 1e-10, 1e-13
#: The integrator's states before the contact's: s, sdot, then the cylinder's work, its supply work and
#: the moment's work (J).
N_ENERGY = 5


class CASADI_OPS:
    """``where``/``clip`` on CasADi expressions, for closed-form profiles of symbolic time."""

    @staticmethod
    def where(c, a, b):
        return ca.if_else(c, a, b)

    @staticmethod
    def clip(x, lo, hi):
        return ca.fmin(ca.fmax(x, lo), hi)


def profile_force(hand, profile, moment: float = 0.0) -> ca.Function:
    """The equivalent model's cylinder force along a closed-form profile, as a function of time.

    ``F(t)`` (N) of t (s), exact between the samples: driving :func:`forward` with it gives the
    profile back to the integrator's tolerance.
    """
    if profile.motion is None:
        raise InputError(f"profile {profile.name}: has no closed form; drive with its sampled force instead")
    fns = loop_functions(hand.loop)
    ratio = fns.role("ratio")
    p = ca.DM(parameter_vector(hand, fns.params))
    t = ca.MX.sym("t")
    s, v, a = profile.motion(t, CASADI_OPS)
    r = ratio(s=ca.fmin(ca.fmax(s, hand.stroke[0]), hand.stroke[1]), params=p)
    g, g1 = r["dphi1_ds"], r["d2phi1_ds2"]
    c = hand.claws
    F = (c * hand.J1 * g * g + hand.m_rod) * a + c * hand.J1 * g * g1 * v * v + c * moment * g
    return ca.Function("profile_force", [t], [F], ["t"], ["force"])


@dataclass(frozen=True)
class ForwardResult:
    """t (s), s (m), sdot (m/s), sddot (m/s^2), force (N) on the grid, up to where the run stopped.

    ``end``: "stroke end" / "stroke start" where the rod reached that end of its stroke (at
    ``t[-1]``), else "duration". ``contact`` (with a pipe): arrays on the grid ``clamp_force`` (N,
    both claws), ``contact_moment`` (N*m per arm, Eq. 9's M), ``normal_forces`` (N, per claw, one
    row per face), ``gaps`` (m, per face), ``impulse`` (N*s, of the contact's generalized force
    on s), ``cylinder_work``, ``kinetic_energy``,
    ``contact_energy``, ``contact_loss``, ``moment_work`` (J), and the contact instant
    ``t_contact`` (s, None if not reached), ``sdot_contact`` (m/s), ``s_contact`` (m), ``pipe``,
    ``warnings`` (a contact too near the stroke end, :attr:`pipeclamp.contact.Contact.warnings`).
    ``energy``: arrays on the grid (J, from 0 at t = 0) ``cylinder_work`` (the integral of F*sdot),
    ``supply_work`` (the integral of max(F*sdot, 0): what the cylinder delivers while it drives;
    ``supply_work - cylinder_work`` is the work the load did back on it), ``moment_work`` (of Eq. 9's
    moment, -claws*M*dphi1/ds*sdot) and ``kinetic_energy`` (of the equivalent model, 0 at rest).
    """

    hand: str
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    force: np.ndarray
    end: str
    contact: dict | None = None
    energy: dict | None = None

    @property
    def end_time(self) -> float:
        return float(self.t[-1])


def force_table(t, force) -> tuple[np.ndarray, np.ndarray]:
    """Validate a force time series (t in s, increasing; force in N, finite)."""
    return time_series(t, force, "force table", "force")


def read_force_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """A force time series from a CSV file with the columns t (s) and force (N)."""
    cols = read_columns(path, ("t", "force"), (), "force file")
    return force_table(cols["t"], cols["force"])


#: A force more than this many times the supply pressure's force on the bore is out of proportion to the hand.
FORCE_PROPORTION = 10.0


def _advice(hand, force) -> str:
    """What to change when the forward run's integrator fails: the force, where it is out of
    proportion to the hand (more than :data:`FORCE_PROPORTION` times the supply pressure's force on
    the bore, p_s A), else the design's masses (:data:`pipeclamp.integration.DESIGN_ADVICE`)."""
    from .integration import DESIGN_ADVICE

    if isinstance(force, tuple):
        peak, what, option = float(np.max(np.abs(force[1]))), "the force table's largest force", "--force-csv"
    elif isinstance(force, (int, float)):
        peak, what, option = abs(float(force)), "the force", "--force"
    else:
        return DESIGN_ADVICE
    hyd = hand.hydraulics
    area = hand.cylinder.bore_area
    if hyd is None or not area > 0:
        return DESIGN_ADVICE
    supply = hyd.supply_pressure * area
    if not peak > FORCE_PROPORTION * supply:
        return DESIGN_ADVICE
    return (f"{what}, {peak:.4g} N, is {peak / supply:.3g} times what the supply pressure exerts on the bore "
            f"({supply:.4g} N = {hyd.supply_pressure / 1e6:.4g} MPa x {area:.4g} m^2): give a force ({option}) in "
            f"proportion to the hand")


def _step_function(hand, force, contact=None, tilt_deg: float = 0.0):
    """The integrator over one step, (x0, p = (t0, h, moment)) -> x(t0 + h) for x = (s, sdot, cylinder
    work, supply work, moment work) (J; with a contact model also the contact's loss, J, and impulse,
    N*s), and the model's acceleration, force and equivalent mass (and the contact's outputs) as a
    Function of (x, tau, t0, h, moment). ``tilt_deg``: the links' weight, Q_g(s) of
    :func:`pipeclamp.gravity.casadi_generalized_force`, joins the generalized forces."""
    claws = hand.claws
    fns = loop_functions(hand.loop)
    ratio = fns.role("ratio")
    p = ca.DM(parameter_vector(hand, fns.params))
    x = ca.MX.sym("x", N_ENERGY if contact is None else N_ENERGY + 2)
    tau = ca.MX.sym("tau")
    t0, h, moment = ca.MX.sym("t0"), ca.MX.sym("h"), ca.MX.sym("moment")
    t = t0 + h * tau
    if isinstance(force, ca.Function):
        F = force(t)
    elif isinstance(force, tuple):
        tt, ff = force
        # a cubic spline through the samples (straight lines for fewer than 8), held at the end values beyond them
        kind = "bspline" if len(tt) >= 8 else "linear"
        F = ca.interpolant("force", kind, [tt], ff)(ca.fmin(ca.fmax(t, tt[0]), tt[-1]))
    else:
        F = ca.MX(float(force))
    r = ratio(s=x[0], params=p)
    g, g1 = r["dphi1_ds"], r["d2phi1_ds2"]
    Q = 0.0
    if contact is not None:
        ct = contact.terms(x[0], x[1])
        Q = ct["Q"]
    Qg = 0.0
    if tilt_deg:
        from .gravity import casadi_generalized_force

        Qg = casadi_generalized_force(hand, x[0], tilt_deg)
    sddot = (F + Q + Qg - claws * hand.J1 * g * g1 * x[1] ** 2 - claws * moment * g) / (claws * hand.J1 * g * g + hand.m_rod)
    power = F * x[1]
    rates = [x[1], sddot, power, ca.fmax(power, 0), -claws * moment * g * x[1]]
    outs = [sddot, F, claws * hand.J1 * g * g + hand.m_rod]
    if contact is not None:
        rates += [ct["loss_rate"], -Q]
        outs += [Q, ct["moment"], ct["energy"], *ct["normal"], *ct["gap"]]
    ode = ca.vertcat(*rates) * h
    dae = {"x": x, "t": tau, "p": ca.vertcat(t0, h, moment), "ode": ode}
    opts = {"reltol": RTOL, "abstol": ATOL, **INTEGRATOR_OPTIONS}
    if contact is not None:  # a stiff, lightly damped contact: BDF of order <= 2 (A-stable), more steps per call
        opts.update({"max_multistep_order": 2, "max_num_steps": 200000, "reltol": CONTACT_RTOL, "abstol": CONTACT_ATOL})
    integ = guarded(ca.integrator("forward", "cvodes", dae, 0.0, 1.0, opts),
                    f"hand '{hand.name}': the forward run's integrator (CVODES)", _advice(hand, force))
    acc = ca.Function("acc", [x, tau, t0, h, moment], outs)
    return integ, acc


def forward(hand, force, duration: float, moment: float = 0.0, dt: float = 1e-3, pipe=None,
            tilt_deg: float = 0.0) -> ForwardResult:
    """Integrate the equivalent model from rest at the stroke start.

    ``force``: a constant cylinder force (N, positive extending), a CasADi Function of time (for
    example :func:`profile_force`), or a table ``(t, force)`` (s, N),
    interpolated by a cubic spline through its samples (linearly if there are fewer than 8) and
    held at its end values beyond them;
    ``duration`` (s); ``moment`` (N*m per arm, Eq. 9's M: a generalized force -M on phi1); ``dt`` (s)
    the output grid; ``pipe`` (a catalogue name, an outside diameter in m, or a Pipe): the claws
    press on it after contact (module docstring); ``tilt_deg``: the deck's heel, deg (the links'
    weight, Q_g(s) of :mod:`pipeclamp.gravity`, in the equation of motion; with a pipe too, its
    energy balance then takes the links' work from their positions, ``contact["gravity_work"]``).
    """
    from .gravity import check_tilt, gravity_work

    tilt_deg = check_tilt(tilt_deg)
    for name, x, unit in (("duration", duration, "s"), ("dt", dt, "s")):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or x <= 0:
            raise InputError(f"{name}: must be a finite number > 0 {unit}, got {x!r}")
    if isinstance(moment, bool) or not isinstance(moment, (int, float)) or not math.isfinite(moment):
        raise InputError(f"moment: must be a finite number in N*m, got {moment!r}")
    if isinstance(force, tuple):
        force = force_table(*force)
        if np.max(np.abs(force[1])) > MAX_FORCE:
            raise InputError(f"the force table: every force must be within +-{MAX_FORCE:g} N, got "
                             f"{float(force[1][np.argmax(np.abs(force[1]))]):g} N")
    elif isinstance(force, ca.Function):
        pass
    elif isinstance(force, bool) or not isinstance(force, (int, float)) or not math.isfinite(force):
        raise InputError(f"force: must be a finite number in N, got {force!r}")
    elif abs(force) > MAX_FORCE:
        raise InputError(f"force: must be within +-{MAX_FORCE:g} N, got {force:g} N")
    steps = duration / dt
    if steps < MIN_STEPS:
        raise InputError(f"dt: {dt:g} s is coarser than the {duration:.6g} s run / {MIN_STEPS} (a forward run has at "
                         f"least {MIN_STEPS} steps); use dt <= {duration / MIN_STEPS:.3g} s")
    if not steps <= MAX_STEPS:
        raise InputError(
            f"duration: {duration:g} s in steps of dt = {dt:g} s is {steps:.3g} steps, more than the {MAX_STEPS} a "
            f"forward run may have; shorten it or use dt >= {duration / MAX_STEPS:.3g} s"
        )
    model = s_contact = None
    hit = None
    if pipe is not None:
        from .contact.dynamics import contact_model
        from .contact.solve import contact as solve_contact

        model = contact_model(hand, pipe)
        first = solve_contact(hand, model.pipe)
        s_contact = first.s_contact
    integ, acc = _step_function(hand, force, model, tilt_deg)
    s0, s1 = hand.stroke
    n = max(1, int(math.ceil(steps - 1e-9)))
    h = duration / n
    ts, xs = [0.0], [np.array([s0] + [0.0] * (N_ENERGY - 1 + (2 if model else 0)))]
    end = "duration"
    for k in range(n):
        x0 = xs[-1]
        xf = np.asarray(integ(x0=x0, p=[ts[-1], h, moment])["xf"]).ravel()
        if model is not None and hit is None and (xf[0] >= s_contact or xf[N_ENERGY + 1] > 0):
            hit = _first_contact(integ, x0, ts[-1], h, moment, s_contact)
        if not (s0 <= xf[0] <= s1):
            target = s1 if xf[0] > s1 else s0
            end = "stroke end" if target == s1 else "stroke start"
            hk = _time_to_reach(integ, x0, ts[-1], h, moment, target)
            xf = np.asarray(integ(x0=x0, p=[ts[-1], hk, moment])["xf"]).ravel()
            xf[0] = target
            ts.append(ts[-1] + hk)
            xs.append(xf)
            break
        ts.append((k + 1) * h)
        xs.append(xf)
    t = np.array(ts)
    X = np.array(xs)
    outs = [np.asarray(v) for v in acc.map(len(t))(X.T, 0.0, t, 1.0, moment)]
    a, F, meq = (v.ravel() for v in outs[:3])
    energy = {"cylinder_work": X[:, 2], "supply_work": X[:, 3], "moment_work": X[:, 4],
              "kinetic_energy": 0.5 * meq * X[:, 1] ** 2}
    info = None
    if model is not None:
        Q, Mc, Ec = (v.ravel() for v in outs[3:6])
        faces = hand.claw.faces
        normal = np.array([v.ravel() for v in outs[6:6 + faces]])
        gaps = np.array([v.ravel() for v in outs[6 + faces:6 + 2 * faces]])
        info = {
            "pipe": model.pipe, "s_contact": s_contact, "warnings": first.warnings,
            "t_contact": None if hit is None else hit[0], "sdot_contact": None if hit is None else hit[1],
            "clamp_force": hand.claws * np.sum(normal, axis=0), "contact_moment": Mc, "generalized_force": Q,
            "normal_forces": normal, "gaps": gaps, "cylinder_work": X[:, 2], "contact_loss": X[:, N_ENERGY],
            "moment_work": X[:, 4], "impulse": X[:, N_ENERGY + 1], "kinetic_energy": energy["kinetic_energy"],
            "contact_energy": Ec,
            "gravity_work": gravity_work(hand, X[:, 0], tilt_deg),
        }
    return ForwardResult(hand.name, t, X[:, 0], X[:, 1], a, F, end, info, energy)


def _first_contact(integ, x0, t0, h, moment, s_contact, parts: int = 64) -> tuple[float, float]:
    """(t, sdot) where s first reaches ``s_contact`` within the step from ``t0`` (the claws may strike
    and rebound inside one output step): sub-steps of h/parts, then Newton inside the first that crosses."""
    x, t, hs = np.asarray(x0, dtype=float), t0, h / parts
    for _ in range(parts):
        xn = np.asarray(integ(x0=x, p=[t, hs, moment])["xf"]).ravel()
        if xn[0] >= s_contact:
            hc = _time_to_reach(integ, x, t, hs, moment, s_contact)
            xc = np.asarray(integ(x0=x, p=[t, hc, moment])["xf"]).ravel()
            return t + hc, float(xc[1])
        x, t = xn, t + hs
    return t, float(x[1])  # a graze shorter than a sub-step


def _time_to_reach(integ, x0, t0, h, moment, target) -> float:
    """The step length (<= h) after which s reaches ``target``: Newton on s(hk) - target."""
    lo, hi = 0.0, h
    hk = h
    for _ in range(60):
        x = np.asarray(integ(x0=x0, p=[t0, hk, moment])["xf"]).ravel()
        err = x[0] - target
        if abs(err) <= 1e-14:
            break
        # keep a bracket so that a poor Newton step cannot leave it
        if (err > 0) == (target > x0[0]):
            hi = hk
        else:
            lo = hk
        step = err / x[1] if x[1] != 0 else float("inf")
        nxt = hk - step
        hk = nxt if lo < nxt < hi else 0.5 * (lo + hi)
    return hk
