"""Gravity on the links (a heeled deck) in the drive, the forward run with a pipe and the hydraulic and
multibody optimizers: energy balances with the links' work from their positions, the holding force at
rest against finite differences of the potential, Newton-Euler against the equivalent model, a level
deck as before."""

import numpy as np
import pytest

from pipeclamp import gravity as G
from pipeclamp.drive import simulate_valve, track
from pipeclamp.drive.plant import Plant
from pipeclamp.errors import InputError


def _dV_ds(h, s, tilt, ds=1e-6):
    """dV/ds by a central difference of the potential from the link positions."""
    return (G.potential_energy(h, s + ds, tilt) - G.potential_energy(h, s - ds, tilt)) / (2 * ds)


def _mechanical_balance(h, r):
    """piston work - seal loss + stops + moment work (the links' included) - kinetic energy at the end (J)."""
    st = h.state(np.clip(r.state("s")[-1], *h.stroke))
    kinetic = 0.5 * (h.claws * h.J1 * st.dphi1_ds**2 + h.m_rod) * r.state("sdot")[-1] ** 2
    work = (r.integral("piston_work") - r.integral("seal_friction_loss") + r.integral("stop_work")
            + r.integral("moment_work"))[-1]
    return work - kinetic


@pytest.mark.slow
@pytest.mark.parametrize("tilt", [20.0, -20.0])
def test_valve_drive_with_a_heel_closes_its_energy_balance(design, tilt):
    # the weight's work as the summary gives it (V(start) - V(end) from the link positions) and as CVODES
    # integrates its moment (moment_work, no other moment), against the integral of Q_g(s) ds (the links'
    # velocities, not their positions) by quadrature along the run's s; the mechanism's balance closes with it
    from scipy.integrate import quad

    h = design.hand("master")
    r = simulate_valve(h, 0.6, duration=1.0, tilt_deg=tilt)
    sm = r.summary()
    s0, s1 = np.clip(r.state("s")[[0, -1]], *h.stroke)
    work = quad(lambda s: G.generalized_force(h, s, tilt), s0, s1, epsabs=0.0, epsrel=1e-12, limit=200)[0]
    assert abs(work) > 0.1 and sm["gravity_work_J"] == pytest.approx(work, rel=1e-10)
    assert r.integral("moment_work")[-1] == pytest.approx(work, rel=1e-8)
    assert abs(_mechanical_balance(h, r)) <= 1e-5 * r.integral("piston_work").max()
    assert any("heel" in n for n in sm["notes"])


@pytest.mark.parametrize("name", ["master", "adjusting"])
def test_drive_at_rest_holds_the_links_weight_by_minus_q_g(design, name):
    # the plant's start at rest in mid-stroke: its chambers push with dV/ds (central difference of V, not
    # Q_g), and the rod does not accelerate
    h = design.hand(name)
    tilt, s0 = 25.0, float(np.mean(h.stroke))
    plant = Plant(h, tilt)
    x0 = plant.initial_state(s0)
    r = plant.rhs(x0, 0.0)
    pressure_force = x0[5] * h.cylinder.bore_area - x0[6] * h.cylinder.annulus_area
    hold = _dV_ds(h, s0, tilt)
    assert abs(hold) > 1.0 and pressure_force == pytest.approx(hold, rel=1e-7)
    assert abs(r["xdot"][1]) <= 1e-9 * abs(hold) / (h.claws * h.J1 * h.state(s0).dphi1_ds ** 2 + h.m_rod)
    # the weight's moment times the arm's rate is -Q_g: the same moment the optimizers' table holds
    g0 = float(h.state(s0).dphi1_ds)
    assert -h.claws * float(plant.gravity_moment(s0)) * g0 == pytest.approx(G.generalized_force(h, s0, tilt), rel=1e-12)
    # the Jacobian takes the weight's change with s (against a central difference of the right-hand side)
    A, _ = plant.jacobian(x0, 0.0)
    dx = 1e-7
    xp, xm = x0.copy(), x0.copy()
    xp[0] += dx
    xm[0] -= dx
    fd = (plant.rhs(xp, 0.0)["xdot"][1] - plant.rhs(xm, 0.0)["xdot"][1]) / (2 * dx)
    assert A[1, 0] == pytest.approx(fd, rel=1e-5)


def test_level_deck_drive_and_hydraulic_move_are_todays_exactly(design):
    h = design.hand("adjusting")
    a, b = simulate_valve(h, 0.5, duration=0.2), simulate_valve(h, 0.5, duration=0.2, tilt_deg=0.0)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.integrals, b.integrals)
    assert "gravity_work_J" not in b.summary()
    m0, m1 = h.optimize("time", model="hydraulic", intervals=30), h.optimize("time", model="hydraulic", intervals=30,
                                                                           tilt_deg=0.0)
    assert np.array_equal(m0.t, m1.t) and np.array_equal(m0.force, m1.force)


@pytest.mark.slow
def test_multibody_drive_with_a_heel_is_the_equivalent_drive_without_coupler_and_friction():
    # Newton-Euler with each link's weight (the claws' runs averaged, IDAS) against the equivalent drive's
    # Q_g as an arm moment (CVODES), on a hand whose coupler weighs next to nothing
    from drive_designs import replace_in_reference
    from pipeclamp.design import parse_design

    h = parse_design(replace_in_reference("m2 = 0.8\nJ2 = 0.0020", "m2 = 1e-3\nJ2 = 1e-9")).hand("adjusting")
    a = simulate_valve(h, 0.7, duration=0.3, tilt_deg=30.0)
    b = simulate_valve(h, 0.7, duration=0.3, model="multibody", friction=False, tilt_deg=30.0)
    level = simulate_valve(h, 0.7, duration=0.3, model="multibody", friction=False)
    assert np.max(np.abs(a.state("s") - b.state("s"))) < 1e-7
    assert np.max(np.abs(b.state("s") - level.state("s"))) > 1e2 * 1e-7  # the heel shows
    assert b.summary()["gravity_work_J"] == pytest.approx(a.summary()["gravity_work_J"], rel=1e-5)


@pytest.mark.slow
def test_tracking_with_a_heel_carries_the_weight(design):
    # the controller's feedforward and the plant both carry the weight (CasADi's SDIRK step with the
    # weight's moment changing with s); the C step, which holds the moment over a step, refuses it
    from pipeclamp.profiles import Profile

    h = design.hand("adjusting")
    smp = h.optimize("time", s_to=h.stroke[0] + 0.05 * np.ptp(h.stroke)).at_rate(1e-3)  # a short move
    prof = Profile("short", smp.t, smp.s, smp.sdot, smp.sddot)
    with pytest.raises(InputError, match="integrator c"):
        track(h, prof, tilt_deg=30.0, integrator="c")
    heeled = track(h, prof, tilt_deg=30.0)
    sm = heeled.summary()
    assert sm["tracking_error_max_m"] < 1e-3
    assert abs(sm["gravity_work_J"]) > 1e-2
    assert heeled.integral("moment_work")[-1] == pytest.approx(sm["gravity_work_J"], rel=1e-6)


def test_forward_run_with_a_pipe_and_a_heel_closes_its_energy_balance(design):
    from pipeclamp.simulate import simulate_forward

    h = design.hand("adjusting")
    run = simulate_forward(h, 600.0, 0.25, pipe="5in", tilt_deg=-25.0)
    e, c = run.energy_account(), run.contact
    assert c["t_contact_s"] is not None and abs(e["gravity_work_J"]) > 1e-3
    assert c["gravity_work_J"] == e["gravity_work_J"]
    assert abs(e["balance_error_J"]) <= 1e-6 * e["cylinder_work_J"]
    assert abs(c["energy_balance_error_J"]) <= 1e-6 * e["cylinder_work_J"]
    # at rest on the pipe: the clamp of the cylinder's force plus the weight's Q_g at the contact
    assert c["final_clamp_force_N"] == pytest.approx(c["static_clamp_force_N"], rel=1e-4)
    level = simulate_forward(h, 600.0, 0.25, pipe="5in").contact
    assert abs(c["final_clamp_force_N"] - level["final_clamp_force_N"]) > 1e-3 * level["final_clamp_force_N"]


def test_hydraulic_move_with_a_heel_carries_q_g(design):
    h = design.hand("master")
    tilt = 25.0
    mv = h.optimize("time", model="hydraulic", tilt_deg=tilt, intervals=40)
    assert mv.status == "optimal"
    s, v, a = (np.asarray(x, dtype=float) for x in (mv.s, mv.sdot, mv.sddot))
    heeled = h.state(s, v, a, tilt_deg=tilt).force
    assert np.max(np.abs(mv.force - heeled)) <= 1e-6 * np.max(np.abs(heeled))
    # the steady-flow pressure force at the nodes is the level drive's inverse model minus Q_g
    level = np.asarray(Plant(h).feedforward(s, v, a)["force"], dtype=float)
    q = G.generalized_force(h, s, tilt)
    assert np.max(np.abs(np.asarray(mv.drive["pressure_force"]) - (level - q))) <= 1e-6 * np.max(np.abs(q))
    assert np.max(np.abs(q)) > 10.0


@pytest.mark.slow
def test_multibody_moves_with_a_heel_are_newton_euler_with_the_weights(design):
    h = design.hand("master")
    tilt = 30.0
    # minimum time without friction: the move's force is the level multibody force minus Q_g (virtual work)
    mv = h.optimize("time", model="multibody", friction=False, tilt_deg=tilt, intervals=20)
    assert mv.status == "optimal" and mv.tilt_deg == tilt
    s, v, a = mv.s, mv.sdot, mv.sddot
    level = h.state(s, v, a, model="multibody", friction=False).force
    q = G.generalized_force(h, s, tilt)
    assert np.max(np.abs(mv.force - (level - q))) <= 1e-9 * np.max(np.abs(q))
    # slowed to end in step: the rest force the time scaling keeps holds the weight too
    from pipeclamp.optimize.synchronized import time_scaled

    slow = time_scaled(mv, 1.7)
    f = h.state(slow.s, slow.sdot, slow.sddot, model="multibody", friction=False, tilt_deg=tilt).force
    assert np.max(np.abs(slow.force - f)) <= 1e-9 * np.max(np.abs(f))
    # least energy with friction: never below the links' lift over the move; within the force limits on a
    # finer grid (the heeled model evaluated here, apart from the move's own checks)
    me = h.optimize("energy", model="multibody", tilt_deg=tilt, duration=6.0, intervals=20)
    lift = G.potential_energy(h, me.s[-1], tilt) - G.potential_energy(h, me.s[0], tilt)
    assert me.status == "optimal" and lift > 1.0 and me.objective_value >= lift * (1 - 1e-6)
    t, s, v, a = me.sample(10)
    f = h.state(s, v, a, model="multibody", tilt_deg=tilt).force
    assert np.all(f <= me.limits.force_max * (1 + 1e-3)) and np.all(f >= me.limits.force_min * (1 + 1e-3))
    assert np.max(f) > lift / np.ptp(me.s)  # the weight is in the force: the mean lift alone
    # the time domain (a jerk objective): its force is the heeled multibody model's
    mj = h.optimize("jerk", model="multibody", friction=False, tilt_deg=tilt, duration=6.0, intervals=10)
    assert mj.status == "optimal"
    fj = h.state(mj.s, mj.sdot, mj.sddot, model="multibody", friction=False).force - G.generalized_force(h, mj.s, tilt)
    assert np.max(np.abs(mj.force - fj)) <= 1e-9 * np.max(np.abs(fj))


def test_linearize_with_a_heel_holds_the_weight_and_feels_its_slope(design):
    h = design.hand("master")
    tilt, s0 = 30.0, float(np.mean(h.stroke))  # (at rest the operating point holds a load toward retraction)
    # the valve drive at rest: the chambers hold dV/ds (a central difference of V)
    m = h.linearize(s0, tilt_deg=tilt)
    force = m.x0[5] * h.cylinder.bore_area - m.x0[6] * h.cylinder.annulus_area
    assert abs(_dV_ds(h, s0, tilt)) > 1.0 and force == pytest.approx(_dV_ds(h, s0, tilt), rel=1e-6)
    assert any("heel" in n for n in m.notes)
    # the force drive: the weight's stiffness -d2V/ds2 (a second difference of V) in the s column of A
    f0, f1 = h.linearize(s0, drive="force"), h.linearize(s0, drive="force", tilt_deg=tilt)
    ds = 1e-4
    d2V = (G.potential_energy(h, s0 + ds, tilt) - 2 * G.potential_energy(h, s0, tilt)
           + G.potential_energy(h, s0 - ds, tilt)) / ds**2
    m_eq = h.claws * h.J1 * float(h.state(s0).dphi1_ds) ** 2 + h.m_rod
    assert (f1.A[1, 0] - f0.A[1, 0]) == pytest.approx(-d2V / m_eq, rel=1e-4)
    assert f1.u0[0] == pytest.approx(_dV_ds(h, s0, tilt), rel=1e-7)  # the force that holds it at rest


def test_a_heeled_move_says_so_and_a_level_one_does_not(design):
    # the equivalent and the hydraulic model carry the heel in a moment table (OptimalMove.tilt_deg 0): only
    # the note tells the move's JSON and text apart from a level one's
    from pipeclamp.optimize.dispatch import HEEL_NOTE

    h = design.hand("master")
    for model in ("equivalent", "hydraulic"):
        heeled = h.optimize("time", model=model, tilt_deg=-20.0, intervals=30, method="ipopt")
        level = h.optimize("time", model=model, intervals=30, method="ipopt")
        assert heeled.status == level.status == "optimal"
        assert HEEL_NOTE.format(tilt=-20.0) in heeled.notes and "-20 deg" in HEEL_NOTE.format(tilt=-20.0)
        assert not any("heel" in n for n in level.notes)
        assert np.max(np.abs(heeled.force - level.force)) > 1.0  # the heel is in the move, not only in the note
