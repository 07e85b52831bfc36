"""The static clamp: virtual work against Newton-Euler, friction against the multibody model, holding."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import replace_in_reference
from pipeclamp import pipes
from pipeclamp.contact import statics
from pipeclamp.contact.kinematics import ClawKinematics, claw_kinematics
from pipeclamp.design import parse_design
from pipeclamp.errors import InputError
from pipeclamp.functions import multibody_function
from pipeclamp.model import parameter_vector


@pytest.mark.parametrize("pressure", [16e6, 3.5e6])
def test_virtual_work_equals_newton_euler(hand, pressure):
    for name in hand.reach().pipes:
        c = hand.clamp(name, pressure=pressure)
        vw = np.array(c.normal_forces)
        ne = np.array(c.newton_euler)
        assert np.max(np.abs(vw - ne)) <= 1e-9 * np.max(vw)
        assert c.clamp_force == pytest.approx(float(np.sum(vw)), rel=1e-15)
        assert c.force == pytest.approx(pressure * hand.cylinder.bore_area, rel=1e-15)
        assert c.mechanical_advantage == pytest.approx(c.clamp_force / c.force, rel=1e-15)


def _seated(design_text):
    """A V-block and the pipe size that touches both faces at once: where the faces' clearances cross."""
    h = parse_design(design_text).hand("master")
    kin = ClawKinematics(h)

    def diff(s):
        f = kin.at(np.array([s])).faces(h.claw, h.pipe_center, 0.0)
        return float(f[0]["gap"][0] - f[1]["gap"][0]), float(f[0]["gap"][0])

    s = np.linspace(*h.stroke, 81)
    d = np.array([diff(x)[0] for x in s])
    k = int(np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0][0])
    lo, hi = s[k], s[k + 1]
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.sign(diff(mid)[0]) == np.sign(d[k]) else (lo, mid)
    return h, 2 * diff(0.5 * (lo + hi))[1]


def test_a_seated_v_block_shares_the_load_by_compliance():
    h, od = _seated(replace_in_reference("bisector = 188.925953414", "bisector = 187.9"))
    c = h.clamp(od)
    assert all(f["active"] for f in c.contact.faces)
    n = np.array(c.normal_forces[0])
    rates = np.array([-f["rate"] for f in c.contact.faces])
    assert np.all(n > 0)
    assert n[0] / n[1] == pytest.approx(rates[0] / rates[1], rel=1e-9)
    assert np.max(np.abs(n - np.array(c.newton_euler[0]))) <= 1e-9 * np.max(n)
    # virtual work: the cylinder's share equals the normal forces times the gap rates
    assert float(np.dot(n, rates)) == pytest.approx(c.force / h.claws, rel=1e-12)


def test_pure_moment_balance_is_the_equivalent_model(hand):
    """Newton-Euler with a moment on the arm instead of the pipe: the cylinder force of the
    equivalent model at rest, claws * M * dphi1/ds, with the sign of Eq. 9."""
    kin = claw_kinematics(hand)
    for s in np.linspace(*hand.stroke, 5):
        cfg = kin.at(np.array([s]))
        for M in (-7.0, 3.0):
            bal = statics.newton_euler(hand, cfg, kin.frame, moment=M)
            ref = float(hand.state(float(s), moment=M).force)
            assert hand.claws * bal.force_half == pytest.approx(ref, rel=1e-10)


@pytest.mark.parametrize("mu", [0.1, 0.5])
def test_static_friction_against_the_multibody_model(hand, mu):
    """Newton-Euler with joint friction (pure moment on the arm) against the derived multibody model
    moving very slowly (its friction law then at mu everywhere: mu_static = mu_dynamic, tiny stiction
    speed), which has its own reactions and friction solution."""
    fn, names = multibody_function(hand.loop)
    p = parameter_vector(hand, names)
    p[names.index(("hand", "mu_static"))] = p[names.index(("hand", "mu_dynamic"))] = mu
    p[names.index(("hand", "v_stiction"))] = 1e-12
    kin = claw_kinematics(hand)
    for s in np.linspace(*hand.stroke, 4):
        cfg = kin.at(np.array([s]))
        M = -50.0  # resisting the closing
        bal = statics.newton_euler(hand, cfg, kin.frame, moment=M, mu=mu)
        ref = fn(s=s, sdot=1e-7, sddot=0.0, moment=M, params=p)
        assert hand.claws * bal.force_half == pytest.approx(float(ref["force_multibody"]), rel=1e-9)
        assert math.hypot(*bal.pivot) == pytest.approx(float(ref["reaction_pivot"]), rel=1e-9)
        assert abs(bal.rod_guide) == pytest.approx(float(ref["reaction_rod_guide"]), rel=1e-8)


def test_friction_reduces_the_clamp_and_balances_its_power(hand):
    free = hand.clamp("5in")
    fr = hand.clamp("5in", friction=True)
    assert fr.joint_friction and 0.0 < fr.friction_reduction < 0.5
    assert free.as_dict()["friction_reduction"] is None
    assert fr.clamp_force == pytest.approx(free.clamp_force * (1 - fr.friction_reduction), rel=1e-12)
    # virtual work with the joint friction's power equals Newton-Euler with the friction torques
    assert np.max(np.abs(np.array(fr.normal_forces) - np.array(fr.newton_euler))) <= 1e-9 * fr.clamp_force
    # more friction takes more
    low = parse_design(replace_in_reference("static = 0.5", "static = 0.3")).hand(hand.name).clamp("5in", friction=True)
    assert free.clamp_force > low.clamp_force > fr.clamp_force


def test_pressure_less_return_pressure_on_the_annulus():
    h = parse_design(replace_in_reference("return_pressure = 0.0 ", "return_pressure = 1.0e6 ")).hand("master")
    c = h.clamp("5in", pressure=12e6)
    assert c.force == pytest.approx(12e6 * h.cylinder.bore_area - 1e6 * h.cylinder.annulus_area, rel=1e-15)
    assert statics.pressure_for_force(h, c.force) == pytest.approx(12e6, rel=1e-14)
    with pytest.raises(InputError, match="pressure: must exceed"):
        h.clamp("5in", pressure=0.5e6)
    with pytest.raises(InputError, match="force: must be a finite number > 0 N"):
        h.clamp("5in", force=-10.0)
    with pytest.raises(InputError, match="not both"):
        h.clamp("5in", force=10.0, pressure=1e6)


def test_holding(hand):
    c = hand.clamp("4-1/2in")
    mu = hand.contact_settings.friction
    assert c.hold_axial == pytest.approx(mu * c.clamp_force, rel=1e-15)
    r = pipes.get("4-1/2in").radius
    assert c.hold_torque == pytest.approx(0.0 if hand.claw.kind == "roller" else mu * c.clamp_force * r, rel=1e-15)
    hold = c.holding(stand_length=20.0, safety_factor=2.5)
    w = 24.70 * 20.0 * pipes.GRAVITY
    assert hold["pipe_weight"] == pytest.approx(w) and hold["holding_margin"] == pytest.approx(c.hold_axial / w)
    again = hand.clamp("4-1/2in", pressure=hold["pressure_for_safety_factor"])
    assert again.hold_axial / w == pytest.approx(2.5, rel=1e-12)
    assert hand.clamp(0.12).holding()["pipe_weight"] is None  # a diameter outside the catalogue has no weight


def test_arm_moment_resists_the_closing(hand):
    c = hand.clamp("5in", force=1000.0)
    g = float(hand.state(c.contact.s_contact).dphi1_ds)
    # the pipe's reaction in Eq. 9's convention balances the cylinder: F = claws * M * g at rest
    assert c.arm_moment == pytest.approx(1000.0 / (hand.claws * g), rel=1e-9)
    assert c.arm_moment < 0  # in the reference hands phi1 falls as s grows: M < 0 resists the closing
    # the claws' resultant along the symmetry line: both claws' normal forces projected on it
    n = [f["normal"] for f in c.contact.faces]
    along = sum(N * nn[0] for N, nn in zip(c.normal_forces[0], n)) * 2  # the line is the x axis here
    assert c.line_force == pytest.approx(along, rel=1e-12)


def test_mechanism_quality(hand):
    from pipeclamp.contact import quality

    q = quality(hand, 9)
    g = hand.geometry
    l1, l2, l3 = g["l1"], g["l2"], g["l3"]
    # the transmission angle at the arm-coupler joint by the law of cosines on pivot, tip and rod pin
    pivot = np.array([0.0, 0.0]) if hand.loop.name == "eq1" else np.array([0.0, l3])
    pins = [np.array([s, l3]) if hand.loop.name == "eq1" else np.array([s, 0.0]) for s in q.s]
    d = np.array([np.linalg.norm(b - pivot) for b in pins])
    mu = np.degrees(np.arccos((l1**2 + l2**2 - d**2) / (2 * l1 * l2)))  # interior, 0-180 deg
    np.testing.assert_allclose(q.transmission_angle, np.minimum(mu, 180 - mu), atol=1e-9)  # acute
    # the dead point beyond the stroke: arm and coupler straight, |pin - pivot| = l1 + l2
    assert q.toggle[0] == pytest.approx(math.sqrt((l1 + l2) ** 2 - l3**2), abs=1e-12)
    np.testing.assert_allclose(q.toggle_distance, q.toggle[0] - q.s, rtol=1e-15)
    # the mechanical advantage at s is the clamp's on the pipe touched at s
    for k in (2, 6):
        c = hand.clamp(float(q.od[k]))
        assert c.contact.s_contact == pytest.approx(q.s[k], abs=1e-9)
        assert q.mechanical_advantage[k] == pytest.approx(c.mechanical_advantage, rel=1e-6)


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_clamp_json(design):
    p = run("clamp", "master", "--pipe", "5in", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for k in ("hand", "pipe_od_m", "s_contact_m", "phi1_contact_rad", "normal_forces_N", "clamp_force_N",
              "mechanical_advantage", "transmission_angle_deg", "grip_capacity_N", "grip_torque_capacity_N_m"):
        assert k in out
    c = design.hand("master").clamp("5in")
    assert out["clamp_force_N"] == pytest.approx(c.clamp_force, rel=1e-15)
    assert out["normal_forces_N"] == [list(n) for n in c.normal_forces] and len(out["normal_forces_N"]) == 2
    acute = math.degrees(c.contact.transmission_angle)  # the library's and the JSON's: the acute angle
    assert out["pipe_od_m"] == 0.127 and out["transmission_angle_deg"] == pytest.approx(acute) and 0 < acute <= 90
    f = json.loads(run("clamp", "adjusting", "--pipe", "0.1", "--force", "1000", "--friction", "--json").stdout)
    assert f["cylinder_force_N"] == 1000.0 and 0 < f["friction_reduction"] < 1 and f["pipe_weight_N"] is None


@pytest.mark.slow
def test_cli_clamp_text_and_chart(tmp_path):
    p = run("clamp", "positioning", "--pipe", "3-1/2in")
    assert p.returncode == 0 and "clamping force" in p.stdout and "rollers roll" in p.stdout
    png = tmp_path / "chart.png"
    p = run("clamp", "--chart", str(png))
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    p = run("clamp", "master")
    assert p.returncode == 2 and "give HAND and --pipe SIZE" in p.stderr


@pytest.mark.slow
def test_cli_hands_reports_quality(tmp_path):
    p = run("hands", "--json")
    rows = json.loads(p.stdout)["hands"]
    assert rows[0]["phi1_deg"][0] == pytest.approx(85.649, abs=1e-3)  # the existing fields stay
    assert rows[0]["claw"]["kind"] == "v_block" and rows[0]["reach"]["od_min_m"] < 0.0889
    assert len(rows[1]["quality"]["mechanical_advantage"]) == 41
    text = run("hands", "--plot", str(tmp_path / "q.png")).stdout
    assert "mechanism quality" in text and "master       eq1" in text and (tmp_path / "q.png").exists()


def test_a_contact_near_the_stroke_end_is_warned_about(design):
    """A pipe just above the smallest the claws reach is touched just before the stroke end: the
    contact says how far before (the stroke end minus the contact stroke) and warns below the reserve."""
    from pipeclamp.contact import solve

    h = design.hand("master")
    reserve = max(solve.STROKE_RESERVE_MIN, solve.STROKE_RESERVE_SHARE * (h.stroke[1] - h.stroke[0]))
    ok = solve.contact(h, "5in")
    assert ok.stroke_left == pytest.approx(h.stroke[1] - ok.s_contact, abs=1e-15) and ok.stroke_reserve == reserve
    assert ok.stroke_left > reserve and ok.warnings == ()
    near = solve.contact(h, h.reach().od_min * 1.0005)
    assert 0 < near.stroke_left < reserve
    (w,) = near.warnings
    assert "before the stroke end" in w and f"{reserve * 1e3:.3g} mm" in w
    cl = h.clamp(h.reach().od_min * 1.0005)
    assert cl.as_dict()["warnings"] == [w] and cl.as_dict()["stroke_left_m"] == near.stroke_left


def _low_supply_master_text():
    """The reference design with the master hand on a named pump supply whose compensator is set to 15 MPa,
    below the design's 16 MPa supply_pressure."""
    text = replace_in_reference("pump_flow = 1.021e-4", 'supply = "low"')
    return text.replace("[friction]", "[hydraulics.supplies.low]\nmax_flow = 1.021e-4\ncompensator_pressure = 15e6\n\n"
                        "[friction]", 1)


def test_clamp_defaults_to_the_hands_supply_pressure(tmp_path, capsys):
    """A hand whose supply's compensator is below the design's supply_pressure clamps at the compensator's
    setting, and clamp says so (text and JSON); the other hands keep supply_pressure."""
    from pipeclamp.cli import main

    text = _low_supply_master_text()
    d = parse_design(text)
    assert d.hydraulics.supply_pressure == 16e6
    low, ref = d.hand("master").clamp("5in"), d.hand("master").clamp("5in", pressure=15e6)
    assert low.pressure == 15e6 and low.clamp_force == pytest.approx(ref.clamp_force, rel=1e-15)
    path = tmp_path / "low.toml"
    path.write_text(text)
    assert main(["clamp", "master", "--pipe", "5in", "--json", "--design", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pressure_Pa"] == 15e6 and out["pressure_source"] == "compensator_pressure"
    assert out["clamp_force_N"] == pytest.approx(ref.clamp_force, rel=1e-15)
    assert main(["clamp", "adjusting", "--pipe", "5in", "--json", "--design", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["pressure_Pa"] == 16e6 and out["pressure_source"] == "supply_pressure"
    assert main(["clamp", "master", "--pipe", "5in", "--design", str(path)]) == 0
    assert "15 MPa on the bore, its supply's compensator_pressure" in capsys.readouterr().out
    assert main(["clamp", "master", "--pipe", "5in", "--pressure", "1.2e7", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["pressure_source"] == "--pressure"


@pytest.mark.slow
def test_cli_clamp_chart_errors_name_the_spelling_typed(tmp_path):
    for option in ("--chart", "--plot"):
        p = run("clamp", "master", option, str(tmp_path / "x.bmp"))
        assert p.returncode == 2 and f"{option} '" in p.stderr and "Traceback" not in p.stderr
        p = run("clamp", option, str(tmp_path / "c.png"), "--json")
        assert p.returncode == 2 and f"with {option} FILE alone" in p.stderr
    p = run("clamp", "--chart", str(tmp_path / "c.png"), "--plot", str(tmp_path / "d.png"))
    assert p.returncode == 2 and "--chart: the old spelling of --plot; give one of them" in p.stderr
