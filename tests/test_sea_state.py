"""The grip under the vessel's motion, against hand calculations."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp import pipes
from pipeclamp.contact import vessel as V
from pipeclamp.errors import InputError

G = pipes.GRAVITY


def _v_hand(design):
    """A hand of the design whose claws are V blocks (the reference's master), and its clamp on 5in."""
    names = [n for n in design.hands if design.hand(n).claw.kind == "v_block"]
    if not names:
        pytest.skip("no V-block hand in the design")
    return design.hand(names[0])


def test_constant_tilt_by_hand(design, tmp_path):
    """A vessel heeled by a constant 12 deg (a time series): the claws carry m*g, of which m*g*cos along
    the pipe and m*g*sin in their plane; the motion's path (the loads from the vessel's attitude, the
    faces' normal forces at each instant) gives the static heel's margin and load exactly."""
    f = tmp_path / "heel.csv"
    f.write_text("t,roll_deg\n" + "".join(f"{t},12.0\n" for t in np.linspace(0, 5, 11)))
    h = design.hand("master")
    (res,) = V.slip_margins(h, ["5in"], V.VesselMotion.from_csv(f), height=25.0, static_tilt_deg=12.0)
    m = pipes.get("5in").mass(28.0)
    d = res.dynamic
    assert d["axial"] == pytest.approx(m * G * math.cos(math.radians(12)), rel=1e-12)
    assert d["in_plane"] == pytest.approx(m * G * math.sin(math.radians(12)), rel=1e-12)
    assert res.static["in_plane"] == pytest.approx(d["in_plane"], rel=1e-12)
    assert d["min_margin"] == pytest.approx(res.static["margin"], rel=1e-12)
    assert d["demand"] == pytest.approx(res.static["demand"], rel=1e-12)
    # the faces carry the in-plane weight: the margin is not the friction cone's mu * clamp / (m g)
    assert abs(d["min_margin"] / (res.capacity / (m * G)) - 1) > 1e-3


def test_the_static_heels_margin_by_hand_from_the_face_normals(design):
    # the heel's in-plane weight m g sin(heel) pulls the pipe along the loop frame's -x (pipeclamp.gravity's
    # direction), m g cos(heel) along it: the faces' increments are the least-norm forces that balance the
    # pull (equally stiff faces, a rigid pipe: the minimum of sum dN^2 with sum dN_i n_i = -load, solved here
    # by least squares on the 2 x faces equilibrium), friction carries the axial part
    h = _v_hand(design)
    heel = 20.0
    (res,) = V.slip_margins(h, ["5in"], static_tilt_deg=heel)
    mu, normals, pre = res.grip
    m, c, s = res.mass, math.cos(math.radians(heel)), math.sin(math.radians(heel))
    A = np.column_stack(normals)
    load = np.array([-m * G * s, 0.0])
    dN = np.linalg.lstsq(A, -load, rcond=None)[0]
    forces = np.asarray(pre) + dN
    assert np.all(forces > 0)  # no face lifts off at 20 deg
    np.testing.assert_allclose(A @ forces + load, A @ np.asarray(pre), rtol=0, atol=1e-9 * m * G)  # balanced
    assert res.static["in_plane"] == pytest.approx(m * G * s, rel=1e-12)
    assert res.static["demand"] == pytest.approx(m * G * c, rel=1e-12)
    assert res.static["margin"] == pytest.approx(mu * forces.sum() / (m * G * c), rel=1e-12)
    # the pull's direction matters: pulled along +x the faces would carry another sum
    other = np.asarray(pre) + np.linalg.lstsq(A, load, rcond=None)[0]
    assert abs(other.sum() / forces.sum() - 1) > 1e-3


def test_a_lateral_load_along_a_v_face_normal_needs_no_friction(design):
    # one V: a load pushing the pipe into a face along its normal raises that face's force by the load,
    # leaves the other face as it was, and leaves nothing to friction
    h = _v_hand(design)
    (res,) = V.slip_margins(h, ["5in"])
    mu, normals, pre = res.grip
    n1 = np.asarray(normals[0])
    c = 0.5 * pre[0]
    forces, rem = V.carry_in_plane(normals[:2], pre[:2], -c * n1)
    assert forces[0] == pytest.approx(pre[0] + c, rel=1e-12)
    assert forces[1] == pytest.approx(pre[1], rel=1e-12)
    assert np.all(np.abs(rem) <= 1e-12 * c)
    # both claws: the faces take it all (nothing to friction), in equilibrium with the load
    axial = 1000.0
    margin, forces, rem, demand = V.grip_margins(mu, normals, pre, (-c * n1).reshape(1, 2), [axial])
    assert np.all(np.abs(rem) <= 1e-9 * c) and demand[0] == pytest.approx(axial, rel=1e-12)
    push = np.sum(forces[0][:, None] * np.asarray(normals), axis=0) - np.sum(np.asarray(pre)[:, None]
                                                                               * np.asarray(normals), axis=0)
    np.testing.assert_allclose(push, c * n1, rtol=0, atol=1e-9 * c)
    assert margin[0] == pytest.approx(mu * np.sum(forces[0]) / axial, rel=1e-12)


def test_harmonic_roll_by_hand(design):
    """At the end of a roll of amplitude A and period T the vessel is heeled by A and turns back
    with angular acceleration w^2*A: a pipe h above the axis needs m*g*cos(A) along it and
    m*(g*sin(A) + w^2*A*h) across it, pushing it along -x (at T/4) or +x (at 3T/4) of the loop frame;
    the faces' normal forces take that (their lift-off included), friction the rest. The least margin is
    at one of the two ends."""
    h = design.hand("master")
    A, T, height = 22.5, 10.0, 30.0
    (res,) = V.slip_margins(h, ["6-5/8in"], V.VesselMotion.harmonic(roll_deg=A, roll_period=T), height=height)
    m, a, w = pipes.get("6-5/8in").mass(28.0), math.radians(A), 2 * math.pi / T
    axial, across = m * G * math.cos(a), m * (G * math.sin(a) + w * w * a * height)
    mu, normals, pre = res.grip
    ends = {}
    for t_end, sign in ((T / 4, -1.0), (3 * T / 4, 1.0)):
        forces, rem = V.carry_in_plane(normals, pre, (sign * across, 0.0))
        # the faces and friction hold the pipe: the faces' push and friction's share balance the load
        np.testing.assert_allclose(np.sum(forces[:, None] * np.asarray(normals), axis=0)
                                   - np.sum(np.asarray(pre)[:, None] * np.asarray(normals), axis=0) - rem,
                                   (-sign * across, 0.0), rtol=0, atol=1e-9 * across)
        ends[t_end] = (mu * np.sum(forces) / math.hypot(axial, np.hypot(*rem)), math.hypot(axial, np.hypot(*rem)))
    d = res.dynamic
    t_worst = min(ends, key=lambda k: ends[k][0])
    assert d["time"] == pytest.approx(t_worst) and abs(d["roll_deg"]) == pytest.approx(A)
    assert d["axial"] == pytest.approx(axial, rel=1e-9) and d["in_plane"] == pytest.approx(across, rel=1e-9)
    assert d["min_margin"] == pytest.approx(ends[t_worst][0], rel=1e-9)
    assert d["demand"] == pytest.approx(ends[t_worst][1], rel=1e-9)
    assert res.min_margin == min(res.static["margin"], d["min_margin"])
    # the pressure reported gives the required margin (the clamp recomputed at it, not scaled)
    (again,) = V.slip_margins(h, ["6-5/8in"], V.VesselMotion.harmonic(roll_deg=A, roll_period=T), height=height,
                              pressure=res.required_pressure)
    assert again.min_margin == pytest.approx(V.DEFAULT_MARGIN, rel=1e-9)
    assert again.required_pressure == pytest.approx(res.required_pressure, rel=1e-9)
    # the margin over time (the figure's and the table's) holds the reported least at its instant
    s = V.VesselMotion.harmonic(roll_deg=A, roll_period=T).sample()
    series = res.margins(s, height)
    assert float(np.min(series)) == pytest.approx(d["min_margin"], rel=1e-12)


def test_heave_and_pitch_by_hand(design):
    h = design.hand("master")
    mo = V.VesselMotion.harmonic(heave_m=2.0, heave_period=8.0)
    (res,) = V.slip_margins(h, ["4in"], mo, height=30.0)
    m = pipes.get("4in").mass(28.0)
    # no in-plane load: friction carries the whole axial load with the clamp's normal forces
    assert res.dynamic["demand"] == pytest.approx(m * (G + 2.0 * (2 * math.pi / 8.0) ** 2), rel=1e-9)
    assert res.dynamic["min_margin"] == pytest.approx(res.capacity / res.dynamic["demand"], rel=1e-9)
    # pitch alone about the transverse axis is roll turned by 90 deg: the same loads, across the hands'
    # symmetry line (loop y) instead of along it (loop x)
    s1 = V.VesselMotion.harmonic(pitch_deg=5.0, pitch_period=7.0).sample()
    s2 = V.VesselMotion.harmonic(roll_deg=5.0, roll_period=7.0).sample()
    l1, l2 = V.pipe_loads(s1, m, 30.0), V.pipe_loads(s2, m, 30.0)
    np.testing.assert_allclose(l1["in_plane"], l2["in_plane"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(l1["axial"], l2["axial"], rtol=1e-12)
    p1, p2 = V.loop_frame_loads(l1["vessel"]), V.loop_frame_loads(l2["vessel"])
    assert np.max(np.abs(p1[:, 0])) <= 1e-9 * np.max(np.abs(p1)) and np.max(np.abs(p2[:, 1])) <= 1e-9 * np.max(np.abs(p2))


def test_defaults_and_input_errors(design):
    mo = V.VesselMotion.harmonic()
    assert mo.roll.amplitude == pytest.approx(math.radians(22.5)) and mo.pitch is None
    with pytest.raises(InputError, match="roll: give both its amplitude"):
        V.VesselMotion.harmonic(roll_deg=5.0)
    with pytest.raises(InputError, match="heave period: must be > 0 s"):
        V.VesselMotion.harmonic(heave_m=1.0, heave_period=0.0)
    with pytest.raises(InputError, match="not in the catalogue"):
        V.slip_margins(design.hand("master"), [0.1])
    # the static heel within the heels every command takes (pipeclamp.gravity.TILT_RANGE_DEG), refused in one line
    from pipeclamp.gravity import TILT_RANGE_DEG

    assert TILT_RANGE_DEG == (-45.0, 45.0)
    for bad in (45.0, -60.0, float("nan")):
        with pytest.raises(InputError, match=r"^static_tilt_deg: must be .*within \(-45, 45\)"):
            V.slip_margins(design.hand("master"), ["5in"], static_tilt_deg=bad)
    V.slip_margins(design.hand("master"), ["5in"], static_tilt_deg=44.9)
    res = V.slip_margins(design.hand("master"), ["5in"])[0]
    assert res.static["tilt_deg"] == 15.0 and res.min_margin == min(res.static["margin"], res.dynamic["min_margin"])


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_sea_state():
    p = run("sea-state", "--all-pipes", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert [r["pipe"] for r in out["pipes"]] == pipes.names()
    assert all(r["min_slip_margin"] > 0 and r["required_pressure_Pa"] > 0 for r in out["pipes"])
    p = run("sea-state", "--pipe", "5in", "--roll-deg", "10", "--roll-period", "12", "--heave-m", "1",
            "--heave-period", "9")
    assert p.returncode == 0 and "5in" in p.stdout and "heave 1 m, period 9 s" in p.stdout
    p = run("sea-state", "--roll-deg", "10")
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    p = run("sea-state", "--pipe", "5in", "--static-tilt-deg", "60")
    assert p.returncode == 2 and p.stderr == "pipeclamp: error: --static-tilt-deg: must be within (-45, 45) deg, got 60 deg\n"
    assert "deg, within (-45, 45)" in " ".join(run("sea-state", "--help").stdout.split())
