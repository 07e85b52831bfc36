"""A linkage that is not one of the paper's, described in a design file and derived without code changes."""

import math

import numpy as np
import pytest

import pipeclamp
from pipeclamp.design import parse_design

from conftest import REFERENCE_TEXT, ROOT, without_claw

EXAMPLE = ROOT / "examples" / "swing_cylinder.toml"


@pytest.fixture(scope="module")
def swing():
    return pipeclamp.load_design(EXAMPLE).hand("swing")


def test_loads_and_picks_branch(swing):
    assert swing.loop.name == "swing_cylinder"
    assert swing.loop.parameters == ("l1", "lc", "theta_c")
    assert swing.branch == -1


def test_closes_over_stroke(swing):
    s = np.linspace(*swing.stroke, 501)
    st = swing.state(s)
    rx, ry = swing.loop.residual(st.phi1, st.phi2, s, swing.geometry)
    assert np.max(np.hypot(rx, ry)) < 1e-12
    assert math.degrees(st.phi1[0]) == pytest.approx(138.437, abs=1e-3)


def test_the_cylinder_swings(swing):
    st = swing.state(np.array(swing.stroke))
    assert abs(st.phi2[1] - st.phi2[0]) > math.radians(2)


def test_velocities_against_finite_differences(swing):
    s = np.linspace(swing.stroke[0] + 1e-3, swing.stroke[1] - 1e-3, 21)
    h = 1e-6
    fd = (swing.state(s + h).phi1 - swing.state(s - h).phi1) / (2 * h)
    np.testing.assert_allclose(swing.state(s, sdot=1.0).dphi1, fd, rtol=1e-7)
    fd2 = (swing.state(s + h).phi2 - swing.state(s - h).phi2) / (2 * h)
    np.testing.assert_allclose(swing.state(s, sdot=1.0).dphi2, fd2, rtol=1e-6)


def test_power_balance(swing):
    t = np.linspace(0, 1, 21)
    mid, a, w = 0.285, 0.03, 4.0

    def traj(t):
        return mid + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)

    def ke(st):
        return swing.claws * 0.5 * swing.J1 * st.dphi1**2 + 0.5 * swing.m_rod * st.sdot**2

    dt = 1e-5
    st = swing.state(*traj(t), moment=2.0)
    dke = (ke(swing.state(*traj(t + dt))) - ke(swing.state(*traj(t - dt)))) / (2 * dt)
    np.testing.assert_allclose(st.force * st.sdot, dke + swing.claws * 2.0 * st.dphi1, atol=1e-8 * np.max(np.abs(dke)))


@pytest.mark.slow
def test_a_renamed_copy_of_eq1_gives_the_builtin_results(design):
    """The paper's loop, declared in a design file under another name, derives to the same numbers."""
    loop = """
[loops.my_eq1]
description = "eq1 again, declared by the user, vectors in another order"
vectors = [
  { length = "l3", angle = "pi/2", sign = -1 },
  { length = "s", angle = "0", sign = -1 },
  { length = "l2", angle = "p2" },
  { length = "l1", angle = "p1" },
]
"""
    # (the claw's pipe_center is a point of the loop's frame, which this order of the vectors turns by 180 deg)
    text = without_claw(REFERENCE_TEXT, "master").replace('[hands.master]\nloop = "eq1"', '[hands.master]\nloop = "my_eq1"') + loop
    mine = parse_design(text).hand("master")
    assert mine.loop.name == "my_eq1"
    ref = design.hand("master")
    s = np.linspace(*ref.stroke, 33)
    a = ref.state(s, sdot=0.02, sddot=0.5, moment=3.0)
    b = mine.state(s, sdot=0.02, sddot=0.5, moment=3.0)
    for name in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12, atol=1e-15)


@pytest.mark.slow
def test_eq12_frame_loop_is_describable(design):
    """The paper's Eq. 12 frame (piston along y, phi2 measured from the arm) as a design loop."""
    loop = """
[loops.eq12]
description = "Eq. 12: l3 = l1 cos p1 + l2 cos(p1 - p2), s = l1 sin p1 + l2 sin(p1 - p2)"
vectors = [
  { length = "l1", angle = "p1" },
  { length = "l2", angle = "p1 - p2" },
  { length = "l3", angle = "0", sign = -1 },
  { length = "s", angle = "pi/2", sign = -1 },
]
"""
    ref = design.hand("master")
    p1 = 90.0 - ref.p1_start_deg
    p2 = p1 - (90.0 - ref.p2_start_deg)
    text = without_claw(REFERENCE_TEXT, "master").replace('[hands.master]\nloop = "eq1"', '[hands.master]\nloop = "eq12"') + loop
    text = text.replace("p1_start = 85.649 ", f"p1_start = {p1!r} ").replace("p2_start = -17.354 ", f"p2_start = {p2!r} ")
    mine = parse_design(text).hand("master")
    s = np.linspace(*ref.stroke, 17)
    a = ref.state(s, sdot=0.02, sddot=0.5, moment=3.0)
    b = mine.state(s, sdot=0.02, sddot=0.5, moment=-3.0)  # phi1 turns the other way in this frame
    np.testing.assert_allclose(b.phi1, np.pi / 2 - a.phi1, atol=1e-12)
    np.testing.assert_allclose(b.phi2, a.phi2 - a.phi1, atol=1e-12)  # = (pi/2 - phi1) - (pi/2 - phi2)
    np.testing.assert_allclose(b.force, a.force, rtol=1e-11)
