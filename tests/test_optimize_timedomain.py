"""Moves posed over time: the least-jerk move (the quintic), a jerk limit, the weighted mix, the end
speed, and a force profile that converges with the grid when the jerk limit binds."""

import numpy as np
import pytest

from pipeclamp.errors import InputError
from pipeclamp.optimize import default_limits, limits_with, minimum_time


@pytest.mark.slow
def test_jerk_optimal_is_the_quintic(design):
    """With limits far away, the minimum of the integral of jerk^2 is the quintic: 720 D^2 / T^5."""
    h = design.hand("positioning")
    D, T = 0.03, 1.0
    r = h.optimize("jerk", s_from=0.205, s_to=0.205 + D, duration=T, intervals=200)
    assert r.status == "optimal"
    assert r.objective_value == pytest.approx(720 * D**2 / T**5, rel=2e-3)
    tau = r.t / T
    quintic = 0.205 + D * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    assert np.max(np.abs(r.s - quintic)) < 1e-3 * D


def test_jerk_limit_binds_and_slows_the_move(design):
    h = design.hand("master")
    fast = h.optimize("time", force_max=20.0, force_min=-20.0)
    slow = h.optimize("time", force_max=20.0, force_min=-20.0, jerk_max=0.05)
    assert slow.status == "optimal" and slow.duration > fast.duration
    assert slow.violation["jerk_max"] <= 5e-3
    assert np.max(np.abs(slow.jerk)) == pytest.approx(0.05, rel=1e-3)
    assert [p["limit"] for p in slow.phases if p["phase"] != "cruise"] == ["jerk_max", "jerk_max"]
    assert not any("unbounded" in n for n in slow.notes)


@pytest.mark.slow
def test_force_converges_with_the_grid_when_the_jerk_limit_binds(design):
    h = design.hand("adjusting")
    peaks = [np.max(np.abs(h.optimize("time", jerk_max=2.0, intervals=n).force)) for n in (60, 120)]
    assert peaks[1] == pytest.approx(peaks[0], rel=1e-2)


def test_weighted_mix(design):
    h = design.hand("master")
    lim = limits_with(default_limits(h, h.hydraulics), force_max=20.0, force_min=-20.0)
    runs = [h.optimize("mix", weights={"time": 1.0, "jerk": w}, limits=lim) for w in (1e-4, 1e-2, 1.0)]
    assert all(r.status == "optimal" for r in runs)
    durations = [r.duration for r in runs]
    jerks = [float(np.sum(r.jerk**2 * np.diff(r.t))) for r in runs]
    assert durations == sorted(durations) and jerks == sorted(jerks, reverse=True)
    assert runs[0].duration >= minimum_time(h, limits=lim).duration * (1 - 2e-3)
    with pytest.raises(InputError, match="weights: unknown term 'speed'"):
        h.optimize("mix", weights={"speed": 1.0})
    with pytest.raises(InputError, match="not with an objective that weighs the time"):
        h.optimize("mix", weights={"time": 1.0}, duration=3.0)


def test_end_arm_speed_over_time(design):
    h = design.hand("master")
    td = h.optimize("jerk", duration=5.0, end_arm_speed=0.05)
    assert td.status == "optimal" and abs(h.state(float(td.s[-1]), float(td.sdot[-1])).dphi1) <= 0.05 * (1 + 1e-5)
