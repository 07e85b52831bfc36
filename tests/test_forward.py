"""Forward dynamics of the equivalent model, against energy and against inverse dynamics."""

import numpy as np
import pytest

from pipeclamp import profiles as P
from pipeclamp.errors import InputError
from pipeclamp.forward import forward


@pytest.mark.parametrize("moment", [0.0, 1.5])
def test_constant_force_energy(hand, moment):
    """From rest: the work of the force and the moments equals the kinetic energy at every instant."""
    force = 30.0 if hand.name != "master" else 60.0
    r = forward(hand, force, duration=3.0, moment=moment, dt=2e-3)
    st = hand.state(r.s, r.sdot)
    phi0 = hand.state(hand.stroke[0]).phi1
    work = force * (r.s - hand.stroke[0]) - hand.claws * moment * (st.phi1 - phi0)
    kinetic = hand.claws * 0.5 * hand.J1 * st.dphi1**2 + 0.5 * hand.m_rod * r.sdot**2
    np.testing.assert_allclose(kinetic, work, atol=1e-9 * np.max(np.abs(work)))
    assert r.end == "stroke end" and r.s[-1] == hand.stroke[1]
    assert np.all(np.diff(r.t) > 0) and r.end_time < 3.0
    # the accelerations reported are the model's
    np.testing.assert_allclose(hand.state(r.s, r.sdot, r.sddot, moment).force, force, rtol=1e-9)


def test_stops_at_stroke_end_on_time(design):
    h = design.hand("positioning")
    coarse = forward(h, 25.0, duration=2.0, dt=1e-2)
    fine = forward(h, 25.0, duration=2.0, dt=1e-3)
    assert coarse.end_time == pytest.approx(fine.end_time, rel=1e-9)


def test_runs_the_whole_duration_when_the_end_is_not_reached(design):
    h = design.hand("master")
    r = forward(h, 0.5, duration=0.2, dt=1e-3)
    assert r.end == "duration" and r.t[-1] == pytest.approx(0.2) and len(r.t) == 201


def test_a_pulling_force_stops_at_once(design):
    r = forward(design.hand("master"), -10.0, duration=1.0)
    assert r.end == "stroke start" and r.end_time < 1e-6


@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
def test_inverse_then_forward_gives_back_the_profile(design, name):
    h = design.hand(name)
    pr = P.table1_smooth(h, kind="step5", dt=1e-3)
    force = h.state(pr.s, pr.sdot, pr.sddot).force
    r = forward(h, (pr.t, force), pr.duration, dt=1e-3)
    n = len(r.t)
    # the adjusting hand comes back to rest exactly at its stroke start: the run may stop a step early there
    assert n >= len(pr.t) - 3
    assert np.max(np.abs(r.s - pr.s[:n])) <= 1e-6


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (dict(force=10.0, duration=-1.0), r"duration: must be a finite number > 0 s"),
        (dict(force=float("nan"), duration=1.0), r"force: must be a finite number in N"),
        (dict(force=10.0, duration=1.0, dt=0.0), r"dt: must be a finite number > 0 s"),
        (dict(force=10.0, duration=1.0, moment=float("inf")), r"moment: must be a finite number in N\*m"),
        (dict(force=(np.array([0.0, 0.0]), np.array([1.0, 2.0])), duration=1.0), r"t must start at 0 s or later and increase"),
        (dict(force=(np.array([0.0, 1.0]), np.array([1.0, np.nan])), duration=1.0), r"every t and force must be a finite"),
    ],
)
def test_bad_input(design, kwargs, pattern):
    with pytest.raises(InputError, match=pattern):
        forward(design.hand("master"), **kwargs)


@pytest.mark.parametrize("kind", ["step", "step5"])
@pytest.mark.slow
def test_driving_with_the_profile_force_gives_back_the_profile(hand, kind):
    """The force of a closed-form profile as a function of time: the profile comes back to 1e-9 m."""
    from pipeclamp.forward import profile_force

    pr = P.table1_smooth(hand, kind=kind)
    r = forward(hand, profile_force(hand, pr, moment=0.7), pr.duration, moment=0.7)
    n = len(r.t)
    assert n >= len(pr.t) - 3
    assert np.max(np.abs(r.s - pr.s[:n])) <= 1e-9
    # and the sampled force of the same profile is what the function gives on the grid
    from pipeclamp.forward import profile_force as pf

    F = np.asarray(pf(hand, pr, 0.7).map(len(pr.t))(pr.t)).ravel()
    np.testing.assert_allclose(F, hand.state(pr.s, pr.sdot, pr.sddot, 0.7).force, rtol=1e-10, atol=1e-10)


def test_profile_force_needs_a_closed_form(design):
    from pipeclamp.forward import profile_force

    h = design.hand("master")
    with pytest.raises(InputError, match="has no closed form"):
        profile_force(h, P.trapezoid(h, 0.2, 0.22, 0.01, 0.1))
