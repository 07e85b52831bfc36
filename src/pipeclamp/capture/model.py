"""The capture as one system of ordinary differential equations: the stand and every hand's drive.

State z = (q (3), q' (3) of the stand, :mod:`.stand`; then per hand its drive's state; then the
energy integrals). Each hand is driven either

* ``valve``: its hydraulic drive (:class:`pipeclamp.drive.Plant`, the generated right-hand side
  with the equivalent model) under a position controller, here continuous in time:
  u = clip(u_ff(s_ref, s_ref', s_ref'') + k_s (s_ref - s) + k_v (s_ref' - s'), -1, 1), the
  feedforward the drive's generated inverse model and the gains its defaults
  (:func:`pipeclamp.drive.control.default_gains`); the reference extends the rod at Table 1's
  extend speed (or the stroke in one second) from the hand's start time t_k, the speed ramped up
  by a cubic STEP over ``RAMP`` s, and stops at the stroke end. Once the claws hold the pipe the
  position error grows and the valve opens fully: the cylinder presses at the supply pressure.
* ``force``: the cylinder force of the supply pressure on the bore less the return pressure on the
  annulus (:func:`pipeclamp.contact.statics.cylinder_force`), ramped by a cubic STEP over ``RAMP`` s
  from t_k, on the equivalent model (Eq. 9-11) m_eq s'' + claws J1 g g' s'^2 = F + Q_s, with a
  stiff end stop at each stroke end (k ``STOP_STIFFNESS`` times the overtravel, its energy stored).

The claws' contact (:mod:`.claws`) gives the generalized forces on the stand (Q_q) and on s (Q_s);
Q_s enters the drive as the moment M = -Q_s / (claws dphi1/ds) on each arm (Eq. 9's convention;
the drive's ``moment`` input), so that the drive's moment power -claws M g s' is Q_s s'.

A shared supply (:mod:`pipeclamp.supply.shared`): hands of the valve drive that name one pump supply
share one supply state (its pressure and its pump's flow, two states after the hands' drive states),
every one of their valves at its pressure, its flow the sum of their valves' P-port flows; four more
integrals per shared supply after the energy integrals, its flows (pump delivery, valves' inflow,
bleed, relief; m^3) for its volume balance. Hands on supplies of their own are as they were.

Energy integrals: per hand the cylinder's work (the piston's, (p_bore A_bore - p_annulus A_annulus)
s' for the valve drive; F s' for the force drive), the seal's loss and the end stop's work; the
contacts' loss and the friction's loss. The balance, with KE = T_stand + sum m_eq s'^2/2,

    W_cyl - W_seal + W_stop + W_gravity = KE - KE_0 + E_contact + L_contact + L_friction,

W_gravity = V_0 - V, is printed with its residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..contact.kinematics import claw_kinematics
from ..functions import loop_functions
from ..params import parameter_vector
from . import stand as _stand
from .claws import HandPlane, contact_terms

#: The ramp of the reference speed (valve) or of the force (force drive), s.
RAMP = 0.05
#: End-stop stiffness of the force drive, N/m.
STOP_STIFFNESS = 1e8
#: A hand that never starts has this start time, s.
NEVER = 1e9
#: Drives.
DRIVES = ("valve", "force")


def smooth_step(x):
    """The cubic STEP 3x^2 - 2x^3 on [0, 1], 0 below and 1 above."""
    y = ca.fmin(ca.fmax(x, 0), 1)
    return y * y * (3 - 2 * y)


def reference(hand, tau):
    """(s_ref, s_ref', s_ref'') at time ``tau`` after the hand's start (module docstring)."""
    s0, s1 = hand.stroke
    v = hand.table1.extend_speed if hand.table1 is not None else (s1 - s0)
    x = ca.fmin(ca.fmax(tau / RAMP, 0), 1)
    ramp_s = v * RAMP * (x ** 3 - 0.5 * x ** 4)
    s = s0 + ca.if_else(tau < RAMP, ramp_s, v * (tau - 0.5 * RAMP))
    sd = v * smooth_step(tau / RAMP)
    sdd = ca.if_else(ca.logic_and(tau > 0, tau < RAMP), v * 6 * x * (1 - x) / RAMP, 0)
    beyond = s >= s1
    return ca.if_else(beyond, s1, s), ca.if_else(beyond, 0, sd), ca.if_else(beyond, 0, sdd)


@dataclass
class HandModel:
    plane: HandPlane
    drive: str
    nx: int
    x0: np.ndarray
    plant: object = None
    close_force: float = 0.0
    state_names: tuple = ()
    #: the index of its shared supply in the build's ``supplies`` (None: its own supply)
    supply: int | None = None


def build(stand, planes, drive: str = "valve", fixed: bool = False, friction: bool = True, dt_control: float = 1e-3):
    """The system's right-hand side and outputs as CasADi Functions, and the initial drive states.

    Returns (ode Function (z, t, tstart) -> zdot, outputs Function (z, t, tstart) -> dict, hands list,
    sizes; sizes["supplies"]: the shared supplies). ``fixed``: the stand's centre nailed (q'' = 0)."""
    from ..supply.shared import P_SUPPLY, Q_PUMP, shared_supplies

    supplies = shared_supplies([pl.hand for pl in planes]) if drive == "valve" else []
    on_supply = {h: k for k, sup in enumerate(supplies) for h in sup.hands}
    hands = []
    for pl in planes:
        h = pl.hand
        if drive == "valve":
            from ..drive import Plant
            from ..drive.plant import STATE

            plant = Plant(h)
            x0 = np.asarray(plant.initial_state(), dtype=float)
            hands.append(HandModel(pl, drive, len(x0), x0, plant, state_names=tuple(STATE),
                                   supply=on_supply.get(h.name)))
        else:
            from ..contact.statics import cylinder_force

            F, _ = cylinder_force(h)
            hands.append(HandModel(pl, drive, 2, np.array([h.stroke[0], 0.0]), None, F, ("s", "sdot")))
    nh = len(hands)
    n_drive = sum(hm.nx for hm in hands) + 2 * len(supplies)
    n_int = 3 * nh + 2 + 4 * len(supplies)
    nz = 6 + n_drive + n_int
    z = ca.SX.sym("z", nz)
    t = ca.SX.sym("t")
    tstart = ca.SX.sym("tstart", nh)
    q, qd = z[0:3], z[3:6]
    Qq = ca.SX.zeros(3)
    rates, outs = [], {}
    ints = []
    energy = closs = floss = 0
    ke = 0
    off = 6
    sup_x = [z[6 + n_drive - 2 * (len(supplies) - k):6 + n_drive - 2 * (len(supplies) - k) + 2]
             for k in range(len(supplies))]
    sup_flow = [0] * len(supplies)
    for i, hm in enumerate(hands):
        h = hm.plane.hand
        x = z[off:off + hm.nx]
        off += hm.nx
        if hm.supply is not None:  # the valve at the shared supply's pressure, the pump's flow the shared one
            x = ca.vertcat(x[:P_SUPPLY], sup_x[hm.supply][0], x[P_SUPPLY + 1:Q_PUMP], sup_x[hm.supply][1],
                           x[Q_PUMP + 1:])
        s, sdot = x[0], x[1]
        ct = contact_terms(hm.plane, q, qd, s, sdot, stand.ro, friction)
        Qq = Qq + ct["Qq"]
        energy = energy + ct["energy"]
        closs = closs + ct["contact_loss"]
        floss = floss + ct["friction_loss"]
        kin = claw_kinematics(h)
        _, _, g, g1, _ = kin.symbolic(ca.fmin(ca.fmax(s, h.stroke[0]), h.stroke[1]))
        tau = t - tstart[i]
        if hm.drive == "valve":
            plant = hm.plant
            p = ca.DM(plant.params)
            moment = -ct["Qs"] / (h.claws * g)
            sr, sdr, sddr = reference(h, tau)
            ff = plant.functions.feedforward(s=sr, sdot=sdr, sddot=sddr, moment=0, params=p)
            gains = _gains(plant, dt_control)
            u = ca.fmin(ca.fmax(ff["u"] + gains.position * (sr - s) + gains.speed * (sdr - sdot), -1), 1)
            res = plant.functions.rhs(x=x, u=u, moment=moment, params=p)
            xdot = res["xdot"]
            if hm.supply is not None:  # its own supply's states stay put; the shared one follows its valves
                sup_flow[hm.supply] = sup_flow[hm.supply] + res["q_supply"]
                xdot = ca.vertcat(xdot[:P_SUPPLY], 0, xdot[P_SUPPLY + 1:Q_PUMP], 0, xdot[Q_PUMP + 1:])
            rates.append(xdot)
            outs[f"{h.name}:p_supply"] = x[P_SUPPLY]
            ints += [res["power_piston"], res["power_seal"], res["power_stop"]]
            ke = ke + 0.5 * res["m_eq"] * sdot ** 2
            names = hm.state_names
            outs[f"{h.name}:p_bore"] = x[names.index("p_bore")]
            outs[f"{h.name}:p_annulus"] = x[names.index("p_annulus")]
            outs[f"{h.name}:force"] = res["force"]
            outs[f"{h.name}:u"] = u
        else:
            fns = loop_functions(h.loop)
            r = fns.role("ratio")(s=ca.fmin(ca.fmax(s, h.stroke[0]), h.stroke[1]),
                                  params=ca.DM(parameter_vector(h, fns.params)))
            g, g1 = r["dphi1_ds"], r["d2phi1_ds2"]
            meq = h.claws * h.J1 * g * g + h.m_rod
            F = hm.close_force * smooth_step(tau / RAMP)
            lo, hi = h.stroke
            over = ca.fmax(lo - s, 0) - ca.fmax(s - hi, 0)  # positive pushes toward increasing s
            Fstop = STOP_STIFFNESS * over
            sdd = (F + ct["Qs"] + Fstop - h.claws * h.J1 * g * g1 * sdot ** 2) / meq
            rates.append(ca.vertcat(sdot, sdd))
            ints += [F * sdot, 0, 0]
            energy = energy + 0.5 * STOP_STIFFNESS * (ca.fmax(lo - s, 0) ** 2 + ca.fmax(s - hi, 0) ** 2)
            ke = ke + 0.5 * meq * sdot ** 2
            outs[f"{h.name}:force"] = F
        outs[f"{h.name}:s"] = s
        outs[f"{h.name}:sdot"] = sdot
        outs[f"{h.name}:X"] = ca.vertcat(*_horizontal(q, hm.plane.height))
        outs[f"{h.name}:claw_normal"] = ca.vertcat(*ct["claw_normal"])
        outs[f"{h.name}:contact"] = ca.vertcat(*[ca.fmin(*gj) if len(gj) > 1 else gj[0] for gj in ct["gaps"]])
        outs[f"{h.name}:Qs"] = ct["Qs"]
    if fixed:
        qdd = ca.SX.zeros(3)
    else:
        qdd = _stand.equations_of_motion(stand, q, qd, Qq)
    T, V = _stand.energies(stand, q, qd)
    ints += [closs, floss]
    for k, sup in enumerate(supplies):
        st = sup.terms(sup_x[k], sup_flow[k])
        rates += [st["d_p_supply"], st["d_q_pump"]]
        ints += [sup_x[k][1], sup_flow[k], st["q_bleed"], st["q_relief"]]
        outs[f"supply.{sup.name}:p_supply"] = sup_x[k][0]
        outs[f"supply.{sup.name}:q_pump"] = sup_x[k][1]
        outs[f"supply.{sup.name}:q_valves"] = sup_flow[k]
    zdot = ca.vertcat(qd, qdd, *rates, *ints)
    outs.update({"kinetic": ke + T, "potential": V, "contact_energy": energy, "stand_kinetic": T})
    ode = ca.Function("capture_ode", [z, t, tstart], [zdot])
    keys = list(outs)
    out_fn = ca.Function("capture_out", [z, t, tstart], [outs[k] for k in keys], ["z", "t", "tstart"], keys)
    return ode, out_fn, hands, {"nz": nz, "n_drive": n_drive, "n_int": n_int, "supplies": supplies}


_GAINS: dict = {}


def _gains(plant, dt_control: float):
    """The drive's default position-controller gains (:func:`pipeclamp.drive.control.default_gains`, from a
    frequency response: a tenth of a second a hand), once per plant and control step in a process."""
    from ..drive.control import default_gains

    key = (plant.hand.digest, tuple(float(x) for x in np.asarray(plant.params, dtype=float).ravel()), float(dt_control))
    if key not in _GAINS:
        _GAINS[key] = default_gains(plant, dt_control)
    return _GAINS[key]


def _horizontal(q, h):
    c = _stand.axis_point(q, h)
    return c[0], c[1]
