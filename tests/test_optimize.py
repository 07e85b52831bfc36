"""Minimum-time moves: agreement with the phase-plane method, each limit binding, infeasibility, the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp.errors import InputError
from pipeclamp.optimize import default_limits, limits_with, minimum_time, phase_plane_minimum_time


def _limits(hand, **kw):
    return limits_with(default_limits(hand, hand.hydraulics), **kw)


CASES = [
    dict(),  # the hydraulic defaults: the speed limit binds
    dict(force_max=20.0, force_min=-20.0),  # the force limits bind
    dict(force_max=60.0, force_min=-30.0, accel_max=0.05),  # the acceleration limit binds
]


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("direction", ["extend", "retract"])
def test_agrees_with_phase_plane(hand, case, direction):
    lim = _limits(hand, **CASES[case])
    a, b = (None, None) if direction == "extend" else (hand.stroke[1], hand.stroke[0])
    for moment in (0.0, 0.5):
        r = minimum_time(hand, a, b, lim, moment, intervals=100)
        pp, _, _ = phase_plane_minimum_time(hand, a, b, lim, moment)
        assert r.status == "optimal", r.message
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


def test_infeasible_moment(design):
    h = design.hand("positioning")
    r = minimum_time(h, limits=_limits(h, force_max=20.0, force_min=-20.0), moment=1.0)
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


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", "optimize", *args], capture_output=True, text=True)


def test_cli_json():
    p = _cli("master", "--force-max", "20", "--force-min", "-20", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for k in ("status", "duration", "objective", "t", "s", "sdot", "sddot", "force", "solve_time", "limits", "violation"):
        assert k in out, k
    assert out["status"] == "optimal" and out["objective"] == out["duration"]
    assert out["limits"]["force_max"] == {"value": 20.0, "unit": "N"}


def test_cli_infeasible_exit_3():
    p = _cli("adjusting", "--force-max", "20", "--force-min", "-20", "--moment", "1")
    assert p.returncode == 3
    assert p.stderr.count("\n") == 1 and "infeasible" in p.stderr and "Traceback" not in p.stderr
    p = _cli("adjusting", "--force-max", "20", "--force-min", "-20", "--moment", "1", "--json")
    assert p.returncode == 3 and json.loads(p.stdout)["status"] == "infeasible"


def test_cli_plot(tmp_path):
    p = _cli("positioning", "--force-max", "40", "--force-min", "-40", "--plot", str(tmp_path / "o.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "o.png").stat().st_size > 10_000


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


def test_energy_optimal(design):
    """At a given duration, the energy-optimal move uses no more hydraulic energy than a cosine move
    of the same duration, and at least the kinetic energy of the slowest possible cruise."""
    h = design.hand("master")
    T = 4.0
    r = h.optimize("energy", duration=T, force_max=20.0, force_min=-20.0)
    assert r.status == "optimal" and r.duration == T
    from pipeclamp.profiles import Profile
    from pipeclamp.simulate import simulate

    t = np.linspace(0, T, 2001)
    D = h.stroke[1] - h.stroke[0]
    w = np.pi / T
    cos = Profile("cos", t, h.stroke[0] + D * (1 - np.cos(w * t)) / 2, D * w * np.sin(w * t) / 2, D * w**2 * np.cos(w * t) / 2)
    c = simulate(h, cos).columns()
    e_cos = np.sum(np.maximum(c["force"] * c["sdot"], 0)[:-1] * np.diff(t))
    assert r.objective_value <= e_cos
    m_min = min(h.claws * h.J1 * h.state(x).dphi1_ds ** 2 + h.m_rod for x in np.linspace(*h.stroke, 50))
    assert r.objective_value >= 0.5 * m_min * (D / T) ** 2 * 0.99


def test_energy_needs_a_long_enough_duration(design):
    h = design.hand("master")
    r = h.optimize("energy", duration=1.0, force_max=20.0, force_min=-20.0)
    assert r.status == "infeasible" and "shorter than the minimum time" in r.message
    with pytest.raises(InputError, match="the energy objective needs a duration"):
        h.optimize("energy")


def test_cli_jerk():
    p = _cli("adjusting", "--objective", "jerk", "--duration", "2", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["objective_name"] == "jerk" and out["duration"] == 2.0


def test_moment_table_against_phase_plane(design):
    h = design.hand("adjusting")
    st = h.state(np.array(h.stroke))
    phi = np.sort(st.phi1)
    table = (np.array([phi[0] - 0.1, phi[1] + 0.1]), np.array([0.3, -0.2]))
    lim = _limits(h, force_max=25.0, force_min=-25.0)
    r = h.optimize("time", limits=lim, moment=table)
    pp, _, _ = phase_plane_minimum_time(h, limits=lim, moment=table)
    assert r.status == "optimal" and abs(r.duration / pp - 1) <= 2e-3
    with pytest.raises(InputError, match="phi1 must increase strictly"):
        h.optimize("time", moment=(np.array([1.0, 1.0]), np.array([0.0, 1.0])))


def test_sequence(design):
    from pipeclamp.optimize import sequence

    seq = sequence(design)
    alone = sum(design.hand(n).optimize("time").duration for n in ("positioning", "adjusting", "master"))
    assert seq.status == "optimal" and seq.cycle_time <= alone * (1 + 1e-9)
    faster = sequence(design, overlap=0.1)
    assert faster.cycle_time == pytest.approx(seq.cycle_time - 0.2, rel=1e-9)
    assert [m.hand for m in seq.moves] == ["positioning", "adjusting", "master"]
    with pytest.raises(InputError, match="overlap: must be a finite number >= 0 s"):
        sequence(design, overlap=-1.0)


def test_cli_sequence():
    p = _cli("--sequence", "--overlap", "0.05", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert [h["hand"] for h in out["hands"]] == ["positioning", "adjusting", "master"]
    assert out["hands"][1]["start"] == pytest.approx(out["hands"][0]["duration"] - 0.05)


def test_multibody_model_massless_coupler_matches_equivalent(design):
    """The time-domain multibody formulation, with the multibody model reduced to the equivalent one."""
    import dataclasses

    h = dataclasses.replace(design.hand("positioning"), m2=0.0, J2=0.0)
    lim = _limits(h, force_max=30.0, force_min=-30.0)
    eq = minimum_time(h, limits=lim)
    mb = h.optimize("time", limits=lim, model="multibody", friction=False, intervals=60)
    assert mb.status == "optimal"
    assert abs(mb.duration / eq.duration - 1) <= 5e-3


def test_end_arm_speed(design):
    h = design.hand("master")
    lim = _limits(h, force_max=20.0, force_min=-20.0)
    rest = minimum_time(h, limits=lim)
    gentle = minimum_time(h, limits=lim, end_arm_speed=0.05)
    pp, _, _ = phase_plane_minimum_time(h, limits=lim, end_arm_speed=0.05)
    assert gentle.status == "optimal" and gentle.duration < rest.duration
    assert abs(gentle.duration / pp - 1) <= 2e-3
    end_arm = abs(h.state(float(gentle.s[-1]), float(gentle.sdot[-1])).dphi1)
    assert 0 < end_arm <= 0.05 * (1 + 1e-5)
    td = h.optimize("jerk", duration=5.0, end_arm_speed=0.05)
    assert td.status == "optimal" and abs(h.state(float(td.s[-1]), float(td.sdot[-1])).dphi1) <= 0.05 * (1 + 1e-5)
    with pytest.raises(InputError, match="end_arm_speed: must be a finite number >= 0 rad/s"):
        minimum_time(h, end_arm_speed=-1.0)


def test_weighted_mix(design):
    h = design.hand("master")
    lim = _limits(h, force_max=20.0, force_min=-20.0)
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
    p = _cli("master", "--objective", "mix", "--weights", "time=1,jerk=0.01", "--force-max", "20", "--force-min", "-20", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["status"] == "optimal"
