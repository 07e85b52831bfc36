"""The equivalent model's cylinder force against independent formulations.

* power balance: cylinder power = rate of kinetic energy + moment power of both claws;
* static virtual work: with no motion, F = 2 M dphi1/ds;
* the paper's unilateral model in its own coordinate phi1 (Eq. 9-11), evaluated
  with finite differences of J_v(phi1) along the stroke.
"""

import numpy as np
import pytest


def _trajectory(hand, t):
    s0, s1 = hand.stroke
    mid, a, w = 0.5 * (s0 + s1), 0.45 * (s1 - s0), 2.5
    return mid + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


def _kinetic_energy(hand, st):
    return hand.claws * 0.5 * hand.J1 * st.dphi1**2 + 0.5 * hand.m_rod * st.sdot**2


@pytest.mark.parametrize("moment", [0.0, 4.0, -2.5])
def test_power_balance(hand, moment):
    t = np.linspace(0.0, 2.5, 61)
    dt = 1e-5
    st = hand.state(*_trajectory(hand, t), moment=moment)
    ke_plus = _kinetic_energy(hand, hand.state(*_trajectory(hand, t + dt)))
    ke_minus = _kinetic_energy(hand, hand.state(*_trajectory(hand, t - dt)))
    dke = (ke_plus - ke_minus) / (2 * dt)
    cylinder_power = st.force * st.sdot
    moment_power = hand.claws * moment * st.dphi1  # the arms turn against -M
    balance = dke + moment_power
    scale = np.max(np.abs(cylinder_power)) + np.max(np.abs(dke))
    np.testing.assert_allclose(cylinder_power, balance, atol=1e-8 * scale)


def test_static_force_is_virtual_work(hand):
    s = np.linspace(*hand.stroke, 21)
    M = 7.0
    st = hand.state(s, moment=M)
    sol = hand.solve_loop(s)  # plain numpy velocity ratio
    np.testing.assert_allclose(st.force, hand.claws * M * sol.dp1_ds, rtol=1e-12)


def test_force_is_linear_in_sddot_and_quadratic_in_sdot(hand):
    s = 0.5 * sum(hand.stroke)
    f = lambda v, a: hand.state(s, sdot=v, sddot=a).force  # noqa: E731
    assert f(0.0, 0.0) == 0.0
    assert f(0.2, 0.0) == pytest.approx(4 * f(0.1, 0.0), rel=1e-12)
    assert f(-0.1, 0.0) == pytest.approx(f(0.1, 0.0), rel=1e-12)
    assert f(0.0, 2.0) == pytest.approx(2 * f(0.0, 1.0), rel=1e-12)


def test_paper_force_relation(hand):
    """force_paper carries the whole rod mass in each half: 2*F_paper - F = m_rod * sddot."""
    t = np.linspace(0, 2, 17)
    s, v, a = _trajectory(hand, t)
    st = hand.state(s, sdot=v, sddot=a, moment=1.3)
    np.testing.assert_allclose(2 * st.force_paper - st.force, hand.m_rod * a, atol=1e-10 * np.max(np.abs(st.force)))


def test_paper_force_satisfies_eq_9_to_11(hand):
    """Eq. 11 in the paper's coordinate phi1: M_v = J_v phi1dd + 0.5 phi1d^2 dJ_v/dphi1."""
    s = np.linspace(hand.stroke[0] + 1e-3, hand.stroke[1] - 1e-3, 15)
    v, a, M = 0.03, 0.4, 2.0
    st = hand.state(s, sdot=v, sddot=a, moment=M)
    ds_dphi = 1.0 / st.dphi1_ds
    Jv = lambda x: hand.J1 + hand.m_rod * (1.0 / hand.state(x).dphi1_ds) ** 2  # noqa: E731
    h = 1e-6
    dJv_dphi = (Jv(s + h) - Jv(s - h)) / (2 * h) * ds_dphi  # d/dphi1 = ds/dphi1 * d/ds
    Mv = Jv(s) * st.ddphi1 + 0.5 * st.dphi1**2 * dJv_dphi
    F_paper = (Mv + M) / ds_dphi  # Eq. 9: M_v = -M + F ds/dphi1
    np.testing.assert_allclose(st.force_paper, F_paper, rtol=1e-6)
