"""The multibody model's moves: the frictionless massless-coupler case is the equivalent model's,
every limit holds between the nodes where the friction law changes fastest, the problems of the
issue are solved at the default settings, and the least energy gives an answer or a reason."""

import dataclasses

import numpy as np
import pytest

from pipeclamp.optimize import default_limits, limits_with, minimum_time


def test_massless_coupler_without_friction_is_the_equivalent_model(design):
    h = dataclasses.replace(design.hand("positioning"), m2=0.0, J2=0.0)
    lim = limits_with(default_limits(h, h.hydraulics), force_max=30.0, force_min=-30.0)
    eq = minimum_time(h, limits=lim)
    mb = h.optimize("time", limits=lim, model="multibody", friction=False, intervals=60)
    assert mb.status == "optimal"
    assert abs(mb.duration / eq.duration - 1) <= 5e-3


def _dense_force(move, per_interval=4000, slow=50.0):
    """The multibody force, evaluated here on a dense uniform grid in every interval whose speed is
    within ``slow`` times the stiction velocity (where the friction law changes fastest)."""
    h = move._hand_obj
    vs = h.friction.stiction_velocity
    out = []
    for k in range(len(move.t) - 1):
        if min(abs(move.sdot[k]), abs(move.sdot[k + 1])) > slow * vs:
            continue
        tau = np.linspace(0.0, move.t[k + 1] - move.t[k], per_interval)
        a = np.full_like(tau, move.sddot[k])
        v = move.sdot[k] + a * tau
        s = np.clip(move.s[k] + move.sdot[k] * tau + 0.5 * a * tau**2, *h.stroke)
        out.append(h.state(s, v, a, 0.0, model="multibody").force)
    return np.concatenate(out)


def test_friction_limits_hold_between_the_nodes(design):
    """Master, 400/-300 N, 0.1 m/s: the force between nodes near the stiction velocity stays within
    the limits (it reached 402.9 N before the check was refined there)."""
    h = design.hand("master")
    r = h.optimize("time", model="multibody", force_max=400.0, force_min=-300.0, speed_max=0.1)
    assert r.status == "optimal", r.message
    f = _dense_force(r)
    assert np.max(f) <= 400.0 * (1 + 5e-3) and np.min(f) >= -300.0 * (1 + 5e-3)
    assert r.duration >= h.optimize("time", force_max=400.0, force_min=-300.0, speed_max=0.1).duration * (1 - 2e-3)


def test_positioning_at_the_default_settings(design):
    h = design.hand("positioning")
    r = h.optimize("time", model="multibody", force_max=60.0, force_min=-40.0, speed_max=0.3)
    assert r.status == "optimal", r.message
    assert max(r.violation.values()) <= 5e-3
    f = _dense_force(r)
    assert np.max(f) <= 60.0 * (1 + 5e-3) and np.min(f) >= -40.0 * (1 + 5e-3)


def test_least_energy_gives_an_answer_or_a_reason(design):
    h = design.hand("positioning")
    r = h.optimize("energy", model="multibody", duration=4.0)
    assert r.status in ("optimal", "failed")
    assert len(r.t) and r.duration == pytest.approx(4.0, rel=1e-9) and np.isfinite(r.objective_value)
    assert max(r.violation.values()) <= 5e-3
    eq = h.optimize("energy", duration=4.0)
    assert r.objective_value >= eq.objective_value  # friction and the coupler only cost energy
    if r.status != "optimal":
        assert "frictionless optimum" in r.message
