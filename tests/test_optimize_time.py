"""Minimum-time moves over the stroke: agreement with the phase-plane method (both methods), each
limit binding, shorter moves, infeasibility, the end speed, a moment table, the clamping sequence."""

import numpy as np
import pytest

from pipeclamp.design import PAPER_ORDER
from pipeclamp.errors import InputError
from pipeclamp.optimize import default_limits, limits_with, minimum_time, phase_plane_minimum_time, sequence


def _limits(hand, **kw):
    return limits_with(default_limits(hand, hand.hydraulics), **kw)


CASES = [
    dict(),  # the hydraulic defaults: the speed limit binds
    dict(force_max=20.0, force_min=-20.0),  # the force limits bind
    dict(force_max=60.0, force_min=-30.0, accel_max=0.05),  # the acceleration limit binds
]


@pytest.mark.parametrize("case", [0, *(pytest.param(c, marks=pytest.mark.slow) for c in range(1, len(CASES)))])
@pytest.mark.parametrize("direction", ["extend", "retract"])
@pytest.mark.parametrize("method", ["reachability", "ipopt"])
def test_agrees_with_phase_plane(hand, case, direction, method):
    lim = _limits(hand, **CASES[case])
    a, b = (None, None) if direction == "extend" else (hand.stroke[1], hand.stroke[0])
    for moment in (0.0, 0.5):
        r = minimum_time(hand, a, b, lim, moment, intervals=100, method=method)
        pp, _, _ = phase_plane_minimum_time(hand, a, b, lim, moment, points=4001)
        assert r.status == "optimal", r.message
        assert r.method == method
        assert abs(r.duration / pp - 1) <= 2e-3
        assert max(r.violation.values()) <= 5e-3


def test_each_limit_binds(design):
    h = design.hand("master")
    r = minimum_time(h, limits=_limits(h))
    assert np.max(r.sdot) == pytest.approx(r.limits.speed_max, rel=1e-6)
    r = minimum_time(h, limits=_limits(h, force_max=20.0, force_min=-20.0))
    assert np.max(r.force) == pytest.approx(20.0, rel=1e-4) and np.min(r.force) == pytest.approx(-20.0, rel=1e-4)
    r = minimum_time(h, limits=_limits(h, accel_max=0.05))
    assert np.max(np.abs(r.sddot)) == pytest.approx(0.05, rel=1e-4)
    sim = r.simulate().columns()
    assert np.max(np.abs(sim["sddot"])) <= 0.05 * (1 + 5e-3)
    assert sim["s"][0] == pytest.approx(h.stroke[0]) and sim["s"][-1] == pytest.approx(h.stroke[1])


def test_a_shorter_move_between_points(design):
    h = design.hand("positioning")
    r = h.optimize("time", s_from=0.23, s_to=0.21, force_max=30.0, force_min=-30.0)
    assert r.status == "optimal" and r.s[0] == 0.23 and r.s[-1] == pytest.approx(0.21)
    assert np.all(r.sdot <= 1e-12) and np.all(np.diff(r.t) > 0)


@pytest.mark.parametrize("method", ["reachability", "ipopt"])
def test_infeasible_moment(design, method):
    h = design.hand("positioning")
    r = minimum_time(h, limits=_limits(h, force_max=20.0, force_min=-20.0), moment=1.0, method=method)
    assert r.status == "infeasible"
    assert "force_min = -20 N cannot stop the rod against the moment at s = " in r.message


def test_bad_options(design):
    h = design.hand("master")
    with pytest.raises(InputError, match="force_max: must be a finite number > 0 N"):
        h.optimize(force_max=-1.0)
    with pytest.raises(InputError, match="speed_min: must be a finite number < 0 m/s"):
        h.optimize(speed_min=0.1)
    with pytest.raises(InputError, match="intervals: must be a whole number from 2 to 20000"):
        h.optimize(intervals=1)
    with pytest.raises(InputError, match="to: 0.3 m is outside the stroke"):
        h.optimize(s_to=0.3)
    with pytest.raises(InputError, match="objective: must be one of time, energy, jerk"):
        h.optimize("power")
    with pytest.raises(InputError, match="unknown option 'force_maximum'"):
        h.optimize(force_maximum=3.0)


@pytest.mark.slow
def test_end_arm_speed(design):
    h = design.hand("master")
    lim = _limits(h, force_max=20.0, force_min=-20.0)
    rest = minimum_time(h, limits=lim)
    pp, _, _ = phase_plane_minimum_time(h, limits=lim, end_arm_speed=0.05)
    for method in ("reachability", "ipopt"):
        gentle = minimum_time(h, limits=lim, end_arm_speed=0.05, method=method)
        assert gentle.status == "optimal" and gentle.duration < rest.duration
        assert abs(gentle.duration / pp - 1) <= 2e-3
        end_arm = abs(h.state(float(gentle.s[-1]), float(gentle.sdot[-1])).dphi1)
        assert 0 < end_arm <= 0.05 * (1 + 1e-5)
    with pytest.raises(InputError, match="end_arm_speed: must be a finite number >= 0 rad/s"):
        minimum_time(h, end_arm_speed=-1.0)


@pytest.mark.slow
def test_moment_table_against_phase_plane(design):
    h = design.hand("adjusting")
    st = h.state(np.array(h.stroke))
    phi = np.sort(st.phi1)
    table = (np.array([phi[0] - 0.1, phi[1] + 0.1]), np.array([0.3, -0.2]))
    lim = _limits(h, force_max=25.0, force_min=-25.0)
    r = h.optimize("time", limits=lim, moment=table)
    pp, _, _ = phase_plane_minimum_time(h, limits=lim, moment=table)
    assert r.status == "optimal" and r.method == "ipopt" and abs(r.duration / pp - 1) <= 2e-3
    with pytest.raises(InputError, match="phi1 must increase strictly"):
        h.optimize("time", moment=(np.array([1.0, 1.0]), np.array([0.0, 1.0])))


def test_sequence(design):
    seq = sequence(design)
    alone = sum(design.hand(n).optimize("time").duration for n in PAPER_ORDER)
    assert seq.status == "optimal" and seq.cycle_time <= alone * (1 + 1e-9)
    faster = sequence(design, overlap=0.1)
    assert faster.cycle_time == pytest.approx(seq.cycle_time - 0.2, rel=1e-9)
    assert [m.hand for m in seq.moves] == ["adjusting", "positioning", "master"]  # the paper's text order
    assert sequence(design, method="ipopt").cycle_time == pytest.approx(seq.cycle_time, rel=1e-5)
    with pytest.raises(InputError, match="overlap: must be a finite number >= 0 s"):
        sequence(design, overlap=-1.0)
