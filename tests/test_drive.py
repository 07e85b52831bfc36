"""The hydraulic drive (issue 10): the model against the orifice law, omega_h, the balances, the limit
of stiff oil, the end stops, relief and pump limits; the controller; the multibody variant."""

import math
import os
import re
import shutil

import casadi as ca
import numpy as np
import pytest

import pipeclamp
from pipeclamp.design import parse_design
from pipeclamp.drive import simulate_valve, track
from pipeclamp.drive.control import Gains, track_profile
from pipeclamp.drive.plant import Plant
from pipeclamp.drive.parameters import RELIEF_OVERRIDE
from pipeclamp.forward import CASADI_OPS
from pipeclamp.profiles import table1_smooth

from conftest import REFERENCE_TEXT
from drive_designs import CYL, VALVE_ONLY, replace_in_reference


def hand_with(name, cylinder="", valve="", hydraulics=""):
    """A reference hand whose cylinder table gains ``cylinder`` fields, with a valve table and
    extra [hydraulics] fields (TOML fragments)."""
    old = CYL[name]
    new = old[:-1] + (", " + cylinder if cylinder else "") + " }"
    if valve:
        new += f"\nvalve = {{ {valve} }}"
    text = replace_in_reference(old, new)
    if hydraulics:
        text = text.replace("return_pressure = 0.0        # Pa", "return_pressure = 0.0        # Pa\n" + hydraulics)
    return parse_design(text).hand(name)


@pytest.fixture(scope="module")
def valve_design():
    return parse_design(VALVE_ONLY)


def capacitances(h, s):
    """(C_bore, C_annulus) at s, m^3/Pa, computed here: each chamber's oil and its whole hose."""
    A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
    beta = h.hydraulics.bulk_modulus
    line = 0.0 if h.lines is None else h.lines.volume / h.lines.bulk_modulus(beta)
    V_b = h.cylinder.dead_volume_bore + A_b * (s - h.stroke[0])
    V_a = h.cylinder.dead_volume_annulus + A_a * (h.stroke[1] - s)
    return V_b / beta + line, V_a / beta + line


def orifice_speed(hand, u, load):
    """Steady rod speed from the turbulent orifice law through both active edges against a constant load
    force (N, the hydraulic force p_b*A_b - p_a*A_a it takes), the load pressure split by the area ratio."""
    A_b, A_a = hand.cylinder.bore_area, hand.cylinder.annulus_area
    K = hand.valve.rated_flow / math.sqrt(hand.valve.rated_pressure_drop)
    p_s, p_t = hand.hydraulics.supply_pressure, hand.hydraulics.return_pressure
    if u > 0:  # P->bore, annulus->T: p_s - p_b = (A_b v/Kx)^2, p_a - p_t = (A_a v/Kx)^2
        y2 = (p_s * A_b - p_t * A_a - load) / (A_b**3 + A_a**3)
    else:  # P->annulus, bore->T
        y2 = (load - p_t * A_b + p_s * A_a) / (A_b**3 + A_a**3)
    return math.copysign(K * abs(u) * math.sqrt(y2), u)


def test_reference_valves_are_sized_for_table1(design):
    """Each reference hand's valve passes Table 1's speeds at a command below 0.8 (the inverse model, and
    here the orifice law through both edges at the supply pressure with the hoses' drop), and its pump
    gives the flow Table 1 implies (the larger of its extension's and its retraction's): so the valve's
    full opening would go faster, and the pump limits."""
    for h in design:
        plant = Plant(h)
        for v in (h.table1.extend_speed, -h.table1.retract_speed):
            u = float(plant.feedforward(0.5 * sum(h.stroke), v, 0.0)["u"])
            A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
            L = h.lines
            drop = lambda q: L.laminar_resistance(h.hydraulics.oil_viscosity) * q + L.turbulent_resistance(870.0) * q**2
            load = math.copysign(h.cylinder.seal_coulomb + h.cylinder.seal_viscous * abs(v), v)
            hoses = A_b * drop(A_b * abs(v)) + A_a * drop(A_a * abs(v))
            y2 = ((16e6 * A_b - load - hoses) if v > 0 else (load + 16e6 * A_a - hoses)) / (A_b**3 + A_a**3)
            # (the equivalent model's velocity term J1 g0 g1 sdot^2, left out here, is below 1e-3 of the load)
            assert abs(u) == pytest.approx(abs(v) / (h.valve.flow_coefficient * math.sqrt(y2)), rel=1e-3)
            assert 0.1 < abs(u) < 0.8, (h.name, v, u)
        need = max(h.table1.extend_speed * h.cylinder.bore_area, h.table1.retract_speed * h.cylinder.annulus_area)
        assert h.pump_flow == pytest.approx(need, rel=1e-3)


def test_reference_design_runs_with_the_documented_defaults(valve_design):
    design = valve_design
    h = design.hand("master")
    assert h.valve.bandwidth == 50.0 and h.valve.damping == 0.7 and h.valve.center_leakage == 0.0
    assert h.valve.rated_flow == pytest.approx(0.1 * h.cylinder.bore_area)
    assert h.cylinder.seal_coulomb == pytest.approx(1000.0 * math.pi * (0.1 + 0.045))
    assert h.cylinder.seal_breakaway == pytest.approx(1.5 * h.cylinder.seal_coulomb)
    assert design.hydraulics.relief_pressure == pytest.approx(1.1 * 16e6)
    assert design.hydraulics.bulk_modulus == 1e9 and design.hydraulics.oil_density == 870.0
    for text in ("bulk_modulus", "relief_pressure", "oil_density", "bandwidth", "rated_flow", "laminar_pressure",
                 "dead_volume_bore", "seal_coulomb", "seal_stribeck_velocity", "leakage"):
        assert text in REFERENCE_TEXT  # documented in the reference design's comments


@pytest.mark.parametrize("u", [0.4, -0.4])
def test_steady_speed_is_the_orifice_law(u):
    """Against a constant load (Coulomb seal friction alone) the rod settles at the speed of the turbulent
    orifice law through both edges, with the pressures it gives on each side."""
    h = hand_with("positioning", "seal_coulomb = 2000.0, seal_breakaway = 2000.0, seal_viscous = 0.0, leakage = 0.0")
    r = simulate_valve(h, u, duration=0.25, dt=5e-4)
    window = r.t > 0.2
    v = orifice_speed(h, u, math.copysign(2000.0, u))
    assert np.all(np.abs(r.state("sdot")[window] / v - 1) < 1e-3)
    # the pressures: the supply edge drops (A_in v / K x)^2, the tank edge (A_out v / K x)^2
    K = h.valve.flow_coefficient
    A_in, A_out = (h.cylinder.bore_area, h.cylinder.annulus_area)[:: 1 if u > 0 else -1]
    p_in = r.state("p_bore" if u > 0 else "p_annulus")[window]
    p_out = r.state("p_annulus" if u > 0 else "p_bore")[window]
    assert np.allclose(16e6 - p_in, (A_in * v / (K * u)) ** 2, rtol=3e-3)
    assert np.allclose(p_out, (A_out * v / (K * u)) ** 2, rtol=3e-3)


def test_feedforward_inverts_the_steady_state():
    """The inverse model's command for a speed, run open loop, gives that speed back (0.1 %)."""
    h = hand_with("adjusting", "seal_coulomb = 800.0, seal_breakaway = 800.0, seal_viscous = 0.0, leakage = 0.0")
    plant = Plant(h)
    for v in (0.08, -0.06):
        u = float(plant.feedforward(0.08, v, 0.0)["u"])
        r = simulate_valve(h, u, duration=0.3, dt=5e-4)
        sd = r.state("sdot")[(r.t > 0.2) & (r.t < 0.3)]
        assert np.all(np.abs(sd / v - 1) < 1e-3), (v, sd.min(), sd.max())


def test_small_signal_rings_at_omega_h():
    """After a small valve step the rod's acceleration rings at omega_h(s) (3 %), omega_h computed here
    from the areas, volumes and the equivalent mass, and the generated function agrees with it."""
    h = hand_with("master", "seal_coulomb = 0.0, seal_breakaway = 0.0, seal_viscous = 20.0, leakage = 1e-13",
                  "bandwidth = 2000.0")
    plant = Plant(h)
    s0 = 0.5 * sum(h.stroke)
    A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
    x0 = np.array([s0, 0.0, 0.0, 0.0, 16e6, 4e6, 4e6 * A_b / A_a, 0.0, 4e6, 4e6 * A_b / A_a])  # at rest, pressurized
    grid = np.linspace(0.0, 0.02, 20001)[1:]
    X, _ = plant.unpack(plant.integrator(grid)(x0=plant.pack(x0), p=[0.01, 0.0])["xf"])
    a = plant.outputs(X, np.full(len(grid), 0.01), 0.0)["sddot"]
    sel = grid > 0.003
    y = a[sel] - np.mean(a[sel])
    up = grid[sel][:-1][(y[:-1] < 0) & (y[1:] >= 0)]
    assert len(up) > 10
    w = 2 * math.pi / np.mean(np.diff(up))
    g = h.state(s0).dphi1_ds
    m_eq = 2 * h.J1 * g**2 + h.m_rod
    V_b = h.cylinder.dead_volume_bore + A_b * (s0 - h.stroke[0])
    V_a = h.cylinder.dead_volume_annulus + A_a * (h.stroke[1] - s0)
    w_h = math.sqrt(h.hydraulics.bulk_modulus * (A_b**2 / V_b + A_a**2 / V_a) / m_eq)
    assert w == pytest.approx(w_h, rel=0.03)
    assert h.natural_frequency(s0) == pytest.approx(w_h, rel=1e-12)
    s = np.linspace(*h.stroke, 7)
    assert np.allclose(h.natural_frequency(s), [Plant(h).omega_h(x) for x in s], rtol=1e-14)


def test_lowest_natural_frequency_over_the_stroke(hand):
    w, s = hand.lowest_natural_frequency()
    grid = np.linspace(*hand.stroke, 20001)
    assert w <= np.min(hand.natural_frequency(grid)) * (1 + 1e-9)
    assert w == pytest.approx(float(hand.natural_frequency(s)), rel=1e-12)
    with pytest.raises(pipeclamp.InputError, match="outside the stroke"):
        hand.natural_frequency(hand.stroke[1] + 0.01)


@pytest.mark.parametrize("name, u, moment", [("adjusting", 0.6, 0.0), ("master", -0.8, -30.0), ("positioning", 1.0, 15.0)])
def test_volume_and_energy_balances(design, name, u, moment):
    """Oil into each chamber = A ds + C dp (C: the chamber's oil and its half of the hose); supply energy =
    mechanical work + throttling loss +
    compression energy (1e-6); the mechanism's energy: piston work - seal loss + stops + moments = kinetic
    energy (integrator accuracy, kinetic energy from the equivalent model's mass at the end)."""
    h = design.hand(name)
    r = simulate_valve(h, u, moment=moment)
    assert r.summary()["reached_end"]
    A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
    ds = r.state("s") - r.state("s")[0]
    scale = A_b * (h.stroke[1] - h.stroke[0])
    assert np.allclose(r.integral("volume_bore"), A_b * ds + r.integral("compression_volume_bore"), rtol=0, atol=1e-8 * scale)
    assert np.allclose(r.integral("volume_annulus"), -A_a * ds + r.integral("compression_volume_annulus"), rtol=0,
                       atol=1e-8 * scale)
    sm = r.summary()
    assert abs(sm["energy_balance_residual_J"]) <= 1e-6 * sm["supply_energy_J"]
    assert sm["supply_energy_J"] == pytest.approx(sm["mechanical_work_J"] + sm["throttling_loss_J"]
                                                 + sm["compression_energy_J"], rel=1e-6)
    assert sm["throttling_loss_J"] > 0 and sm["seal_friction_loss_J"] > 0
    # the compression energy against an independent quadrature of p C dp along the run: each chamber's
    # oil with its half of the hose, and the hose's other half at the valve's port
    beta = h.hydraulics.bulk_modulus
    half = h.lines.volume / h.lines.bulk_modulus(beta) / 2
    comp = 0.0
    for side, V0, A, sign, ref in (("p_bore", h.cylinder.dead_volume_bore, A_b, 1, h.stroke[0]),
                                    ("p_annulus", h.cylinder.dead_volume_annulus, A_a, -1, h.stroke[1])):
        p = r.state(side)
        V = V0 + sign * A * (r.state("s") - ref)
        f = p * (V / beta + half)
        comp += float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(p)))
        q = r.state(side.replace("p_", "p_line_"))
        comp += float(np.sum(0.5 * (q[1:] + q[:-1]) * half * np.diff(q)))
    assert sm["compression_energy_J"] == pytest.approx(comp, rel=2e-3)
    # the mechanism: work in = kinetic energy out
    st = h.state(np.clip(r.state("s")[-1], *h.stroke))
    kinetic = 0.5 * (2 * h.J1 * st.dphi1_ds**2 + h.m_rod) * r.state("sdot")[-1] ** 2
    work = (r.integral("piston_work") - r.integral("seal_friction_loss") + r.integral("stop_work")
            + r.integral("moment_work"))[-1]
    assert work == pytest.approx(kinetic, abs=1e-5 * r.integral("piston_work").max())


@pytest.mark.slow
def test_stiff_oil_and_fast_valve_give_the_equivalent_models_force():
    """A command that reproduces a profile (the inverse model along it) with stiffer oil and a faster
    valve: the cylinder force tends to the equivalent model's force for the profile."""
    errors = []
    for beta, bandwidth in ((1e9, 50.0), (1e10, 500.0), (1e12, 20000.0)):
        h = hand_with("positioning", valve=f"bandwidth = {bandwidth}", hydraulics=f"bulk_modulus = {beta}")
        prof = table1_smooth(h, 0.1, "step5")
        plant = Plant(h)
        t = ca.MX.sym("t")
        s, v, a = prof.motion(t, CASADI_OPS)
        u = plant.functions.feedforward(s=ca.fmin(ca.fmax(s, h.stroke[0]), h.stroke[1]), sdot=v, sddot=a, moment=20.0,
                                        params=ca.DM(plant.params))["u"]
        r = simulate_valve(h, ca.Function("u", [t], [u]), duration=prof.duration, moment=20.0)
        sp, vp, ap = prof.motion(r.t)
        ref = h.state(np.clip(sp, *h.stroke), vp, ap, 20.0).force
        errors.append(float(np.sqrt(np.mean((r.aux["force"] - ref) ** 2)) / np.max(np.abs(ref))))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 2e-3, errors


def test_end_stops_hold_the_rod_without_a_crash(valve_design):
    h = valve_design.hand("positioning")
    r = simulate_valve(h, 1.0, duration=0.8)
    s = r.state("s")
    assert r.summary()["reached_end"]
    over = s.max() - h.stroke[1]
    # the stop gives way by about the force on it over its stiffness, never more than a fraction of a mm
    assert 0 < over < 0.2e-3
    tail = r.t > r.summary()["time_to_reach_s"] + 0.2
    assert np.max(np.abs(r.state("sdot")[tail])) < 1e-3  # at rest on the stop
    assert r.state("p_bore")[-1] == pytest.approx(16e6, rel=1e-3)  # the flow has stopped: supply pressure


def test_relief_and_check_valves_keep_the_pressures_within_tank_and_relief(design):
    """A moment a little beyond what the relief pressure holds drives the rod back against a closed valve:
    the bore pressure rises to the relief pressure plus the override its flow needs, no further; the
    annulus, growing, draws oil from tank through its check valve and stays at tank pressure."""
    h = design.hand("adjusting")
    relief = h.hydraulics.relief_pressure
    per_moment = h.state(0.09, 0.0, 0.0, 1.0).force  # cylinder force per N*m of moment (negative here)
    moment = 1.02 * relief * h.cylinder.bore_area / per_moment
    r = simulate_valve(h, 0.0, duration=0.03, moment=moment, s0=0.09)
    assert r.state("p_bore").max() > relief
    assert r.state("p_bore").max() < relief * (1 + RELIEF_OVERRIDE)
    assert r.state("p_annulus").min() > -0.5e5
    assert r.state("s")[-1] < 0.09 - 3e-4  # the load pushes the rod back through the relief valve


def test_pump_flow_limits_the_speed():
    """With a pump flow below what the open valve would pass, the rod extends at pump_flow / A_bore."""
    text = replace_in_reference("table1 = { extend_speed = 0.08000", "pump_flow = 1.0e-4\ntable1 = { extend_speed = 0.08000")
    text = text.replace("[hydraulics.supply]\nideal = true", "[hydraulics.supply]\ntime_constant = 0.02")
    h = parse_design(text).hand("positioning")
    r = simulate_valve(h, 1.0, duration=0.35, dt=5e-4)
    sd = r.state("sdot")[(r.t > 0.25) & (r.t < 0.35)]
    assert np.all(np.abs(sd / (1.0e-4 / h.cylinder.bore_area) - 1) < 2e-3)
    assert r.state("p_supply").min() < 0.99 * 16e6  # the compensator has given way
    assert r.state("q_pump")[-1] == pytest.approx(1.0e-4, rel=1e-3)  # the pump at its largest flow
    assert r.summary()["speed_limited_by"] == "pump_flow"
    # an ideal source: the valve's opening limits it
    assert simulate_valve(parse_design(VALVE_ONLY).hand("positioning"), 1.0, duration=0.2).speed_limited_by == \
        "valve_opening"


def test_valve_command_table_and_function_agree(design):
    h = design.hand("adjusting")
    t = np.array([0.0, 0.1, 0.2, 0.4])
    u = np.array([0.0, 0.5, 0.5, -0.3])
    a = simulate_valve(h, (t, u), duration=0.4)
    tt = ca.MX.sym("t")
    f = ca.Function("u", [tt], [ca.interpolant("c", "linear", [t], u)(tt)])
    b = simulate_valve(h, f, duration=0.4)
    assert np.allclose(a.state("s"), b.state("s"), atol=1e-9)
    assert np.allclose(a.u, np.interp(a.t, t, u))
    with pytest.raises(pipeclamp.InputError, match=r"u must be in \[-1, 1\]"):
        simulate_valve(h, (t, u * 3), duration=0.4)
    with pytest.raises(pipeclamp.InputError, match=r"command: the valve command must be a number in \[-1, 1\]"):
        simulate_valve(h, 1.5)


@pytest.mark.skipif(shutil.which(os.environ.get("CC", "cc")) is None, reason="no C compiler")
@pytest.mark.slow
def test_tracking_controller(valve_design):
    """The position controller follows Table 1 (smooth) within a fraction of a millimetre, and the fixed-step
    implicit integrator (C and CasADi) agrees with CVODES on the closed loop."""
    h = valve_design.hand("positioning")
    prof = track_profile(h, "table1-smooth")
    runs = {k: track(h, prof, integrator=k, settle=0.1) for k in ("c", "casadi", "cvodes")}
    sm = runs["c"].summary()
    assert sm["tracking_error_max_m"] < 1e-3
    assert sm["tracking_error_rms_m"] < 2e-4
    assert abs(sm["tracking_error_end_m"]) < 1e-5  # settled on the final position
    assert np.allclose(runs["c"].x, runs["casadi"].x, rtol=1e-9, atol=1e-9 * np.abs(runs["c"].x).max(axis=0))
    assert np.max(np.abs(runs["c"].state("s") - runs["cvodes"].state("s"))) < 2e-6
    # the feedback matters: the feedforward alone drifts off and stays off
    ff = track(h, prof, gains=Gains(0.0, 0.0), settle=0.1).summary()
    assert ff["tracking_error_max_m"] > 1.5 * sm["tracking_error_max_m"]
    assert abs(ff["tracking_error_end_m"]) > 10 * abs(sm["tracking_error_end_m"])


def test_tracking_an_optimized_move(design, tmp_path):
    h = design.hand("adjusting")
    prof = track_profile(h, "optimal")
    r = track(h, prof)
    assert r.summary()["tracking_error_max_m"] < 2e-3
    f = tmp_path / "move.json"
    import json

    move = h.optimize("time")
    f.write_text(json.dumps(move.as_dict()))
    r2 = track(h, track_profile(h, str(f)))
    assert np.allclose(r2.state("s"), r.state("s"), atol=1e-9)


def test_multibody_drive_without_coupler_and_friction_is_the_equivalent_drive():
    """The multibody DAE (IDAS) with a massless coupler and no joint friction gives the equivalent drive's run."""
    text = replace_in_reference("m2 = 0.8\nJ2 = 0.0020", "m2 = 1e-3\nJ2 = 1e-9")  # the lightest a design may give
    h = parse_design(text).hand("adjusting")
    a = simulate_valve(h, 0.7, duration=0.3)
    b = simulate_valve(h, 0.7, duration=0.3, model="multibody", friction=False)
    assert np.max(np.abs(a.state("s") - b.state("s"))) < 1e-7
    # (the coupler of 1 g, against an equivalent mass of kilograms, leaves a few 1e-4 in the acceleration's spikes)
    assert np.allclose(a.aux["sddot"][1:], b.aux["sddot"][1:], atol=1e-3 * np.abs(a.aux["sddot"]).max())
    c = simulate_valve(h, 0.7, duration=0.3, model="multibody")  # joint friction slows it down
    assert c.state("s")[-1] < b.state("s")[-1]


def test_drive_run_json_is_valid(design):  # noqa: F811
    import json

    d = simulate_valve(design.hand("master"), 0.3, duration=0.2).as_dict()
    text = json.dumps(d, allow_nan=False)
    keys = ["t", "s", "sdot", "sddot", "phi1", "dphi1", "u", "spool", "p_bore", "p_annulus", "q_bore", "q_annulus",
            "force", "summary"]
    assert list(json.loads(text)) == keys
    assert len({len(d[k]) for k in keys[:-1]}) == 1


@pytest.mark.slow
def test_orifice_law_is_smooth_and_turbulent_beyond_the_laminar_pressure():
    """The edge law of the derivation: sign(dp) sqrt(|dp|) at and beyond p_lam, value and slope continuous
    there, linear (finite slope) at dp = 0, odd, and increasing."""
    import sympy as sp

    from pipeclamp_derive.drive import orifice

    dp = sp.Symbol("dp", real=True)
    p = sp.Rational(3, 2)
    f = orifice(dp, p)
    lam, turb = f.args[0][0], sp.sign(dp) * sp.sqrt(sp.Abs(dp))
    for x in (p, -p):
        assert sp.simplify(lam.subs(dp, x) - turb.subs(dp, x)) == 0
        assert sp.simplify(sp.diff(lam, dp).subs(dp, x) - sp.diff(sp.sqrt(dp), dp).subs(dp, p)) == 0
    assert sp.diff(lam, dp).subs(dp, 0) == sp.Rational(5, 4) / sp.sqrt(p)
    xs = np.linspace(-3, 3, 601)
    vals = np.array([float(f.subs(dp, x)) for x in xs])
    assert np.all(np.diff(vals) > 0) and np.allclose(vals, -vals[::-1])
    far = np.abs(xs) >= 1.5
    assert np.allclose(vals[far], np.sign(xs[far]) * np.sqrt(np.abs(xs[far])), rtol=1e-15)


def test_a_designs_own_loop_type_gets_the_drive():
    """The drive is derived for any loop type: the example's swing-cylinder loop, derived into the cache."""
    from conftest import ROOT

    h = pipeclamp.load_design(ROOT / "examples" / "swing_cylinder.toml").hand("swing")
    r = simulate_valve(h, 0.6)
    sm = r.summary()
    assert sm["reached_end"] and abs(sm["energy_balance_residual_J"]) <= 1e-6 * sm["supply_energy_J"]
    w, s = h.lowest_natural_frequency()
    g = h.state(s).dphi1_ds
    A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
    V_b = h.cylinder.dead_volume_bore + A_b * (s - h.stroke[0])
    V_a = h.cylinder.dead_volume_annulus + A_a * (h.stroke[1] - s)
    assert w == pytest.approx(math.sqrt(1e9 * (A_b**2 / V_b + A_a**2 / V_a) / (2 * h.J1 * g**2 + h.m_rod)), rel=1e-12)
