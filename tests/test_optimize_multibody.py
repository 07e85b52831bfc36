"""The multibody model's moves: the frictionless massless-coupler case is the equivalent model's,
every limit holds between the nodes where the friction law changes fastest, the problems of the
issue are solved at the default settings, and the least energy with friction is optimal (its
energy the move's own, no feasible perturbation cheaper) or infeasible with the reason."""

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


@pytest.mark.slow
def test_friction_limits_hold_between_the_nodes(design):
    """Master, 400/-300 N, 0.1 m/s: the force between nodes near the stiction velocity stays within
    the limits (it reached 402.9 N before the check was refined there)."""
    h = design.hand("master")
    r = h.optimize("time", model="multibody", force_max=400.0, force_min=-300.0, speed_max=0.1)
    assert r.status == "optimal", r.message
    f = _dense_force(r)
    assert np.max(f) <= 400.0 * (1 + 5e-3) and np.min(f) >= -300.0 * (1 + 5e-3)
    assert r.duration >= h.optimize("time", force_max=400.0, force_min=-300.0, speed_max=0.1).duration * (1 - 2e-3)


@pytest.mark.slow
def test_positioning_at_the_default_settings(design):
    h = design.hand("positioning")
    r = h.optimize("time", model="multibody", force_max=60.0, force_min=-40.0, speed_max=0.3)
    assert r.status == "optimal", r.message
    assert max(r.violation.values()) <= 5e-3
    f = _dense_force(r)
    assert np.max(f) <= 60.0 * (1 + 5e-3) and np.min(f) >= -40.0 * (1 + 5e-3)


def _dense(move, per_interval=200):
    """The move sampled here on a uniform grid in every interval (constant acceleration from its
    nodes): (t, s, sdot, sddot), one row an interval; the kinematics must reach the next node."""
    h = move._hand_obj
    dt = np.diff(move.t)
    s0, v0, a = move.s[:-1], move.sdot[:-1], move.sddot[:-1]
    assert np.allclose(s0 + v0 * dt + 0.5 * a * dt**2, move.s[1:], rtol=0, atol=1e-9 * np.ptp(h.stroke))
    assert np.allclose(v0 + a * dt, move.sdot[1:], rtol=0, atol=1e-6 * np.max(np.abs(move.sdot)))
    tau = np.linspace(0.0, 1.0, per_interval)[None, :] * dt[:, None]
    s = np.clip(s0[:, None] + v0[:, None] * tau + 0.5 * a[:, None] * tau**2, *h.stroke)
    return move.t[:-1, None] + tau, s, v0[:, None] + a[:, None] * tau, np.broadcast_to(a[:, None], tau.shape)


def _energy_and_force(h, t, s, v, a, friction=True):
    """The hydraulic energy (J, the trapezoid on F*sdot where positive, each interval on its own) and
    the multibody force (N) on the samples of :func:`_dense`."""
    F = np.asarray(h.state(s.ravel(), v.ravel(), a.ravel(), 0.0, model="multibody", friction=friction).force)
    F = F.reshape(t.shape)
    p = np.maximum(F * v, 0.0)
    return float(np.sum(0.5 * (p[:, 1:] + p[:, :-1]) * np.diff(t, axis=1))), F


def _profile(s, b, duration):
    """The move through the positions s with the speeds |sdot| = b at them (x = b**2 linear in the
    distance between them), b scaled so that it takes ``duration``: (t, s, sdot, sddot) at the nodes."""
    xi = np.abs(s - s[0])
    h = np.diff(xi)
    b = b * np.sum(2 * h / (b[1:] + b[:-1])) / duration
    t = np.concatenate([[0.0], np.cumsum(2 * h / (b[1:] + b[:-1]))])
    sg = np.sign(s[-1] - s[0])
    acc = (b[1:] ** 2 - b[:-1] ** 2) / (2 * h)
    return t, s, sg * b, sg * np.concatenate([acc, [acc[-1]]])


@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
@pytest.mark.slow
def test_least_energy_with_friction_is_optimal(design, name):
    """4 s at the default limits: optimal, its energy the move's own on a finer grid, every limit met
    there, above the frictionless equivalent model's least energy, and no feasible perturbation of
    its speed profile (the same duration) uses less energy by more than 0.5 %."""
    h = design.hand(name)
    r = h.optimize("energy", model="multibody", duration=4.0)
    assert r.status == "optimal", r.message
    assert r.duration == pytest.approx(4.0, rel=1e-9) and r.t[-1] == pytest.approx(4.0, rel=1e-9)
    e, F = _energy_and_force(h, *_dense(r))
    assert r.objective_value == pytest.approx(e, rel=5e-3)
    lim = r.limits
    assert np.max(F) <= lim.force_max * (1 + 5e-3) and np.min(F) >= lim.force_min * (1 + 5e-3)
    assert np.max(r.sdot) <= lim.speed_max * (1 + 5e-3) and np.min(r.sdot) >= lim.speed_min * (1 + 5e-3)
    assert e >= h.optimize("energy", duration=4.0).objective_value  # the coupler and friction only cost energy
    xi = np.abs(r.s - r.s[0]) / abs(r.s[-1] - r.s[0])
    b = np.abs(r.sdot)
    bumps = [np.sin(np.pi * k * xi) for k in (1, 2, 3)] + [np.exp(-(((xi - c) / 0.05) ** 2)) for c in (0.05, 0.95)]
    tried = 0
    for bump in bumps:
        for eps in (-0.02, 0.02):
            p = _profile(r.s, b * (1 + eps * bump), 4.0)
            move = dataclasses.replace(r, t=p[0], s=p[1], sdot=p[2], sddot=p[3])
            e_p, F_p = _energy_and_force(h, *_dense(move, 50))
            if np.max(F_p) > lim.force_max or np.min(F_p) < lim.force_min or np.max(np.abs(p[2])) > lim.speed_max:
                continue
            tried += 1
            assert e_p >= e * (1 - 5e-3), (bump, eps)
    assert tried >= 6


@pytest.mark.slow
def test_least_energy_massless_coupler_without_friction_is_the_equivalent_models(design):
    """Without friction and the coupler's mass, the multibody least energy (sequential linearization
    of the Newton-Euler force) is the equivalent model's (its coefficients), also where a force
    limit binds."""
    h = dataclasses.replace(design.hand("positioning"), m2=0.0, J2=0.0)
    lim = limits_with(default_limits(h, h.hydraulics), force_max=30.0, force_min=-30.0)
    fastest = minimum_time(h, limits=lim).duration
    for duration in (4.0, 1.1 * fastest):
        eq = h.optimize("energy", limits=lim, duration=duration, intervals=60)
        mb = h.optimize("energy", limits=lim, duration=duration, intervals=60, model="multibody", friction=False)
        assert eq.status == mb.status == "optimal", mb.message
        assert mb.objective_value == pytest.approx(eq.objective_value, rel=5e-3)
        e, _ = _energy_and_force(h, *_dense(mb), friction=False)
        assert mb.objective_value == pytest.approx(e, rel=5e-3)


@pytest.mark.slow
def test_least_energy_shorter_than_the_multibody_minimum_time_is_infeasible(design):
    """Positioning, 60/-40 N, 0.3 m/s: 0.235 s is enough for the equivalent model (0.2304 s) but
    not for the multibody model with friction (0.2398 s)."""
    h = design.hand("positioning")
    kw = dict(force_max=60.0, force_min=-40.0, speed_max=0.3)
    assert h.optimize("energy", duration=0.235, **kw).status == "optimal"
    r = h.optimize("energy", model="multibody", duration=0.235, **kw)
    assert r.status == "infeasible"
    assert "shorter than the multibody model's minimum time" in r.message and "\n" not in r.message
    fastest = h.optimize("time", model="multibody", **kw)
    assert fastest.status == "optimal" and fastest.duration > 0.235


def test_a_heeled_minimum_time_move_starts_at_rest_and_is_slowed_in_step(design):
    """The heeled multibody minimum time (IPOPT meets its start at rest, b[0] = 0, to its tolerance)
    starts at exactly 0 and ends at its bound; slowed to end in step (``time_scaled``, as
    ``optimize --sequence --in-step`` does), its force is the heeled multibody model's at the scaled
    motion (evaluated here). A start within the rest tolerance of the move's speed counts as rest and
    becomes 0; a start beyond it is a moving start, refused."""
    from pipeclamp.errors import InputError
    from pipeclamp.optimize.result import OptimalMove
    from pipeclamp.optimize.synchronized import REST_TOLERANCE, time_scaled

    h = design.hand("master")
    tilt = 30.0
    mv = h.optimize("time", model="multibody", friction=False, tilt_deg=tilt, intervals=20)
    assert mv.status == "optimal" and mv.sdot[0] == 0.0 and mv.sdot[-1] == 0.0
    slow = time_scaled(mv, 1.7)
    assert slow.status == "optimal" and slow.duration == pytest.approx(1.7 * mv.duration, rel=1e-12)
    f = h.state(slow.s, slow.sdot, slow.sddot, model="multibody", friction=False, tilt_deg=tilt).force
    assert np.max(np.abs(slow.force - f)) <= 1e-9 * np.max(np.abs(f))
    v_max = float(np.max(np.abs(mv.sdot)))
    for start, rest in ((2e-36, True), (0.5 * REST_TOLERANCE * v_max, True), (1e3 * REST_TOLERANCE * v_max, False)):
        v = mv.sdot.copy()
        v[0] = start
        moved = OptimalMove(**{**mv.__dict__, "sdot": v})
        if rest:
            assert time_scaled(moved, 1.7).sdot[0] == 0.0
        else:
            with pytest.raises(InputError, match="moving start"):
                time_scaled(moved, 1.7)
