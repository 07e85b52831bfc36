"""The multibody model against independent checks.

* with a massless coupler and no friction it is the equivalent model;
* energy: cylinder power = rate of the kinetic energy of every link (from positions of the link
  points computed here from the loop and differentiated in time) + moment power - friction power;
* statics: with no motion the coupler is a two-force member and the reactions follow by hand;
* friction never adds energy, and its equations are solved to a tiny residual.
"""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest


def _traj(h, t):
    s0, s1 = h.stroke
    mid, a, w = 0.5 * (s0 + s1), 0.45 * (s1 - s0), 2.0
    return mid + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


def _points(h, phi1, phi2, s):
    """Pivot, arm tip, rod pin of each claw: walk the loop's vectors (numpy, from the description)."""
    vals = {**h.geometry, "s": s, "p1": phi1, "p2": phi2}
    names = [v.name for v in h.loop.vectors]
    n = len(names)
    pts = [np.zeros((2,) + np.shape(s))]
    for v in h.loop.vectors:
        L, a = v.length.evaluate(vals) + 0 * s, v.angle.evaluate(vals) + 0 * s
        pts.append(pts[-1] + v.sign * L * np.array([np.cos(a), np.sin(a)]))
    i_arm, i_cpl = names.index("arm"), names.index("coupler")
    if (i_cpl - i_arm) % n == 1:  # arm then coupler walking forward
        pivot, tip, pin = pts[i_arm], pts[i_arm + 1], pts[(i_cpl + 1) % n]
    else:
        pivot, tip, pin = pts[i_arm + 1], pts[i_arm], pts[i_cpl]
    return pivot, tip, pin


def _kinetic_energy(h, t, dt):
    """Whole-hand kinetic energy at times t, velocities by central differences of the link points."""
    def pts(tt):
        s, _, _ = _traj(h, tt)
        st = h.state(s)
        return _points(h, st.phi1, st.phi2, s), s

    (P0, A0, B0), s_m = pts(t - dt)
    (P1, A1, B1), s_p = pts(t + dt)
    vA = (A1 - A0) / (2 * dt)
    vB = (B1 - B0) / (2 * dt)
    vG2 = 0.5 * (vA + vB)
    arm0, arm1 = A0 - P0, A1 - P1
    cpl0, cpl1 = B0 - A0, B1 - A1
    w1 = (np.unwrap(np.arctan2(arm1[1], arm1[0]) - np.arctan2(arm0[1], arm0[0]))) / (2 * dt)
    w2 = (np.unwrap(np.arctan2(cpl1[1], cpl1[0]) - np.arctan2(cpl0[1], cpl0[0]))) / (2 * dt)
    sdot = (s_p - s_m) / (2 * dt)
    per_claw = 0.5 * h.J1 * w1**2 + 0.5 * h.m2 * np.sum(vG2**2, axis=0) + 0.5 * h.J2 * w2**2
    return h.claws * per_claw + 0.5 * h.m_rod * sdot**2


def test_massless_coupler_is_the_equivalent_model(hand):
    h = dataclasses.replace(hand, m2=0.0, J2=0.0)
    s, v, a = _traj(h, np.linspace(0, 3, 41))
    mb = h.state(s, v, a, 2.5, model="multibody", friction=False)
    eq = h.state(s, v, a, 2.5)
    np.testing.assert_allclose(mb.force, eq.force, rtol=1e-9, atol=1e-12 * np.max(np.abs(eq.force)))
    assert np.all(mb.friction_power == 0)


@pytest.mark.parametrize("friction", [False, True])
def test_energy_balance(hand, friction):
    t = np.linspace(0.1, 2.9, 57)
    dt = 1e-4  # outer difference (rate of the kinetic energy); inner: 1e-5 (velocities)
    M = 1.5
    s, v, a = _traj(hand, t)
    mb = hand.state(s, v, a, M, model="multibody", friction=friction)
    dke = (_kinetic_energy(hand, t + dt, 1e-5) - _kinetic_energy(hand, t - dt, 1e-5)) / (2 * dt)
    lhs = mb.force * mb.sdot
    rhs = dke + hand.claws * M * mb.dphi1 - mb.friction_power
    scale = np.max(np.abs(lhs))
    np.testing.assert_allclose(lhs, rhs, atol=1e-6 * scale)
    if friction:
        assert np.all(mb.friction_power <= 0) and np.max(-mb.friction_power) > 1e-4 * scale
        assert np.max(mb.residual) < 1e-9


def test_statics_by_hand(hand):
    """No motion, moment M: two-force coupler; F/2 and N are the rod-axis and normal parts of R_B."""
    s = np.linspace(*hand.stroke, 7)
    M = 4.0
    mb = hand.state(s, 0.0, 0.0, M, model="multibody", friction=False)
    np.testing.assert_allclose(mb.force, hand.claws * M * mb.dphi1_ds, rtol=1e-10)
    r = mb.reactions
    np.testing.assert_allclose(r.pivot, r.coupler_rod, rtol=1e-10)
    np.testing.assert_allclose(r.arm_coupler, r.coupler_rod, rtol=1e-10)
    np.testing.assert_allclose(r.rod_guide**2 + (mb.force / hand.claws) ** 2, r.coupler_rod**2, rtol=1e-9)


def test_friction_increases_the_force_needed(design):
    h = design.hand("master")
    s, v, a = 0.22, 0.02, 0.0
    with_f = h.state(s, v, a, 2.0, model="multibody")
    without = h.state(s, v, a, 2.0, model="multibody", friction=False)
    assert with_f.force > without.force  # extending: friction resists
    back = h.state(s, -v, a, 2.0, model="multibody")
    back0 = h.state(s, -v, a, 2.0, model="multibody", friction=False)
    assert back.force < back0.force  # retracting: friction resists the other way


def test_friction_coefficient_blend(design):
    """Well above 1.5 v_s the friction is dynamic: the friction power scales with mu_dynamic."""
    h = design.hand("positioning")
    base = h.state(0.22, 0.05, 0.0, 3.0, model="multibody")
    f2 = dataclasses.replace(h.friction, dynamic=0.15)
    half = dataclasses.replace(h, friction=f2).state(0.22, 0.05, 0.0, 3.0, model="multibody")
    assert half.friction_power == pytest.approx(0.5 * base.friction_power, rel=0.05)


def test_cli_multibody_json():
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "eval", "positioning", "--s", "0.21", "--sdot", "0.08",
                        "--model", "multibody", "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out["reactions"]) == {"pivot", "arm_coupler", "coupler_rod", "rod_guide"}
    assert out["friction_power"] <= 0
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "eval", "positioning", "--s", "0.21", "--sdot", "0.08",
                        "--model", "multibody", "--no-friction", "--json"], capture_output=True, text=True)
    assert json.loads(p.stdout)["friction_power"] == 0.0


def test_multibody_unavailable_for_a_swinging_cylinder():
    import pipeclamp
    from pipeclamp.errors import GeneratedCodeError

    from conftest import ROOT

    h = pipeclamp.load_design(ROOT / "examples" / "swing_cylinder.toml").hand("swing")
    with pytest.raises(GeneratedCodeError, match="no multibody model: loop swing_cylinder"):
        h.state(0.3, model="multibody")
