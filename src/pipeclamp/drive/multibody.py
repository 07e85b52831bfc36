"""The drive on the multibody model: the cylinder force drives every link, joint friction included.

The multibody model (:mod:`pipeclamp.model`, every link's mass and inertia, ADAMS-style joint
friction) gives the cylinder force that a motion (s, sdot, sddot) needs; with friction that force
is not linear in sddot. So the drive becomes a DAE: the acceleration ``a`` is an algebraic
variable fixed by ``F_multibody(s, sdot, a, M) = F + F_stop`` (the cylinder's and the end
stops' forces, which do not depend on a), and IDAS integrates it with the drive's valve, oil and
chamber equations unchanged (the generated ``<loop>_drive`` right-hand side). The kinematics is
evaluated at s clipped onto the stroke, as in the drive.

With a heel (``tilt_deg``, :mod:`pipeclamp.gravity`) every link's weight enters its Newton-Euler
equations (the multibody function's ``gravity_x``, ``gravity_y``): the hand's force is the mean of
the two mirrored claws' runs, each with gravity as its claw sees it
(:func:`pipeclamp.gravity.multibody_parameter_sets`), as :func:`pipeclamp.model.evaluate_multibody`
takes it. The drive's own equations get the weight's moment too (:class:`~.plant.Plant`), so that
the integral ``moment_work`` holds the links' work as in the equivalent drive.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..functions import multibody_function
from ..params import parameter_vector
from ..integration import OPTIONS as INTEGRATOR_OPTIONS, guarded
from .plant import INTEGRALS, MAX_STEPS_BETWEEN_OUTPUTS, STATE
from .run import finish_run, run_setup

#: Tolerances of IDAS on the scaled states.
RTOL, ATOL = 1e-9, 1e-10


def simulate_valve_multibody(hand, command, duration, moment, dt, s0, source, friction: bool = True,
                             tilt_deg: float = 0.0):
    """:func:`pipeclamp.drive.simulate_valve` on the multibody model (same arguments)."""
    from ..gravity import multibody_parameter_sets

    plant, moment, dt, fn, label, duration, s0 = run_setup(hand, command, duration, moment, dt, s0, source, tilt_deg)
    mb, names = multibody_function(hand.loop)
    pm = parameter_vector(hand, names)
    if not friction:
        for k in ("mu_static", "mu_dynamic"):
            pm[names.index(("hand", k))] = 0.0
    sets = multibody_parameter_sets(hand, pm, names, plant.tilt_deg)
    nx, ni = len(STATE), len(INTEGRALS)
    xs = ca.DM(plant.state_scale)
    z = ca.MX.sym("z", nx + ni)
    acc = ca.MX.sym("a")
    t = ca.MX.sym("t")
    p = ca.MX.sym("p", 2)
    x = z[:nx] * xs
    u = p[0] if fn is None else fn(t)
    res = plant.functions.rhs(x=x, u=u, moment=plant.total_moment(x[0], p[1]), params=ca.DM(plant.params))
    a_scale = plant.state_scale[1] / 0.01  # speed scale over 10 ms
    s_k = ca.fmin(ca.fmax(x[0], hand.stroke[0]), hand.stroke[1])
    f_mb = _hand_force(mb, sets, s=s_k, sdot=x[1], sddot=acc * a_scale, moment=p[1])
    f_scale = plant.values["p_s"] * plant.values["A_bore"]
    alg = (f_mb - res["force"] - res["stop_force"]) / f_scale
    xdot = ca.vertcat(x[1], acc * a_scale, res["xdot"][2:])
    rates = ca.vertcat(*[res[k] for k in INTEGRALS]) / ca.DM(plant.integral_scale)
    dae = {"x": z, "z": acc, "t": t, "p": p, "ode": ca.vertcat(xdot / xs, rates), "alg": alg}
    n = max(1, int(math.ceil(duration / dt - 1e-9)))
    grid = np.linspace(0.0, duration, n + 1)
    integ = guarded(ca.integrator(f"drive_mb_{hand.name}", "idas", dae, 0.0, grid[1:].tolist(),
                                  {"reltol": RTOL, "abstol": ATOL, "max_num_steps": MAX_STEPS_BETWEEN_OUTPUTS,
                                   **INTEGRATOR_OPTIONS}),
                    f"hand '{hand.name}': the drive's DAE integrator (IDAS)")
    x0 = plant.initial_state(s0, moment)
    u_const = float(command) if fn is None else 0.0
    out = integ(x0=plant.pack(x0), z0=0.0, p=[u_const, moment])
    X, I = plant.unpack(out["xf"])
    X = np.vstack([x0, X])
    I = np.vstack([np.zeros(ni), I])
    a = np.concatenate([[np.nan], np.asarray(out["zf"]).ravel() * a_scale])
    U = np.full(len(grid), u_const) if fn is None else np.asarray(fn.map(len(grid))(grid.reshape(1, -1))).ravel()
    run = finish_run(plant, label, grid, X, U, I, moment, model="multibody")
    # the acceleration of the multibody model (at t = 0 from its consistent initial value)
    a[0] = _initial_acceleration(mb, sets, run, hand, moment)
    run.aux["sddot"] = a
    return run


def _hand_force(mb, sets, **inputs):
    """The hand's multibody force: the run with the parameters ``sets[0]``, or under a heel the mean of
    the claws' runs (:func:`pipeclamp.gravity.multibody_parameter_sets`)."""
    forces = [mb(params=ca.DM(p), **inputs)["force_multibody"] for p in sets]
    return forces[0] if len(forces) == 1 else sum(forces) / len(forces)


def _initial_acceleration(mb, sets, run, hand, moment) -> float:
    """The multibody acceleration at t = 0: Newton on F_multibody(a) = F + F_stop."""
    s0 = float(np.clip(run.x[0, 0], *hand.stroke))
    target = float(run.aux["force"][0] + run.aux["stop_force"][0])
    a = 0.0
    for _ in range(30):
        f = float(_hand_force(mb, sets, s=s0, sdot=0.0, sddot=a, moment=moment))
        df = (float(_hand_force(mb, sets, s=s0, sdot=0.0, sddot=a + 1e-3, moment=moment)) - f) / 1e-3
        if df == 0:
            break
        step = (f - target) / df
        a -= step
        if abs(step) <= 1e-12 * max(1.0, abs(a)):
            break
    return a
