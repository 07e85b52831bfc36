"""Kinematics through the generated functions, against independent references.

References: the loop residual (numpy, from the loop description), the plain
numpy closed-form solution, finite differences, and the SymPy derivation
evaluated at 50 digits with mpmath.
"""

import math

import mpmath
import numpy as np
import pytest

from pipeclamp.functions import loop_functions
from pipeclamp.params import parameter_vector


def test_loop_residual_below_1e12_over_stroke(hand):
    s = np.linspace(*hand.stroke, 2001)
    st = hand.state(s)
    rx, ry = hand.loop.residual(st.phi1, st.phi2, s, hand.geometry)
    assert np.max(np.hypot(rx, ry)) < 1e-12


def test_start_angles_match_design(hand):
    st = hand.state(hand.stroke[0])
    assert math.degrees(st.phi1) == pytest.approx(hand.p1_start_deg, abs=1e-3)
    assert math.degrees(st.phi2) == pytest.approx(hand.p2_start_deg, abs=1e-3)


def test_reference_swings(design):
    # the design file's promise: each Table 1 stroke swings the arm through 19 to 32 deg
    for h in design:
        a = h.state(np.array(h.stroke)).phi1
        assert 19.0 <= abs(math.degrees(a[1] - a[0])) <= 32.0


def test_agrees_with_plain_numpy_solution(hand):
    s = np.linspace(*hand.stroke, 101)
    st = hand.state(s)
    sol = hand.solve_loop(s)
    np.testing.assert_allclose(st.phi1, sol.p1, rtol=0, atol=1e-13)
    np.testing.assert_allclose(st.phi2, sol.p2, rtol=0, atol=1e-13)
    np.testing.assert_allclose(st.dphi1_ds, sol.dp1_ds, rtol=1e-12)


def test_velocity_ratio_against_finite_differences(hand):
    s = np.linspace(hand.stroke[0] + 1e-4, hand.stroke[1] - 1e-4, 41)
    h = 1e-6
    fd1 = (hand.state(s + h).phi1 - hand.state(s - h).phi1) / (2 * h)
    fd2 = (hand.state(s + h).phi2 - hand.state(s - h).phi2) / (2 * h)
    st = hand.state(s, sdot=1.0)
    np.testing.assert_allclose(st.dphi1_ds, fd1, rtol=1e-7)
    np.testing.assert_allclose(st.dphi1, fd1, rtol=1e-7)
    np.testing.assert_allclose(st.dphi2, fd2, rtol=1e-6, atol=1e-7 * np.max(np.abs(fd1)))
    fdd = (hand.state(s + h).dphi1_ds - hand.state(s - h).dphi1_ds) / (2 * h)
    np.testing.assert_allclose(st.d2phi1_ds2, fdd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fdd)))


def test_time_rates_along_a_trajectory(hand):
    """phi(t) along s(t) = mid + a*sin(w t): rates and accelerations against time differences."""
    s0, s1 = hand.stroke
    mid, a, w = 0.5 * (s0 + s1), 0.4 * (s1 - s0), 3.0
    t = np.linspace(0.0, 2.0, 81)
    dt = 1e-5

    def s_of(t):
        return mid + a * np.sin(w * t)

    st = hand.state(s_of(t), sdot=a * w * np.cos(w * t), sddot=-a * w * w * np.sin(w * t))
    for name in ("phi1", "phi2"):
        p_plus = getattr(hand.state(s_of(t + dt)), name)
        p_minus = getattr(hand.state(s_of(t - dt)), name)
        p0 = getattr(hand.state(s_of(t)), name)
        rate = (p_plus - p_minus) / (2 * dt)
        acc = (p_plus - 2 * p0 + p_minus) / dt**2
        scale_r = np.max(np.abs(rate))
        scale_a = np.max(np.abs(acc))
        np.testing.assert_allclose(getattr(st, "d" + name), rate, atol=1e-7 * scale_r)
        np.testing.assert_allclose(getattr(st, "dd" + name), acc, atol=1e-4 * scale_a)


def _mp_reference(h, s, sdot, sddot, moment):
    """The SymPy derivation evaluated step by step with mpmath at 50 digits."""
    from pipeclamp_derive.state_program import loop_program

    prog = loop_program(h.loop)
    run = prog.evaluator(modules="mpmath")
    fns = loop_functions(h.loop)
    with mpmath.workdps(50):
        pv = [mpmath.mpf(float(x)) for x in parameter_vector(h, fns.params)]
        out = run(mpmath.mpf(s), mpmath.mpf(sdot), mpmath.mpf(sddot), mpmath.mpf(moment), *pv)
    return out


@pytest.mark.parametrize("frac", [0.0, 0.37, 1.0])
def test_against_high_precision_derivation(hand, frac):
    s = hand.stroke[0] + frac * (hand.stroke[1] - hand.stroke[0])
    sdot, sddot, moment = 0.05, -0.7, 3.0
    ref = _mp_reference(hand, s, sdot, sddot, moment)
    st = hand.state(s, sdot=sdot, sddot=sddot, moment=moment)
    for name in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper", "dphi1_ds", "d2phi1_ds2"):
        exact = float(ref[name])
        assert getattr(st, name) == pytest.approx(exact, rel=1e-12, abs=1e-14), name


def test_scalar_and_array_shapes(design):
    h = design.hand("master")
    st = h.state(0.22)
    assert isinstance(st.phi1, float) and isinstance(st.force, float)
    s = np.linspace(0.2, 0.24, 12).reshape(3, 4)
    st = h.state(s, sdot=0.01)
    assert st.phi1.shape == (3, 4) and st.force.shape == (3, 4) and st.sdot.shape == (3, 4)
    single = h.state(float(s[1, 2]), sdot=0.01)
    assert st.phi1[1, 2] == pytest.approx(single.phi1, rel=1e-15)
    assert st.force[1, 2] == pytest.approx(single.force, rel=1e-14)
    st = h.state(0.22, sdot=np.array([0.0, 0.01, 0.02]))
    assert st.dphi1.shape == (3,)
    assert h.state(np.array([])).phi1.shape == (0,)


def test_rejects_bad_inputs(design):
    from pipeclamp.errors import InputError

    h = design.hand("master")
    with pytest.raises(InputError, match=r"s: 0\.25 m is outside the stroke of hand 'master': valid range \[0\.2, 0\.2416\] m"):
        h.state(0.25)
    with pytest.raises(InputError, match="outside the stroke"):
        h.state(np.array([0.21, 0.19]))
    with pytest.raises(InputError, match="s: must be a finite number in m, got nan"):
        h.state(float("nan"))
    with pytest.raises(InputError, match="sdot: must be a finite number in m/s, got inf"):
        h.state(0.21, sdot=float("inf"))
    with pytest.raises(InputError, match="sddot: must be a finite"):
        h.state(0.21, sddot=np.array([0.0, np.nan]))
    with pytest.raises(InputError, match="moment: must be a finite"):
        h.state(0.21, moment=-np.inf)
    with pytest.raises(InputError, match="do not broadcast"):
        h.state(np.full(3, 0.21), sdot=np.zeros(2))
    with pytest.raises(InputError, match="expected a number"):
        h.state("abc")


def test_stroke_ends_are_valid(hand):
    st = hand.state(np.array(hand.stroke))
    assert np.all(np.isfinite(st.phi1))
