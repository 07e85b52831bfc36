"""Contact strokes and reach: against an independent geometric solution of the linkage and the claw
(:mod:`independent_geometry`), and the validation of the claw's fields."""

import subprocess
import sys

import numpy as np
import pytest

import pipeclamp
from conftest import REFERENCE_TEXT, replace_in_reference, single_hand_design
from pipeclamp import pipes
from pipeclamp.design import load_design, parse_design
from pipeclamp.errors import DesignError, InfeasibleError, InputError
from independent_geometry import _arm_angles, _clearance, independent_contact


@pytest.mark.parametrize("size", ["2-7/8in", "3-1/2in", "5in", "6-5/8in"])
def test_contact_stroke_against_geometry(hand, size):
    ct = hand.contact(size)
    ref = independent_contact(hand, pipes.get(size).od)
    assert ct.s_contact == pytest.approx(ref, abs=1e-10)
    assert hand.stroke[0] < ct.s_contact < hand.stroke[1]
    assert any(f["active"] for f in ct.faces)
    assert min(f["gap"] for f in ct.faces) == pytest.approx(0.0, abs=1e-12)
    # the arm angle at contact is the loop's
    assert ct.phi1_contact == pytest.approx(float(hand.state(ct.s_contact).phi1), abs=1e-12)


def _design_with_claw(claw_text, center, loop="eq1", geometry=None, stroke=(0.2, 0.2416)):
    branch = 1 if loop == "eq1" else -1  # the reference hands' assembly
    return parse_design(single_hand_design(loop=loop, geometry=geometry, stroke=stroke, branch=branch)
                        + f"pipe_center = {center}\n[hands.h.claw]\n{claw_text}\n").hand("h")


CUSTOM = [
    ("eq1", None, (0.2, 0.2416), 'kind = "roller"\npoint = [0.25, -0.2]\nradius = 0.03', "[0.33, 0.06]"),
    ("eq1", None, (0.2, 0.2416), 'kind = "v_block"\npoint = [0.2, -0.23]\nbisector = 200.0\nhalf_angle = 45.0',
     "[0.32, 0.06]"),
    ("eq3", {"l1": 0.14, "l2": 0.16, "l3": 0.10}, (0.05, 0.11), 'kind = "pad"\npoint = [0.06, 0.17]\nradius = 0.01',
     "[0.17, 0.0]"),
    ("eq3", {"l1": 0.14, "l2": 0.16, "l3": 0.10}, (0.05, 0.11),
     'kind = "v_block"\npoint = [0.044, 0.204]\nbisector = 179.5\nhalf_angle = 70.0', "[0.18, 0.0]"),
]


@pytest.mark.parametrize("loop, geometry, stroke, claw, center", CUSTOM)
@pytest.mark.slow
def test_other_claws_against_geometry(loop, geometry, stroke, claw, center):
    h = _design_with_claw(claw, center, loop, geometry, stroke)
    r = h.reach()
    assert r.od_min < r.od_max
    for od in np.linspace(r.od_min, r.od_max, 7)[1:-1]:
        ref = independent_contact(h, od)
        assert h.contact(float(od)).s_contact == pytest.approx(ref, abs=1e-10)


def test_reach_against_geometry(hand):
    r = hand.reach()
    O, th = _arm_angles(hand, np.array(hand.stroke))
    C = np.array(hand.pipe_center)
    assert r.od_max == pytest.approx(2 * _clearance(hand.claw, O, th[0], C), abs=1e-12)
    assert r.od_min == pytest.approx(2 * _clearance(hand.claw, O, th[1], C), abs=1e-12)  # closing all the way
    # the reference design's promise: API 3-1/2 in to 6-5/8 in within every hand's stroke
    assert {"3-1/2in", "4in", "4-1/2in", "5in", "5-1/2in", "6-5/8in"} <= set(r.pipes)


def test_out_of_reach_is_infeasible_with_the_range(design):
    h = design.hand("master")
    for od, why in ((0.25, "does not fit the open claws"), (0.02, "too small")):
        with pytest.raises(InfeasibleError) as e:
            h.contact(od)
        msg = str(e.value)
        r = h.reach()
        assert why in msg and f"reaches outside diameters {r.od_min:.6g} to {r.od_max:.6g} m" in msg and "\n" not in msg
        assert (od > r.od_max) if why.startswith("does not fit") else (od < r.od_min)


@pytest.mark.slow
def test_the_loop_listed_in_another_order_gives_the_same_contact(design):
    """eq1's vectors in another order and without names: the loop's frame is turned by 180 deg, so
    are the pipe's centre and nothing else; the contact is the same."""
    loop = """
[loops.my_eq1]
vectors = [
  { length = "l3", angle = "pi/2", sign = -1 },
  { length = "s", angle = "0", sign = -1 },
  { length = "l2", angle = "p2" },
  { length = "l1", angle = "p1" },
]
"""
    text = REFERENCE_TEXT.replace('[hands.master]\nloop = "eq1"', '[hands.master]\nloop = "my_eq1"')
    text = text.replace("pipe_center = [0.305, 0.060]", "pipe_center = [-0.305, -0.060]") + loop
    mine = parse_design(text).hand("master")
    for size in ("3-1/2in", "6-5/8in"):
        a, b = design.hand("master").contact(size), mine.contact(size)
        assert b.s_contact == pytest.approx(a.s_contact, abs=1e-12)
        assert b.faces[1]["rate"] == pytest.approx(a.faces[1]["rate"], rel=1e-10)


def test_hand_without_claw_says_so(design):
    text = replace_in_reference("pipe_center = [0.200, 0.0]", "")
    text = text[: text.index("[hands.adjusting.claw]")]
    h = parse_design(text).hand("adjusting")
    assert h.claw is None
    with pytest.raises(InputError, match="hand 'adjusting' has no claw: no contact features"):
        h.contact("5in")
    q = pipeclamp.contact.quality(h, 11)
    assert np.all(np.isnan(q.mechanical_advantage)) and np.all(np.isfinite(q.transmission_angle))


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        ('kind = "v_block"\npoint = [0.2079', 'kind = "hook"\npoint = [0.2079', "hands.master.claw.kind: must be one of 'pad', 'roller', 'v_block'"),
        ("half_angle = 60.0 ", "half_angle = 95.0 ", r"hands.master.claw.half_angle: must be > 0 deg and <= 90 deg, got 95 deg"),
        ("half_angle = 60.0 ", "half_angle = 0.0 ", "hands.master.claw.half_angle: must be > 0 deg"),
        ("radius = 0.025 ", "radius = 0.0 ", "hands.positioning.claw.radius: a roller needs a radius > 0 m"),
        ("radius = 0.025 ", "radius = -0.01 ", "hands.positioning.claw.radius: must be >= 0 m"),
        ("point = [0.260430, -0.213558]", "point = [0.260430]", r"hands.positioning.claw.point: expected \[x, y\]"),
        ("point = [0.260430, -0.213558]", 'point = [0.260430, -0.213558]\nbisector = 3.0', "hands.positioning.claw: unknown field 'bisector'"),
        ("pipe_center = [0.305, 0.060]", "pipe_center = [0.305, 0.07]",
         r"hands.master.pipe_center: must lie on the hand's symmetry line, the rod pin's line \(the line y = 0.06 m\)"),
        ("pipe_center = [0.200, 0.0]", "", "hands.adjusting: a claw needs pipe_center"),
        ("point = [0.260430, -0.213558]", "point = [-0.2, 0.0]", "hands.positioning.claw: the claw must close on pipe_center"),
        ("point = [0.0289779655, 0.2633540994]", "point = [-0.2, 0.0]",
         "hands.adjusting.claw: pipe_center must lie inside the V's opening"),
        ("bisector = 188.925953414", "bisector = 8.925953414", "hands.master.claw: pipe_center must lie inside the V's opening"),
        ("[contact]\nfriction = 0.2", "[contact]\nfriction = 0.0", "contact.friction: must be > 0"),
        ("damping = 5.0e3", "dampng = 5.0e3", "contact: unknown field 'dampng'"),
    ],
)
def test_claw_fields_are_validated(old, new, pattern):
    with pytest.raises(DesignError, match=pattern) as e:
        parse_design(replace_in_reference(old, new))
    assert "\n" not in str(e.value)


def test_contact_defaults_without_the_section():
    text = REFERENCE_TEXT[: REFERENCE_TEXT.index("\n[contact]\n")] + REFERENCE_TEXT[REFERENCE_TEXT.index("\n[hands.master]\n"):]
    h = parse_design(text).hand("master")
    assert (h.contact_settings.friction, h.contact_settings.stiffness) == (0.2, 1e8)


def test_pipe_catalogue():
    assert pipes.names()[0] == "2-3/8in" and len(pipes.CATALOGUE) == 8
    for p in pipes.CATALOGUE:
        assert p.od == pytest.approx(p.od_in * 0.0254, abs=1e-9)
        assert p.mass_per_length == pytest.approx(p.weight_lb_ft * 0.45359237 / 0.3048, rel=6e-3)
        assert pipes.get(p.name) is p and pipes.get(p.od) is p and pipes.get(repr(p.od)) is p
    assert pipes.get("5 IN").name == "5in" and pipes.get('3-1/2"').name == "3-1/2in" and pipes.get("3.5in").name == "3-1/2in"
    other = pipes.get(0.12)
    assert other.name == "0.12 m" and other.weight() is None
    assert pipes.get("5in").weight() == pytest.approx(29.02 * 28 * 9.80665)
    for bad in ("2in", "nan", "-0.1", 5.0, True, "40mm", "m"):
        with pytest.raises(InputError, match="pipe: "):
            pipes.get(bad)


def test_a_diameter_s_name_finds_its_pipe_again(capsys):
    """A diameter's pipe is named "0.04 m": that name (as a study's clamp_force[0.04] column carries
    it) gets the same pipe back; it said 'unknown size' with its own advice to give a diameter in m."""
    for od in (0.04, 0.12, 0.1143):
        p = pipes.get(od)
        assert pipes.get(p.name) == p and pipes.get(p.name.upper()) == p
    from pipeclamp.cli import main

    assert main(["sweep", "master", "--vary", "l1=0.12:0.124:2", "--metric", "x=clamp_force[0.04]", "--json"]) == 0
    m = __import__("json").loads(capsys.readouterr().out)["metrics"]
    nominal = pipeclamp.load_design().hand("master").clamp(0.04).clamp_force  # row 0 is the reference design
    assert nominal == pytest.approx(m["x_N"]["min" if m["x_N"]["row_min"] == 0 else "max"], rel=1e-9)


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


def test_cli_unreachable_exits_3_with_the_range():
    p = run("clamp", "positioning", "--pipe", "0.3")
    assert p.returncode == 3 and p.stdout == ""
    lines = p.stderr.strip().splitlines()
    r = load_design().hand("positioning").reach()
    assert len(lines) == 1 and f"reaches outside diameters {r.od_min:.6g} to {r.od_max:.6g} m" in lines[0]
    assert r.od_max < 0.3
