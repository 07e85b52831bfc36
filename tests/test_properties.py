"""Property tests over random valid geometries of both paper loop types.

A random geometry and stroke is drawn; the start angles come from the plain
numpy solution on a random branch; designs that validation rejects (no
closure, dead points) are skipped. On every accepted design the generated
functions must close the loop, match finite differences and satisfy the power
balance.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from pipeclamp.design import parse_design
from pipeclamp.errors import DesignError

from conftest import single_hand_design

lengths = st.floats(min_value=0.03, max_value=0.3, allow_nan=False)


@st.composite
def geometries(draw):
    loop = draw(st.sampled_from(["eq1", "eq3"]))
    l1, l2, l3 = draw(lengths), draw(lengths), draw(lengths)
    s0 = draw(st.floats(min_value=0.01, max_value=0.4))
    length = draw(st.floats(min_value=0.005, max_value=0.08))
    branch = draw(st.sampled_from([1, -1]))
    return loop, {"l1": l1, "l2": l2, "l3": l3}, (s0, s0 + length), branch


def _hand(loop, geometry, stroke, branch):
    import math

    from conftest import start_angles_deg

    p = start_angles_deg(loop, geometry, stroke[0], branch)
    assume(all(math.isfinite(x) for x in p))
    try:
        return parse_design(single_hand_design(loop, geometry, stroke, start=p)).hand("h")
    except DesignError:
        assume(False)


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


@SETTINGS
@given(geometries())
@pytest.mark.slow
def test_closure_and_rates(g):
    h = _hand(*g)
    s = np.linspace(*h.stroke, 64)
    stt = h.state(s, sdot=1.0)
    rx, ry = h.loop.residual(stt.phi1, stt.phi2, s, h.geometry)
    assert np.max(np.hypot(rx, ry)) < 1e-12
    inner = s[1:-1]
    d = 1e-6  # m: truncation error ~ d**2 * phi1''' / 6, rounding ~ 1e-16 / d: both far below the tolerance
    fd = (h.state(inner + d).phi1 - h.state(inner - d).phi1) / (2 * d)
    ref = h.state(inner, sdot=1.0).dphi1
    assert np.allclose(ref, fd, rtol=1e-5, atol=1e-7)


@SETTINGS
@given(geometries(), st.floats(-20, 20), st.floats(-2, 2))
def test_power_balance_random(g, moment, omega_scale):
    h = _hand(*g)
    s0, s1 = h.stroke
    mid, a, w = 0.5 * (s0 + s1), 0.4 * (s1 - s0), 1.0 + abs(omega_scale)
    t = np.linspace(0.0, 1.0, 9)
    dt = 1e-6

    def traj(t):
        return mid + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)

    def ke(x):
        return h.claws * 0.5 * h.J1 * x.dphi1**2 + 0.5 * h.m_rod * x.sdot**2

    x = h.state(*traj(t), moment=moment)
    dke = (ke(h.state(*traj(t + dt))) - ke(h.state(*traj(t - dt)))) / (2 * dt)
    lhs = x.force * x.sdot
    rhs = dke + h.claws * moment * x.dphi1
    scale = np.max(np.abs(lhs)) + np.max(np.abs(dke)) + 1e-12
    assert np.max(np.abs(lhs - rhs)) <= 1e-5 * scale
