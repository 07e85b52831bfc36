"""The least-energy move: within 0.5 % of the true least energy (an analytic bound, an independent
time-domain formulation), its reported energy the move's own, and the tie-breaker's bound."""

import numpy as np
import pytest

from pipeclamp.errors import InputError
from pipeclamp.optimize import time_domain


def kinetic_bound(hand, duration):
    """The least energy of any rest-to-rest move of the equivalent model over the stroke in
    ``duration``, without a moment: the cylinder must at least supply the largest kinetic energy
    K, and with at most K the move takes at least the integral of sqrt(m_eq(s) / (2 K)) ds. So
    E >= (integral of sqrt(m_eq / 2) ds / T)^2, approached as the force limits grow."""
    s = np.linspace(*hand.stroke, 20001)
    st = hand.state(s)
    m = hand.claws * hand.J1 * st.dphi1_ds**2 + hand.m_rod
    f = np.sqrt(m / 2)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s)) / duration) ** 2


def move_energy_independently(move, refine=80):
    """The hydraulic energy of a move, integrated here: every interval on its own (constant
    acceleration, or constant jerk), the force from hand.state."""
    h = move._hand_obj
    total = 0.0
    jerk = move.jerk if move.jerk is not None else np.zeros(len(move.t) - 1)
    for k in range(len(move.t) - 1):
        tau = np.linspace(0.0, move.t[k + 1] - move.t[k], refine + 1)
        a = move.sddot[k] + jerk[k] * tau
        v = move.sdot[k] + move.sddot[k] * tau + 0.5 * jerk[k] * tau**2
        s = move.s[k] + move.sdot[k] * tau + 0.5 * move.sddot[k] * tau**2 + jerk[k] * tau**3 / 6
        p = np.maximum(h.state(np.clip(s, *h.stroke), v, a, 0.0).force * v, 0.0)
        total += float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(tau)))
    return total


@pytest.mark.parametrize("name, duration", [pytest.param("master", 4.0, marks=pytest.mark.slow), ("positioning", 1.0)])
def test_within_half_a_percent_of_the_least_energy(design, name, duration):
    """At the default limits the coasting speed stays below the speed limit and the force limits are
    far: the least energy is the kinetic bound to well within 0.5 %."""
    h = design.hand(name)
    bound = kinetic_bound(h, duration)
    r = h.optimize("energy", duration=duration)
    td = time_domain(h, "energy", duration=duration)
    for move in (r, td):
        assert move.status == "optimal", move.message
        assert bound * (1 - 1e-6) <= move.objective_value <= bound * 1.005
        assert move.duration == pytest.approx(duration, rel=1e-9)
    # the force is grid-dependent here (an impulse at each end), and the result says so
    assert any("acceleration unbounded by the model" in n for n in r.notes)


@pytest.mark.parametrize("name, limit, duration", [pytest.param("master", 20.0, 4.0, marks=pytest.mark.slow), ("adjusting", 25.0, 1.0)])
def test_two_formulations_agree_where_the_force_limits_bind(design, name, limit, duration):
    h = design.hand(name)
    r = h.optimize("energy", duration=duration, force_max=limit, force_min=-limit)
    td = time_domain(h, "energy", duration=duration, force_max=limit, force_min=-limit, intervals=150)
    assert r.status == td.status == "optimal"
    assert r.objective_value == pytest.approx(td.objective_value, rel=5e-3)
    assert r.objective_value >= kinetic_bound(h, duration) * (1 - 1e-6)
    assert max(r.violation.values()) <= 5e-3 and max(td.violation.values()) <= 5e-3


def test_reported_energy_is_the_moves_own(design):
    h = design.hand("master")
    for move in (h.optimize("energy", duration=4.0, force_max=20.0, force_min=-20.0),
                 time_domain(h, "energy", duration=4.0, force_max=20.0, force_min=-20.0)):
        assert move.objective_value == pytest.approx(move_energy_independently(move), rel=5e-3)


def test_tie_breaker_moves_the_energy_by_at_most_its_bound(design, monkeypatch):
    import pipeclamp.optimize.energy as energy

    h = design.hand("master")
    with_tie = h.optimize("energy", duration=4.0, force_max=20.0, force_min=-20.0)
    monkeypatch.setattr(energy, "ENERGY_SLACK", 0.0)
    without = h.optimize("energy", duration=4.0, force_max=20.0, force_min=-20.0)
    assert with_tie.objective_value <= without.objective_value * (1 + 1e-3) + 1e-12


def test_no_more_than_a_cosine_move(design):
    """At a given duration, the energy-optimal move uses no more hydraulic energy than a cosine move
    of the same duration."""
    h = design.hand("master")
    T = 4.0
    r = h.optimize("energy", duration=T, force_max=20.0, force_min=-20.0)
    assert r.status == "optimal" and r.duration == T
    from pipeclamp.profiles import Profile
    from pipeclamp.simulate import simulate

    t = np.linspace(0, T, 2001)
    D = h.stroke[1] - h.stroke[0]
    w = np.pi / T
    cos = Profile("cos", t, h.stroke[0] + D * (1 - np.cos(w * t)) / 2, D * w * np.sin(w * t) / 2,
                  D * w**2 * np.cos(w * t) / 2)
    c = simulate(h, cos).columns()
    e_cos = np.sum(np.maximum(c["force"] * c["sdot"], 0)[:-1] * np.diff(t))
    assert r.objective_value <= e_cos


def test_energy_needs_a_long_enough_duration(design):
    h = design.hand("master")
    r = h.optimize("energy", duration=1.0, force_max=20.0, force_min=-20.0)
    assert r.status == "infeasible" and "shorter than the minimum time" in r.message
    with pytest.raises(InputError, match="the energy objective needs a duration"):
        h.optimize("energy")


def test_a_load_driven_move_keeps_its_own_times(design):
    """Adjusting, a 2 N*m moment pushing the arms the way they move: the force is negative over the
    whole stroke, so the least energy needs less than the 2 s given. The node times are the move's
    own kinematics (2 h / (b_k + b_k+1) an interval; the last was once stretched to the duration,
    which made its energy up), the move says it ends early, and its energy is its own."""
    h = design.hand("adjusting")
    r = h.optimize("energy", duration=2.0, moment=2.0)
    assert r.status == "optimal", r.message
    b = np.abs(r.sdot)
    dt = 2 * np.diff(np.abs(r.s - r.s[0])) / (b[1:] + b[:-1])
    assert np.allclose(np.diff(r.t), dt, rtol=1e-9, atol=0)
    assert r.duration == r.t[-1] <= 2.0
    if r.duration < 2.0 * (1 - 1e-6):
        assert any("ends there and holds still" in n for n in r.notes)
    e = 0.0
    for k in range(len(r.t) - 1):
        tau = np.linspace(0.0, dt[k], 81)
        v = r.sdot[k] + r.sddot[k] * tau
        s = np.clip(r.s[k] + r.sdot[k] * tau + 0.5 * r.sddot[k] * tau**2, *h.stroke)
        p = np.maximum(h.state(s, v, np.full_like(tau, r.sddot[k]), 2.0).force * v, 0.0)
        e += float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(tau)))
    assert r.objective_value == pytest.approx(e, rel=5e-3, abs=1e-9)
