"""Motion profiles: Table 1 as published and smoothed, point-to-point moves, CSV samples, bad input."""

import numpy as np
import pytest

from pipeclamp import profiles as P
from pipeclamp.design import parse_design
from pipeclamp.errors import InputError

from conftest import replace_in_reference


def _consistent(pr, rtol=1e-3):
    """sdot and sddot are the time derivatives of s (trapezoidal integration back to s)."""
    s_from_v = pr.s[0] + np.concatenate([[0.0], np.cumsum(0.5 * (pr.sdot[1:] + pr.sdot[:-1]) * np.diff(pr.t))])
    v_from_a = pr.sdot[0] + np.concatenate([[0.0], np.cumsum(0.5 * (pr.sddot[1:] + pr.sddot[:-1]) * np.diff(pr.t))])
    ds = np.ptp(pr.s)
    assert np.max(np.abs(s_from_v - pr.s)) <= rtol * ds
    assert np.max(np.abs(v_from_a - pr.sdot)) <= rtol * np.max(np.abs(pr.sdot))


def test_table1_exactly_as_published(design):
    h = design.hand("master")
    pr = P.table1(h)
    assert pr.t[0] == 0 and pr.t[-1] == pytest.approx(3.20 + 2.55)
    assert np.max(pr.s) - h.stroke[0] == pytest.approx(0.0416, abs=1e-12)
    assert set(np.round(pr.sdot, 12)) == {0.013, -0.0163}
    assert np.all(pr.sddot == 0) and pr.events == (0.0, 3.2, pytest.approx(5.75))
    assert pr.s[-1] - h.stroke[0] == pytest.approx(0.0416 - 0.0163 * 2.55, abs=1e-12)


def test_table1_positioning_does_not_return(design):
    pr = P.table1(design.hand("positioning"))
    assert pr.s[-1] - pr.s[0] == pytest.approx(0.04 - 0.133 * 0.28, abs=1e-12)
    assert pr.notes == ()


def test_table1_adjusting_stops_at_the_stroke_start(design):
    h = design.hand("adjusting")
    pr = P.table1(h)
    assert pr.s[-1] == pytest.approx(h.stroke[0], abs=1e-12)
    assert any("retraction stops at the stroke start" in n and "0.040 mm" in n for n in pr.notes)


@pytest.mark.parametrize("kind, peak", [("step", 1.5), ("step5", 1.875)])
def test_table1_smooth(design, kind, peak):
    h = design.hand("master")
    pr = P.table1_smooth(h, ramp=0.05, kind=kind, dt=1e-4)
    _consistent(pr, rtol=1e-5)
    # net distance preserved; finite accelerations at the STEP's peak 1.5 (STEP5: 1.875) dv/ramp
    assert pr.s[-1] - h.stroke[0] == pytest.approx(0.0416 - 0.0163 * 2.55, abs=1e-12)
    assert np.max(np.abs(pr.sddot)) == pytest.approx(peak * (0.013 + 0.0163) / 0.05, rel=1e-3)
    assert pr.sdot[0] == 0 and abs(pr.sdot[-1]) < 1e-15
    assert np.max(pr.s) <= h.stroke[1]


def test_table1_smooth_rejects_bad_ramps(design):
    h = design.hand("positioning")
    with pytest.raises(InputError, match=r"ramp: must be a finite number > 0 s"):
        P.table1_smooth(h, ramp=-0.05)
    with pytest.raises(InputError, match=r"ramp: must not exceed the shortest Table 1 phase, 0.28 s"):
        P.table1_smooth(h, ramp=0.3)
    with pytest.raises(InputError, match="ramp kind"):
        P.table1_smooth(h, kind="step7")


def test_table1_beyond_the_stroke_is_rejected():
    text = replace_in_reference("extend_speed = 0.08000, extend_time = 0.50", "extend_speed = 0.08000, extend_time = 0.60")
    with pytest.raises(InputError, match=r"hands\.positioning\.table1: the extension \(48\.000 mm\) passes the stroke end by 8\.000 mm"):
        P.table1(parse_design(text).hand("positioning"))
    text = replace_in_reference("retract_speed = 0.01630, retract_time = 2.55", "retract_speed = 0.01630, retract_time = 3.0")
    with pytest.raises(InputError, match=r"hands\.master\.table1: the retraction .* passes the stroke start"):
        P.table1(parse_design(text).hand("master"))


def test_trapezoid(design):
    h = design.hand("master")
    pr = P.trapezoid(h, 0.2, 0.24, speed=0.02, accel=0.1, dt=1e-4)
    assert pr.s[-1] == pytest.approx(0.24, abs=1e-12) and pr.s[0] == 0.2
    assert np.max(pr.sdot) == pytest.approx(0.02) and np.max(np.abs(pr.sddot)) == pytest.approx(0.1)
    assert pr.duration == pytest.approx(0.04 / 0.02 + 0.02 / 0.1)
    _consistent(pr, rtol=1e-3)  # the acceleration jumps: trapezoidal integration errs by dt*da/2 there
    tri = P.trapezoid(h, 0.24, 0.239, speed=0.02, accel=0.1)  # too short to reach the speed
    assert np.min(tri.sdot) == pytest.approx(-np.sqrt(0.001 * 0.1), rel=1e-9) and tri.s[-1] == pytest.approx(0.239)


@pytest.mark.parametrize("dist", [0.04, 0.001])
def test_s_curve(design, dist):
    h = design.hand("master")
    pr = P.s_curve(h, 0.2, 0.2 + dist, speed=0.02, accel=0.1, jerk=1.0, dt=1e-4)
    assert pr.s[-1] == pytest.approx(0.2 + dist, abs=1e-12)
    assert np.max(pr.sdot) <= 0.02 * (1 + 1e-12) and np.max(np.abs(pr.sddot)) <= 0.1 * (1 + 1e-12)
    jerk = np.diff(pr.sddot) / np.diff(pr.t)
    assert np.max(np.abs(jerk)) <= 1.0 * (1 + 1e-9)
    assert abs(pr.sdot[-1]) < 1e-12 and abs(pr.sddot[-1]) < 1e-12
    _consistent(pr, rtol=1e-5)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (dict(s_from=0.2, s_to=0.3, speed=0.02, accel=0.1), r"to: 0\.3 m is outside the stroke of hand 'master'"),
        (dict(s_from=0.1, s_to=0.22, speed=0.02, accel=0.1), r"from: 0\.1 m is outside the stroke"),
        (dict(s_from=0.2, s_to=0.22, speed=-0.02, accel=0.1), r"speed: must be a finite number > 0 m/s"),
        (dict(s_from=0.2, s_to=0.22, speed=0.02, accel=0.0), r"accel: must be a finite number > 0 m/s\^2"),
        (dict(s_from=0.2, s_to=0.2, speed=0.02, accel=0.1), r"nothing to move"),
        (dict(s_from=0.2, s_to=0.22, speed=0.02, accel=0.1, dt=-1e-3), r"dt: must be a finite number > 0 s"),
    ],
)
def test_bad_moves(design, kwargs, pattern):
    with pytest.raises(InputError, match=pattern):
        P.trapezoid(design.hand("master"), **kwargs)


def test_csv(design, tmp_path):
    h = design.hand("master")
    t = np.linspace(0, 1, 201)
    s = 0.21 + 0.01 * np.sin(np.pi * t) ** 2
    f = tmp_path / "p.csv"
    f.write_text("t,s\n" + "\n".join(f"{a:.17g},{b:.17g}" for a, b in zip(t, s)))
    pr = P.from_csv(h, f)
    exact_v = 0.01 * np.pi * np.sin(2 * np.pi * t)
    assert np.max(np.abs(pr.sdot - exact_v)) < 2e-4 * np.max(np.abs(exact_v)) * 10
    bad = tmp_path / "bad.csv"
    bad.write_text("t,s\n0,0.21\n-1,0.21\n2,0.21\n")
    with pytest.raises(InputError, match="time must not be negative"):
        P.from_csv(h, bad)
    bad.write_text("t,s\n0,0.21\n1,0.5\n2,0.21\n")
    with pytest.raises(InputError, match=r"s = 0\.5 m at t = 1 s is outside the stroke"):
        P.from_csv(h, bad)
    bad.write_text("t,s\n0,0.21\n0,0.22\n2,0.21\n")
    with pytest.raises(InputError, match="increase strictly"):
        P.from_csv(h, bad)
    bad.write_text("time,x\n0,1\n")
    with pytest.raises(InputError, match="needs a header"):
        P.from_csv(h, bad)
    with pytest.raises(InputError, match="cannot be read"):
        P.from_csv(h, tmp_path / "none.csv")
