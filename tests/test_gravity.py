"""Gravity on the links with a heeled deck (pipeclamp.gravity): energy, level deck, the force balance."""

import numpy as np
import pytest

import pipeclamp
from pipeclamp import gravity as G
from pipeclamp.errors import InputError

HANDS = ("master", "positioning", "adjusting")


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


@pytest.mark.parametrize("name", HANDS)
@pytest.mark.parametrize("direction", [180.0, 30.0, -90.0])
def test_work_of_q_g_over_the_stroke_is_minus_the_potential_change(design, name, direction):
    # the work from the exact velocity ratios (claw 2 by mirrored gravity) against V from the link
    # positions directly (claw 2 by mirrored points)
    h = design.hand(name)
    s0, s1 = h.stroke
    x, w = np.polynomial.legendre.leggauss(40)
    s = (s0 + s1) / 2 + (s1 - s0) / 2 * x
    work = np.sum(w * G.generalized_force(h, s, 12.0, direction)) * (s1 - s0) / 2
    dV = G.potential_energy(h, s1, 12.0, direction) - G.potential_energy(h, s0, 12.0, direction)
    scale = abs(G.potential_energy(h, s1, 12.0, direction)) + 1e-3
    assert abs(work + dV) <= 1e-9 * scale
    if direction != -90.0:
        assert abs(dV) > 1e-3  # the check has something to check
    else:  # across the symmetry line the mirrored claws cancel on s
        assert abs(work) < 1e-12


def test_q_g_is_minus_the_slope_of_v(design):
    h = design.hand("master")
    s, ds = np.mean(h.stroke), 1e-6
    fd = -(G.potential_energy(h, s + ds, 8.0) - G.potential_energy(h, s - ds, 8.0)) / (2 * ds)
    assert G.generalized_force(h, s, 8.0) == pytest.approx(fd, rel=1e-7)


def test_level_deck_gives_todays_numbers_exactly(design):
    h = design.hand("positioning")
    s = np.linspace(*h.stroke, 5)
    a = h.state(s, 0.1, 0.3, 1.5)
    b = h.state(s, 0.1, 0.3, 1.5, tilt_deg=0.0)
    for f in a._fields[1:]:
        assert np.array_equal(getattr(a, f), getattr(b, f))


def test_heel_lowers_the_force_by_q_g_in_both_models(design):
    h = design.hand("master")
    s = np.linspace(*h.stroke, 4)
    q = G.generalized_force(h, s, -15.0)
    eq0, eq = h.state(s, 0.05, 0.2, tilt_deg=0.0), h.state(s, 0.05, 0.2, tilt_deg=-15.0)
    np.testing.assert_allclose(eq.force, eq0.force - q, rtol=0, atol=1e-12)
    mb0 = h.state(s, 0.05, 0.2, model="multibody", friction=False)
    mb = h.state(s, 0.05, 0.2, model="multibody", friction=False, tilt_deg=-15.0)
    np.testing.assert_allclose(mb.force, mb0.force - q, rtol=0, atol=1e-12)
    assert np.all(np.abs(q) > 1.0)


def test_the_rod_pin_moves_along_the_rod(design):
    # dB/ds from the chain arm + coupler equals the rod's direction (the guide): the rod term is exact
    for name in HANDS:
        h = design.hand(name)
        pts = G.link_points(h, np.linspace(*h.stroke, 5))
        np.testing.assert_allclose(np.abs(np.sum(pts["pin"][1] * pts["e"], axis=0)), 1.0, atol=1e-12)


@pytest.mark.parametrize("bad", [45.0, -60.0, float("nan")])
def test_bad_heel_is_refused(design, bad):
    with pytest.raises(InputError, match="tilt_deg"):
        design.hand("master").state(0.22, tilt_deg=bad)


def test_multibody_newton_euler_with_weights_matches_virtual_work(design):
    # the generated Newton-Euler equations with each link's weight (both claws, gravity mirrored for
    # the second) against the level-deck force minus Q_g from the link positions
    for name in HANDS:
        h = design.hand(name)
        s = np.linspace(*h.stroke, 5)
        q = G.generalized_force(h, s, 15.0)
        lvl = h.state(s, 0.05, 0.3, 1.0, model="multibody", friction=False)
        mb = h.state(s, 0.05, 0.3, 1.0, model="multibody", friction=False, tilt_deg=15.0)
        assert np.max(np.abs(mb.force - (lvl.force - q))) <= 1e-9 * np.max(np.abs(q))
        fr = h.state(s, 0.05, 0.3, 1.0, model="multibody", tilt_deg=15.0)
        assert np.all(fr.residual < 1e-9) and np.all(np.isfinite(fr.force))
        assert np.all(np.asarray(fr.reactions.pivot) != np.asarray(lvl.reactions.pivot))


def test_simulate_with_a_heel_closes_its_energy_balance(design):
    from pipeclamp.simulate import make_profile, simulate

    h = design.hand("master")
    prof = make_profile(h, "table1-smooth", 2e-3, 0.05)
    level, heeled = simulate(h, prof), simulate(h, prof, tilt_deg=20.0)
    np.testing.assert_allclose(heeled.force, level.force - G.generalized_force(h, prof.s, 20.0), rtol=0, atol=1e-9)
    e0, e1 = level.energy_account(), heeled.energy_account()
    # the cylinder's extra work is the links' potential change; the quadrature error is the level run's
    # over the extension: the cylinder's extra work (trapezoid on the run's grid) lifts the links
    i = int(np.argmax(prof.s)) + 1
    extra = np.trapezoid((heeled.force - level.force)[:i] * prof.sdot[:i], prof.t[:i])
    lift = G.potential_energy(h, prof.s[i - 1], 20.0) - G.potential_energy(h, prof.s[0], 20.0)
    assert abs(lift) > 1e-2 and extra == pytest.approx(lift, rel=1e-5)
    assert abs(e1["balance_error_J"] - e0["balance_error_J"]) <= 1e-6 * np.max(np.abs(heeled.force)) * np.ptp(prof.s)
    assert any("heel" in n for n in heeled.summary()["notes"])


def test_optimize_carries_the_heel_as_a_moment_table(design):
    h = design.hand("master")
    mv = h.optimize("energy", duration=4.0, tilt_deg=20.0)
    assert mv.status == "optimal"
    s, v, a = (np.asarray(x, dtype=float) for x in (mv.s, mv.sdot, mv.sddot))
    heeled, level = h.state(s, v, a, tilt_deg=20.0).force, h.state(s, v, a).force
    # the move's force is the heeled model's (the table's linear interpolation apart), not the level one's
    assert np.max(np.abs(np.asarray(mv.force) - heeled)) <= 1e-6 * np.max(np.abs(heeled))
    assert np.max(np.abs(heeled - level)) > 10.0
    # the least positive work cannot be below the links' lift over the move
    lift = G.potential_energy(h, s[-1], 20.0) - G.potential_energy(h, s[0], 20.0)
    assert lift > 1.0 and mv.objective_value >= lift * (1 - 1e-9)


def test_optimize_refuses_a_heel_where_it_cannot_take_one(design):
    h = design.hand("master")
    with pytest.raises(InputError, match="tilt_deg"):
        h.optimize("time", tilt_deg=10.0, method="reachability")
    from pipeclamp.optimize.timedomain import time_domain

    with pytest.raises(InputError, match="tilt_deg"):  # the equivalent model's heel is a moment table
        time_domain(h, "jerk", duration=5.0, tilt_deg=10.0)


def test_simulate_json_carries_the_gravity_work(capsys):
    import json

    from pipeclamp.cli import main

    assert main(["simulate", "master", "--profile", "table1-smooth", "--tilt-deg", "10", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    from importlib import resources

    jsonschema = pytest.importorskip("jsonschema")  # imported at collection by test_json_output too
    schema = json.loads(resources.files("pipeclamp.schemas").joinpath("simulate.schema.json").read_text())
    e = doc["summary"]["energy"]

    def accounts(node):  # the schema's energy accounts: the objects that list gravity_work_J and balance_error_J
        if isinstance(node, dict):
            if {"gravity_work_J", "balance_error_J"} <= set(node.get("properties", {})):
                yield node
            for v in node.values():
                yield from accounts(v)
        elif isinstance(node, list):
            for v in node:
                yield from accounts(v)

    found = list(accounts(schema))
    assert found
    for sub in found:  # the account alone (the whole document takes seconds)
        jsonschema.validate(e, sub)
    assert e["gravity_work_J"] != 0.0
    lhs = e["cylinder_work_J"] + e["moment_work_J"] + e["gravity_work_J"]
    rhs = e["kinetic_energy_change_J"] + e["contact_energy_J"] + e["contact_loss_J"] + e["friction_loss_J"]
    assert abs(lhs - rhs - e["balance_error_J"]) <= 1e-12
    assert abs(e["balance_error_J"]) <= 1e-6 * abs(e["gravity_work_J"])


def test_casadi_q_g_is_the_numeric_one(design):
    import casadi as ca

    for name in HANDS:
        h = design.hand(name)
        s = ca.MX.sym("s")
        f = ca.Function("q", [s], [G.casadi_generalized_force(h, s, 12.0, 30.0)])
        x = np.linspace(*h.stroke, 4)
        q = G.generalized_force(h, x, 12.0, 30.0)
        np.testing.assert_allclose(np.array(f.map(4)(x)).ravel(), q, rtol=0, atol=1e-12 * np.max(np.abs(q)))


def test_forward_run_with_a_heel_closes_its_energy_balance(design):
    # the integrator carries Q_g (CasADi); the balance takes the links' work from their positions
    from pipeclamp.simulate import simulate_forward

    h = design.hand("master")
    run = simulate_forward(h, 120.0, 1.0, tilt_deg=-20.0)
    e = run.energy_account()
    assert run.end == "stroke end" and abs(e["gravity_work_J"]) > 1.0
    assert abs(e["balance_error_J"]) <= 1e-7 * abs(e["gravity_work_J"])
    level = simulate_forward(h, 120.0, 1.0)
    assert run.t[-1] < level.t[-1]  # the weight helps the extension with gravity along +x


def test_eval_text_says_the_papers_force_is_the_level_decks(design, capsys):
    # eval --tilt-deg: the force carries the heel (the level force minus Q_g), force_paper stays the
    # paper's Eq. 9-11 on a level deck, and the text line says so (a level eval's does not)
    from pipeclamp.cli import main

    h = design.hand("master")
    argv = ["eval", "master", "--s", "0.22", "--sdot", "0.01", "--sddot", "0.1"]
    assert main([*argv, "--tilt-deg", "20"]) == 0
    lines = {ln.split()[0]: ln for ln in capsys.readouterr().out.splitlines()[1:]}
    level = h.state(0.22, sdot=0.01, sddot=0.1)
    assert float(lines["force_paper"].split()[1]) == pytest.approx(float(level.force_paper), rel=1e-8)
    assert float(lines["force"].split()[1]) == pytest.approx(float(level.force) - G.generalized_force(h, 0.22, 20.0),
                                                             rel=1e-8)
    assert lines["force_paper"].endswith("on a level deck (the heel is in force only)")
    assert lines["force"].endswith("deck heel 20 deg included")
    assert main(argv) == 0
    assert "level deck" not in capsys.readouterr().out


@pytest.mark.parametrize("name", ["master", "adjusting"])
def test_gravity_work_is_the_integral_of_q_g(design, name):
    # the one gravity work of the runs (simulate, drive, forward): V(s0) - V(s) from the link positions,
    # against the quadrature of Q_g (the links' velocities) from s0; beyond the stroke it stays the end's
    from scipy.integrate import quad

    h = design.hand(name)
    s = np.linspace(*h.stroke, 7)
    w = G.gravity_work(h, s, 20.0)
    ref = [quad(lambda x: G.generalized_force(h, x, 20.0), s[0], b, epsabs=0.0, epsrel=1e-12)[0] for b in s]
    np.testing.assert_allclose(w, ref, rtol=1e-10, atol=1e-12 * np.max(np.abs(ref)))
    assert abs(w[-1]) > 0.01
    beyond = G.gravity_work(h, [s[0], h.stroke[1] + 0.01], 20.0)
    assert beyond[-1] == pytest.approx(w[-1], rel=1e-12)
    assert np.array_equal(G.gravity_work(h, s, 0.0), np.zeros(7))
