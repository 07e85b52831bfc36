"""Loading and validating design files: every bad input gives a one-line DesignError."""

import math
import re

import pytest

import pipeclamp
from pipeclamp.design import parse_design
from pipeclamp.errors import DesignError

from conftest import REFERENCE_TEXT, replace_in_reference, single_hand_design, start_angles_deg


def _error(text) -> str:
    with pytest.raises(DesignError) as exc:
        parse_design(text)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_reference_design_loads_with_three_hands(design):
    assert list(design.hands) == ["master", "positioning", "adjusting"]
    assert design.hand("master").loop.name == "eq1"
    assert design.hand("adjusting").loop.name == "eq3"
    assert design.hand("master").geometry["l1"] == 0.120
    assert design.friction.static == 0.5 and design.friction.dynamic == 0.3


def test_reference_design_is_the_shared_file_plus_the_claws():
    """The shipped reference design is the shared file with the pipe's fields added (claws, pipe
    centres, [contact]) and the hydraulic circuit's (the oil's bulk modulus, each hand's pump flow,
    valve and hoses: issue 22): every other value is the same."""
    shipped = pipeclamp.load_design()
    from conftest import ROOT

    path = ROOT.parent / "shared" / "reference" / "design.toml"
    if path.exists():
        shared = pipeclamp.load_design(path)
        hyd = ("supply_pressure", "return_pressure", "relief_pressure", "oil_density")
        assert [getattr(shipped.hydraulics, k) for k in hyd] == [getattr(shared.hydraulics, k) for k in hyd]
        assert shipped.friction == shared.friction
        for name, h in shared.hands.items():
            t = shipped.hand(name).to_table()
            assert "claw" in t and "pipe_center" in t and "lines" in t and "pump_flow" in t
            for k in ("claw", "pipe_center", "lines", "pump_flow", "valve"):
                del t[k]
            ref = h.to_table()
            del ref["valve"]
            assert t == ref


def test_load_design_from_path(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text(REFERENCE_TEXT)
    d = pipeclamp.load_design(p)
    assert d.hand("positioning").stroke == (0.2, 0.24)


def test_unknown_hand(design):
    with pytest.raises(DesignError, match="hand 'foo' is not in the design"):
        design.hand("foo")


def test_missing_file(tmp_path):
    with pytest.raises(DesignError, match="cannot be read"):
        pipeclamp.load_design(tmp_path / "nope.toml")


def test_not_toml():
    assert "not valid TOML" in _error("[hands\nx=1")


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        ("l2 = 0.200\n", "", r"hands\.master: missing field 'l2'"),
        ("m1 = 8.0\n", "", r"hands\.master: missing field 'm1'"),
        ("m1 = 8.0\n", "m1 = 8.0\nmass = 3\n", r"hands\.master: unknown field 'mass'"),
        ("l1 = 0.120", "l1 = 0.0", r"hands\.master\.l1: must be >= 1e-06 m and <= 1000 m, got 0 m"),
        ("l3 = 0.060", "l3 = -0.06", r"hands\.master\.l3: must be >= 1e-06 m and <= 1000 m, got -0.06 m"),
        ("m1 = 8.0", "m1 = -8.0", r"hands\.master\.m1: must be >= 0\.001 kg and <= 1e\+06 kg, got -8 kg"),
        ("J2 = 0.0055", "J2 = 0.0", r"hands\.master\.J2: must be >= 1e-09 kg\*m\^2 and <= 1e\+06 kg\*m\^2, got 0"),
        ("m_rod = 5.0", "m_rod = 0", r"hands\.master\.m_rod: must be >= 0\.001 kg and <= 1e\+06 kg, got 0 kg"),
        ("J1 = 0.120", "J1 = 0.05", r"hands\.master\.J1: .*at least m1\*c1\^2 = 0.08"),
        ("l1 = 0.120", 'l1 = "long"', r"hands\.master\.l1: expected a finite number in m"),
        ("l1 = 0.120", "l1 = nan", r"hands\.master\.l1: expected a finite number in m"),
        ("stroke = [0.2000, 0.2416]", "stroke = [0.2416, 0.2000]", r"hands\.master\.stroke: .*s_max > s_min"),
        ("stroke = [0.2000, 0.2416]", "stroke = [0.2]", r"hands\.master\.stroke: expected \[s_min, s_max\]"),
        ('loop = "eq1"\nl1 = 0.120', 'loop = "eq9"\nl1 = 0.120', r"hands\.master\.loop: unknown loop type 'eq9'"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.040, rod = 0.045 }", r"hands\.master\.cylinder\.rod: must be smaller than the bore"),
        ("pin_radius = { pivot = 0.015,", "pin_radius = { pivot = -0.015,", r"hands\.master\.pin_radius\.pivot: must be > 0 m and <= 1 m, got -0.015 m"),
        ("static = 0.5", "static = 0.2", r"friction\.dynamic: must not exceed friction\.static"),
        ("stiction_velocity = 1.0e-3", "stiction_velocity = 0.0", r"friction\.stiction_velocity: must be > 0 rad/s and <= 100 rad/s"),
        ("supply_pressure = 16.0e6", "supply_pressure = -1.0", r"hydraulics\.supply_pressure: must be > 0 Pa and <= 1e\+10 Pa, got -1 Pa"),
        ("[friction]", "[frictions]", r"design: unknown field 'frictions'"),
        ("extend_time = 3.20,", "extend_time = -3.20,", r"hands\.master\.table1\.extend_time: must be > 0 s and <= 100000 s, got -3.2 s"),
    ],
)
def test_bad_fields(old, new, pattern):
    assert re.search(pattern, _error(replace_in_reference(old, new)))


def test_start_angle_matching_no_branch():
    msg = _error(replace_in_reference("p1_start = 85.649 ", "p1_start = 85.749 "))
    assert re.search(r"hands\.master\.p1_start/p2_start: \(85\.749, -17\.354\) deg matches no assembly branch", msg)
    assert "0.05 deg" in msg


def test_start_angle_tolerance_is_005_deg():
    exact = start_angles_deg("eq1", {"l1": 0.12, "l2": 0.2, "l3": 0.06}, 0.2, 1)
    ok = single_hand_design(start=(exact[0] + 0.049, exact[1] - 0.049))
    assert parse_design(ok).hand("h").branch == 1
    bad = single_hand_design(start=(exact[0] + 0.051, exact[1]))
    assert "matches no assembly branch" in _error(bad)


def test_other_branch_is_found():
    geometry = {"l1": 0.12, "l2": 0.2, "l3": 0.06}
    d = parse_design(single_hand_design(geometry=geometry, branch=-1))
    assert d.hand("h").branch == -1


def test_loop_that_does_not_close():
    # l2 too short for the rod pin to be reached over the stroke
    text = single_hand_design(geometry={"l1": 0.12, "l2": 0.2, "l3": 0.06}, stroke=(0.2, 0.40), start=(85.649, -17.354))
    msg = _error(text)
    assert re.search(r"hands\.h: the loop does not close at s = 0\.3\d* m; it must close over the whole stroke \[0\.2, 0\.4\] m", msg)


def test_dead_point_velocity_ratio_zero():
    # on branch -1 of this geometry the arm turns back (dphi1/ds = 0) near s = 0.1125 m
    geometry = {"l1": 0.12, "l2": 0.10, "l3": 0.06}
    msg = _error(single_hand_design(geometry=geometry, stroke=(0.09, 0.13), branch=-1))
    m = re.search(r"hands\.h: dead point at s = ([0-9.]+) m inside the stroke .*velocity ratio dphi1/ds is zero", msg)
    assert m and 0.11 < float(m.group(1)) < 0.115
    # the same geometry on the other branch has no dead point
    assert parse_design(single_hand_design(geometry=geometry, stroke=(0.09, 0.13), branch=1))


def test_dead_point_singular_at_full_extension():
    # l3 nearly 0: the arm and the coupler align near s = l1 + l2, the end of this stroke
    geometry = {"l1": 0.12, "l2": 0.2, "l3": 1e-6}
    msg = _error(single_hand_design(geometry=geometry, stroke=(0.25, 0.32), start=(10.0, 5.0)))
    assert "hands.h:" in msg and ("dead point" in msg or "does not close" in msg)


def test_no_hands():
    text = REFERENCE_TEXT[: REFERENCE_TEXT.index("[hands.master]")] + "[hands]\n"
    assert "hands: the design has no hand" in _error(text)


def test_custom_loop_name_clashes_with_builtin():
    text = REFERENCE_TEXT + '\n[loops.eq1]\nvectors = [{length="l1", angle="p1"}]\n'
    assert "loops.eq1: 'eq1' is a built-in loop type" in _error(text)


@pytest.mark.parametrize(
    "vectors, pattern",
    [
        ('[{length="l1", angle="p1"}, {length="s", angle="0"}]', r"expected a list of at least 3 vectors"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="p1"}, {length="s", angle="p2"}]', r"exactly 2 vectors"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="2*p2"}, {length="s", angle="0"}]', r"determine p1 and p2 uniquely"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="0.5*p2"}, {length="s", angle="0"}]', r"must be an integer"),
        ('[{length="p1", angle="p1"}, {length="l2", angle="p2"}, {length="s", angle="0"}]', r"may not depend on the unknown"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="p2"}, {length="s", angle="s"}]', r"may not depend on the piston"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="p2"}, {length="l3", angle="0"}]', r"no vector length depends on the piston"),
        ('[{length="l1", angle="p1"}, {length="l2", angle="p2"}, {length="s", angle="0", sign=2}]', r"sign: must be 1 or -1"),
        ('[{length="l1", angle="p1", color="red"}, {length="l2", angle="p2"}, {length="s", angle="0"}]', r"unknown field 'color'"),
        ('[{length="l1"}, {length="l2", angle="p2"}, {length="s", angle="0"}]', r"missing field 'angle'"),
    ],
)
def test_bad_loop_descriptions(vectors, pattern):
    text = REFERENCE_TEXT + f"\n[loops.mine]\nvectors = {vectors}\n"
    msg = _error(text)
    assert msg.startswith("loops.mine")
    assert re.search(pattern, msg)


def test_hand_of_custom_loop_needs_its_parameters():
    text = REFERENCE_TEXT + (
        '\n[loops.mine]\nvectors = [{length="l1", angle="p1"}, {length="s", angle="p2", sign=-1},'
        ' {length="lc", angle="theta_c", sign=-1}]\n'
    )
    text = text.replace('[hands.adjusting]\nloop = "eq3"', '[hands.adjusting]\nloop = "mine"')
    msg = _error(text)
    assert msg.startswith("hands.adjusting")
    assert "missing field 'lc'" in msg or "unknown field 'l2'" in msg


def test_start_angles_property(design):
    h = design.hand("master")
    assert h.start_angles == pytest.approx((math.radians(85.649), math.radians(-17.354)))


def test_pump_flow(design):
    h = design.hand("master")
    # the reference's pump gives the flow Table 1's extend speed implies (to its 4 digits)
    assert h.flow == h.pump_flow == pytest.approx(0.013 * math.pi / 4 * 0.1**2, rel=1e-3)
    line = next(x for x in REFERENCE_TEXT.splitlines() if x.startswith("pump_flow = 1.021e-4"))
    text = replace_in_reference(line, "pump_flow = 2.0e-4")
    assert parse_design(text).hand("master").flow == 2.0e-4
    assert re.search(r"hands\.master\.pump_flow: must be > 0 m\^3/s and <= 10 m\^3/s, got 0 m\^3/s", _error(replace_in_reference(line, "pump_flow = 0.0")))
    # without pump_flow, the flow Table 1 implies
    assert parse_design(replace_in_reference(line, "")).hand("master").flow == pytest.approx(0.013 * math.pi / 4 * 0.1**2)


def test_hand_round_trips_through_json(design):
    from pipeclamp.design import hand_from_json

    for h in design:
        back = hand_from_json(h.to_json())
        assert back.digest == h.digest and back.branch == h.branch
        assert back.claw == h.claw and back.pipe_center == h.pipe_center
        assert back.state(h.stroke[0] + 0.01, 0.02).force == pytest.approx(h.state(h.stroke[0] + 0.01, 0.02).force, rel=1e-15)


def test_hand_names_must_be_identifiers():
    text = REFERENCE_TEXT.replace("[hands.master]", '[hands."master-hand"]')
    assert "hands: the name 'master-hand' must be a C identifier" in _error(text)
