"""The compiled jerk-limited planner (pipeclamp_<hand>_min_time_jerk): its duration against Ruckig
(an independent kinematic planner) where the force limits cannot bind, every limit on a finer grid
and IPOPT's jerk-limited minimum time where they bind, its C contract through ctypes, and the move
at any instant (pipeclamp_move_at, OptimalMove.at, optimize --sample-dt) against an independent
open-loop simulation of the model."""

import csv
import ctypes
import json
import math
import shutil

import numpy as np
import pytest

from pipeclamp.cli import main
from pipeclamp.optimize.limits import Limits
from pipeclamp.optimize.planner import E_INFEASIBLE, c_limits, jerk_planner

ruckig = pytest.importorskip("ruckig")
needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
_pdbl = ctypes.POINTER(ctypes.c_double)
#: force limits far beyond what any move here needs: the constant-limit profile
FREE = dict(force_max=1e9, force_min=-1e9)


def ruckig_move(s0, s1, v0, a0, vf, J, A, V, Vb):
    """Ruckig's time-optimal move of one degree of freedom from (s0, v0, a0) to (s1, vf, 0), speeds
    within [-Vb, V]: (duration, lowest s, highest s, its miss of s1); the extremes sampled."""
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [s0], [v0], [a0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [s1], [vf], [0.0]
    inp.max_velocity, inp.min_velocity, inp.max_acceleration, inp.max_jerk = [V], [-Vb], [A], [J]
    traj = ruckig.Trajectory(1)
    assert ruckig.Ruckig(1).calculate(inp, traj) == ruckig.Result.Working
    pos = [traj.at_time(t)[0][0] for t in np.linspace(0.0, traj.duration, 400)]
    return traj.duration, min(pos), max(pos), abs(traj.at_time(traj.duration)[0][0] - s1)


def ruckig_duration(D, w0, a0, wf, J, A, V):
    """Ruckig's time-optimal duration of one degree of freedom from (0, w0, a0) to (D, wf, 0)."""
    return ruckig_move(0.0, D, w0, a0, wf, J, A, V, V)[0]


def random_start(rng, Vb, V, A, J):
    """A start speed and acceleration (along +s) from which the speed can keep within [-Vb, V]."""
    while True:
        w0, a0 = rng.choice([0.0, rng.uniform(-Vb, V)]), rng.choice([0.0, rng.uniform(-A, A)])
        if -Vb <= w0 + a0 * abs(a0) / (2 * J) <= V:
            return w0, a0


@needs_cc
@pytest.mark.parametrize("seed", [23, 24])
def test_constant_limits_match_ruckig(hand, seed):
    """Random limit sets (the speed limits each way apart) and starting states, both directions,
    moving toward or away from the end, turning back where the move must: the same duration as
    Ruckig within 1e-9 relative wherever Ruckig's move stays within the stroke (refused,
    PIPECLAMP_E_INFEASIBLE, where it leaves it); every node on the closed-form profile."""
    plan, why = jerk_planner(hand)
    assert plan is not None, why
    rng = np.random.default_rng(seed)
    lo, hi = hand.stroke
    compared = turned = 0
    for _ in range(120):
        V, A, J = 10 ** rng.uniform(-2.5, -0.5), 10 ** rng.uniform(-2, 0.5), 10 ** rng.uniform(-1, 2)
        Vb = V * rng.uniform(0.5, 2.0)  # speed_min = -Vb
        s0, s1 = rng.uniform(lo, hi, 2)
        sigma = 1.0 if s1 > s0 else -1.0
        v0, a0 = random_start(rng, Vb, V, A, J)
        wf = rng.choice([0.0, rng.uniform(0, V if sigma > 0 else Vb)])
        lim = Limits(speed_max=V, speed_min=-Vb, accel_max=A, **FREE)
        rc, T, t, s, sdot, sddot, jerk, force = plan(s0, s1, lim, 200, J, 0.0, v0, a0, wf, force=False)
        Tr, smin, smax, miss = ruckig_move(s0, s1, v0, a0, sigma * wf, J, A, V, Vb)
        if miss > 1e-12 * (smax - smin):
            continue  # Ruckig's own move misses the end (its rounding on moves of a few nm)
        if smin < lo - 1e-9 or smax > hi + 1e-9:
            assert rc == E_INFEASIBLE
            continue
        if smin < lo + 1e-9 or smax > hi - 1e-9:
            continue  # at a stroke end to the sampling of Ruckig's move
        assert rc == 0, (s0, s1, v0, a0, wf, J, A, V, Vb)
        assert T == pytest.approx(Tr, rel=1e-9, abs=0)
        assert force is None and t[0] == 0 and t[-1] == T and s[0] == s0 and s[-1] == s1
        assert np.all(np.abs(jerk) <= J * (1 + 1e-12)) and np.all(np.abs(sddot) <= A * (1 + 1e-9))
        assert np.all(sdot <= V * (1 + 1e-9)) and np.all(sdot >= -Vb * (1 + 1e-9))
        assert np.all(s >= lo) and np.all(s <= hi)
        # consecutive nodes lie on one constant-jerk piece
        h = np.diff(t)
        s_next = s[:-1] + h * (sdot[:-1] + h * (sddot[:-1] / 2 + h * jerk[:-1] / 6))
        v_next = sdot[:-1] + h * (sddot[:-1] + h * jerk[:-1] / 2)
        assert np.max(np.abs(s_next - s[1:])) <= 1e-9 * (hi - lo)
        assert np.max(np.abs(v_next - sdot[1:])) <= 1e-9 * max(V, Vb)
        compared += 1
        turned += bool(np.any(sigma * sdot < -1e-9 * V))
    assert compared >= 60 and turned >= 10


@needs_cc
def test_easing_family_that_dips_below_the_distance(design):
    """A start moving away from the end while accelerating toward it, with little room: the distance
    of the profiles that ease its acceleration dips below the move's and comes back, so the move is
    the first of them that covers it (jerk -J, +J, -J: Ruckig's duration), not a later, slower one."""
    plan, _ = jerk_planner(design.hand("adjusting"))
    s0, s1, wf = 0.07788522285574849, 0.10788358002763423, 0.07240684117668512
    v0, a0 = -0.06699006379525625, 0.14803735642323324
    J, A, V, Vb = 0.1443022687319204, 0.28147688612888744, 0.09296990977433449, 0.11308343550871651
    lim = Limits(speed_max=V, speed_min=-Vb, accel_max=A, **FREE)
    rc, T, t, s, sdot, sddot, jerk, _ = plan(s0, s1, lim, 200, J, 0.0, v0, a0, wf, force=False)
    Tr, smin, smax, _ = ruckig_move(s0, s1, v0, a0, wf, J, A, V, Vb)
    assert rc == 0 and T == pytest.approx(Tr, rel=1e-9) and s.min() == pytest.approx(smin, abs=1e-6)
    signs = np.sign(jerk[:-1][np.abs(jerk[:-1]) > 0])
    assert list(signs[np.r_[True, np.diff(signs) != 0]]) == [-1.0, 1.0, -1.0]


@needs_cc
def test_contract(design):
    """Bad arguments give their codes and leave every output untouched; a start too fast to stop
    within the stroke (toward or away from s1), or beyond a speed limit, is infeasible; no jerk limit
    is the minimum-time planner with jerk 0."""
    h = design.hand("adjusting")
    plan, _ = jerk_planner(h)
    fn, n = plan._fn, 50
    lo, hi = h.stroke
    base = Limits(force_max=1e9, force_min=-1e9, speed_max=0.06, speed_min=-0.1, accel_max=1.0)

    def call(s0, s1, lim, nn=n, null=()):
        arrs = [np.full(n + 1, 7.0) for _ in range(6)]
        dur = ctypes.c_double(7.0)
        ptr = [None if i in null else a.ctypes.data_as(_pdbl) for i, a in enumerate(arrs)]
        rc = fn(s0, s1, ctypes.byref(lim), nn, ctypes.byref(dur), *ptr)
        return rc, dur.value, arrs

    for args, code in [((lo, hi, c_limits(base, jerk_max=-1.0)), -8),
                       ((lo, hi, c_limits(base, jerk_max=math.nan)), -8),
                       ((lo, hi, c_limits(base, jerk_max=10.0, start_accel=math.inf)), -8),
                       ((math.nan, hi, c_limits(base, jerk_max=10.0)), -1),
                       ((lo, hi + 1.0, c_limits(base, jerk_max=10.0)), -2),
                       ((lo, hi, c_limits(base, jerk_max=10.0), 3), -4),
                       ((lo, hi, c_limits(base, jerk_max=10.0), 0), -4),
                       ((hi - 1e-4, hi, c_limits(base, jerk_max=10.0, start_speed=0.06)), E_INFEASIBLE),
                       ((lo + 1e-4, hi, c_limits(base, jerk_max=10.0, start_speed=-0.1)), E_INFEASIBLE),
                       ((lo, hi, c_limits(base, jerk_max=10.0, start_speed=-0.11)), E_INFEASIBLE),
                       ((lo, hi, c_limits(base, jerk_max=10.0, start_accel=2.0)), E_INFEASIBLE),
                       ((hi, lo, c_limits(base, jerk_max=10.0, start_speed=0.01)), E_INFEASIBLE)]:
        rc, dur, arrs = call(*args)
        assert rc == code, args
        assert dur == 7.0 and all(np.all(a == 7.0) for a in arrs)
    rc, _, arrs = call(lo, hi, c_limits(base, jerk_max=10.0), null=(4,))
    assert rc == -4 and all(np.all(a == 7.0) for a in arrs)
    # no jerk limit: the minimum-time planner's move, jerk 0
    rc, dur, arrs = call(lo, hi, c_limits(base))
    r = h.optimize("time", intervals=n, **{k: getattr(base, k) for k in ("force_max", "force_min", "speed_max",
                                                                           "speed_min", "accel_max")})
    assert rc == 0 and dur == r.duration and np.all(arrs[4] == 0.0)


@needs_cc
def test_force_limits_met_and_near_ipopt_with_random_starts(design):
    """Random force limits, moments and moving starts: every limit met on a 10x finer grid (0.5 % on
    the force, 1e-9 on jerk, acceleration and speed); from rest, no faster than IPOPT's
    jerk-limited minimum time (an optimum of the same problem) and near it."""
    rng = np.random.default_rng(7)
    for name in ("positioning", "adjusting"):
        h = design.hand(name)
        for _ in range(6):
            f = 10 ** rng.uniform(1.0, 2.0)
            kw = dict(force_max=f, force_min=-f * rng.uniform(0.5, 1.5), moment=rng.uniform(-0.2, 0.2),
                      jerk_max=10 ** rng.uniform(1, 3), intervals=200)
            r = h.optimize("time", **kw)
            assert r.method == "reachability" and r.status == "optimal", r.message
            assert r.violation["force_max"] <= 5e-3 and r.violation["force_min"] <= 5e-3, r.violation
            assert all(v <= 1e-9 for k, v in r.violation.items() if not k.startswith("force")), r.violation
            # re-planned from a state on that move
            k = int(rng.integers(20, 120))
            m = h.optimize("time", s_from=float(r.s[k]), start_speed=float(r.sdot[k]), start_accel=float(r.sddot[k]),
                           **kw)
            assert m.status == "optimal" and m.violation["force_max"] <= 5e-3 and m.violation["force_min"] <= 5e-3
            # no slower than the rest of the move it started on (that one is a move from there), to the
            # rounding of the fixed-point iteration
            assert m.duration <= (r.duration - r.t[k]) * (1 + 1e-4)


@needs_cc
@pytest.mark.slow
@pytest.mark.parametrize("name", ["positioning", "adjusting", "master"])
def test_against_ipopt(design, name):
    """IPOPT's jerk-limited minimum time (the cross-check) on random force limits: the planner's
    move is never faster than IPOPT's optimum beyond its grid's rounding, and within 0.5 % of it."""
    h = design.hand(name)
    rng = np.random.default_rng(11)
    for _ in range(3):
        f = 10 ** rng.uniform(1.0, 2.0)
        kw = dict(force_max=f, force_min=-f * rng.uniform(0.5, 1.5), moment=rng.uniform(-0.2, 0.2),
                  jerk_max=10 ** rng.uniform(1, 3), intervals=200)
        r = h.optimize("time", **kw)
        ip = h.optimize("time", method="ipopt", **kw)
        assert r.status == ip.status == "optimal"
        assert ip.duration * (1 - 2e-4) <= r.duration <= ip.duration * 1.005


def random_state(rng, hand, kw, V, Vb):
    """A random start (s, sdot, sddot) within the limits: the speed either way within [-Vb, V] (toward
    the end or away from it), the acceleration within the force limits (90 % of them) at that state."""
    from pipeclamp.optimize.move import coefficients

    lo, hi = hand.stroke
    while True:
        s = float(rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)))
        v = float(rng.choice([0.0, rng.uniform(-0.5 * Vb, 0.5 * V)]))
        m, c, d = (float(np.ravel(x)[0]) for x in coefficients(hand, np.array([s]), kw["moment"]))
        a_hi, a_lo = (0.9 * kw["force_max"] - c * v * v - d) / m, (0.9 * kw["force_min"] - c * v * v - d) / m
        if a_lo < 0 < a_hi:
            a = float(rng.choice([0.0, rng.uniform(a_lo, a_hi)]))
            if -Vb < v + a * abs(a) / (2 * kw["jerk_max"]) < V:
                return s, v, a


@needs_cc
def test_force_limits_met_from_random_states_both_ways(design):
    """Force limits that bind, random starting states moving toward the end or away from it, both
    directions: every limit met on a 10x finer grid (0.5 % on the force, 1e-9 on jerk, acceleration
    and speed), the move within the stroke, at s1 at rest at its end."""
    rng = np.random.default_rng(31)
    h = design.hand("adjusting")
    lo, hi = h.stroke
    turned = 0
    for _ in range(8):
        f = 10 ** rng.uniform(1.2, 2.0)
        kw = dict(force_max=f, force_min=-f * rng.uniform(0.5, 1.5), moment=rng.uniform(-0.2, 0.2),
                  jerk_max=10 ** rng.uniform(1, 3), intervals=200)
        base = h.optimize("time", **kw)
        V, Vb = base.limits.speed_max, -base.limits.speed_min
        s, v, a = random_state(rng, h, kw, V, Vb)
        s_to = float(rng.uniform(lo, hi))
        r = h.optimize("time", s_from=s, s_to=s_to, start_speed=v, start_accel=a, **kw)
        assert r.method == "reachability" and r.status == "optimal", (r.message, s, s_to, v, a, kw)
        assert r.violation["force_max"] <= 5e-3 and r.violation["force_min"] <= 5e-3, r.violation
        assert all(x <= 1e-9 for k, x in r.violation.items() if not k.startswith("force")), r.violation
        assert r.s[0] == s and r.sdot[0] == v and r.sddot[0] == a and r.s[-1] == s_to and r.sdot[-1] == 0.0
        assert np.all(r.s >= lo) and np.all(r.s <= hi)
        turned += bool(np.any(np.sign(s_to - s) * r.sdot < 0))
    assert turned >= 2
    # a start whose acceleration, at the jerk limit, first reaches zero beyond a speed limit: refused, saying so
    V = h.optimize("time", jerk_max=40.0).limits.speed_max
    bad = h.optimize("time", s_from=0.08, s_to=0.09, start_speed=0.9 * V, start_accel=2.0, jerk_max=40.0)
    assert bad.status == "infeasible" and "speed limits" in bad.message


@needs_cc
@pytest.mark.slow
@pytest.mark.parametrize("name, seed", [("positioning", 41), ("adjusting", 42), ("master", 43)])
def test_random_states_against_ipopt(design, name, seed):
    """IPOPT's jerk-limited minimum time (n = 200) from the same random starting state (s, sdot,
    sddot within the limits; toward the end or away from it, both directions) under random force
    limits: the planner's duration within 0.5 % of IPOPT's converged minimum (and not below it beyond
    the grid's rounding), every limit met on a 10x finer grid."""
    h = design.hand(name)
    rng = np.random.default_rng(seed)
    lo, hi = h.stroke
    for i in range(4):
        f = 10 ** rng.uniform(1.2, 2.0)
        kw = dict(force_max=f, force_min=-f * rng.uniform(0.5, 1.5), moment=rng.uniform(-0.2, 0.2),
                  jerk_max=10 ** rng.uniform(1, 3), intervals=200)
        base = h.optimize("time", **kw)
        s, v, a = random_state(rng, h, kw, base.limits.speed_max, -base.limits.speed_min)
        s_to = float(rng.uniform(lo, hi))
        if i == 3 and v != 0.0:
            s_to = float(rng.uniform(lo, s) if v > 0 else rng.uniform(s, hi))  # moving away from the end
        start = dict(s_from=s, s_to=s_to, start_speed=v, start_accel=a)
        r = h.optimize("time", **start, **kw)
        ip = h.optimize("time", method="ipopt", **start, **kw)
        assert r.status == ip.status == "optimal", (r.message, ip.message)
        assert ip.sdot[0] == pytest.approx(v, abs=1e-12) and ip.sddot[0] == pytest.approx(a, abs=1e-12)
        assert ip.duration * (1 - 2e-4) <= r.duration <= ip.duration * 1.005, (r.duration, ip.duration, start, kw)
        assert r.violation["force_max"] <= 5e-3 and r.violation["force_min"] <= 5e-3, r.violation
        assert all(x <= 1e-9 for k, x in r.violation.items() if not k.startswith("force")), r.violation


def _move_at(lib, m, times):
    fn = lib.pipeclamp_move_at
    fn.argtypes = [_pdbl] * 5 + [ctypes.c_size_t, ctypes.c_double, _pdbl]
    fn.restype = ctypes.c_int
    arrs = [np.ascontiguousarray(x, dtype=float) for x in (m.t, m.s, m.sdot, m.sddot)]
    jerk = None if m.jerk is None else np.ascontiguousarray(np.append(m.jerk, 0.0))
    out = np.zeros(4)
    rows = []
    for tt in times:
        rc = fn(*(a.ctypes.data_as(_pdbl) for a in arrs), None if jerk is None else jerk.ctypes.data_as(_pdbl),
                len(m.t) - 1, tt, out.ctypes.data_as(_pdbl))
        assert rc == 0
        rows.append(out.copy())
    return np.array(rows).T


@needs_cc
def test_move_at_c_and_python(design):
    """pipeclamp_move_at and OptimalMove.at give the same state at any instant, for a jerk-limited
    move and a constant-acceleration one; at the nodes, the nodes; beyond the ends, the end states."""
    from pipeclamp.compiled import compiled_hand

    h = design.hand("adjusting")
    lib = compiled_hand(h).lib
    rng = np.random.default_rng(3)
    for kw in (dict(jerk_max=100.0, force_max=20.0, force_min=-20.0), dict(force_max=20.0, force_min=-20.0)):
        m = h.optimize("time", intervals=80, **kw)
        times = np.concatenate([rng.uniform(-0.1, m.duration + 0.1, 50), m.t[:-1]])
        got = m.at(times)
        c = _move_at(lib, m, times)
        for i, k in enumerate(("s", "sdot", "sddot", "jerk")):
            assert np.allclose(getattr(got, k), c[i], rtol=1e-12, atol=1e-15), k
        nodes = m.at(m.t[:-1])
        assert np.allclose(nodes.s, m.s[:-1], rtol=0, atol=1e-15) and np.allclose(nodes.sdot, m.sdot[:-1], atol=1e-15)
        late = m.at([m.duration + 1.0])
        assert late.s[0] == m.s[-1] and late.sdot[0] == m.sdot[-1] == 0.0
        # the force at the nodes: the model's, as the planner's own
        assert np.allclose(m.at(m.t[1:-1]).force[1:], m.force[2:-1], rtol=1e-6, atol=1e-9) or m.jerk is None


def _coefficients(hand, moment, points=4001):
    """m_eq, c, d of the equivalent model on a dense grid of s (interpolated by the simulation)."""
    s = np.linspace(*hand.stroke, points)
    st = hand.state(s)
    g, g1 = st.dphi1_ds, st.d2phi1_ds2
    return s, hand.claws * hand.J1 * g * g + hand.m_rod, hand.claws * hand.J1 * g * g1, hand.claws * moment * g


@needs_cc
@pytest.mark.slow
def test_sampled_move_drives_an_independent_simulation(tmp_path, capsys):
    """optimize --sample-dt 0.0005 --csv: its force, interpolated linearly between the samples and
    fed open-loop to the equivalent model integrated by scipy (solve_ivp, the model's coefficients
    on a grid of their own), follows the move's s within 2e-5 m; the JSON's samples are the CSV's."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    import pipeclamp

    out = tmp_path / "move.csv"
    argv = ["optimize", "adjusting", "--jerk-max", "100", "--force-max", "20", "--force-min", "-20",
            "--intervals", "200", "--sample-dt", "0.0005"]
    assert main([*argv, "--csv", str(out)]) == 0
    capsys.readouterr()
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t (s)", "s (m)", "sdot (m/s)", "sddot (m/s^2)", "jerk (m/s^3)", "force (N)"]
    t, s, v, a, j, F = np.array(rows[1:], dtype=float).T
    assert np.allclose(np.diff(t)[:-1], 0.0005, rtol=1e-9)
    assert main([*argv, "--json"]) == 0
    js = json.loads(capsys.readouterr().out)["samples"]
    assert js["dt_s"] == 0.0005 and js["s"] == s.tolist() and js["force"] == F.tolist()
    h = pipeclamp.load_design().hand("adjusting")
    sg, mg, cg, dg = _coefficients(h, 0.0)
    m_, c_, d_ = (CubicSpline(sg, x) for x in (mg, cg, dg))

    def rhs(tt, y):
        x = min(max(y[0], sg[0]), sg[-1])
        return [y[1], (np.interp(tt, t, F) - c_(x) * y[1] ** 2 - d_(x)) / m_(x)]

    sol = solve_ivp(rhs, (0.0, t[-1]), [s[0], v[0]], t_eval=t, rtol=1e-10, atol=1e-13, max_step=5e-4)
    assert sol.success
    assert np.max(np.abs(sol.y[0] - s)) <= 2e-5


def test_sampled_json_matches_the_schema(capsys):
    """optimize --sample-dt --json (the jerk-limited planner's move) against optimize's schema."""
    jsonschema = pytest.importorskip("jsonschema")
    from importlib import resources

    schema = json.loads((resources.files("pipeclamp") / "schemas" / "optimize.schema.json").read_text())
    assert main(["optimize", "adjusting", "--jerk-max", "100", "--sample-dt", "0.01", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    jsonschema.validate(out, schema)
    sm = out["samples"]
    assert out["method"] == "reachability" and len(out["jerk"]) == len(out["t"]) - 1
    assert sm["t"][-1] == out["duration_s"] and len(sm["t"]) == math.floor(out["duration_s"] / 0.01) + 2


@needs_cc
@pytest.mark.slow
def test_parametric_jerk_planner_for_another_geometry():
    """A changed design runs its loop type's parametric jerk-limited planner (the model evaluated
    always: no bounds fixed at derive time): the same move as the hand's own planner would give for
    constant limits (Ruckig's duration), within the force limits and near IPOPT where they bind."""
    from conftest import replace_in_reference
    from pipeclamp.compiled import compiled_hand
    from pipeclamp.design import parse_design

    h = parse_design(replace_in_reference("m_rod = 5.0", "m_rod = 7.5")).hand("master")
    assert compiled_hand(h).parametric
    lo, hi = h.stroke
    r = h.optimize("time", jerk_max=2.0, accel_max=0.05, intervals=100)
    Tr = ruckig_duration(hi - lo, 0.0, 0.0, 0.0, 2.0, 0.05, r.limits.speed_max)
    assert r.method == "reachability" and r.duration == pytest.approx(Tr, rel=1e-9)
    kw = dict(jerk_max=100.0, force_max=25.0, force_min=-25.0, intervals=100)
    m = h.optimize("time", **kw)
    assert m.status == "optimal" and m.violation["force_max"] <= 5e-3 and m.violation["force_min"] <= 5e-3
    assert m.duration >= h.optimize("time", method="ipopt", **kw).duration * (1 - 2e-4)
    # a start moving away from the end turns back (Ruckig's duration); one that cannot stop within the
    # stroke is infeasible (the loop type's planner has no stroke of its own: pipeclamp checks it)
    mid = 0.5 * (lo + hi)
    r = h.optimize("time", s_from=mid, s_to=hi, start_speed=-0.01, jerk_max=2.0, accel_max=0.05, intervals=100)
    Tr, smin, _, _ = ruckig_move(mid, hi, -0.01, 0.0, 0.0, 2.0, 0.05, r.limits.speed_max, -r.limits.speed_min)
    assert r.status == "optimal" and r.duration == pytest.approx(Tr, rel=1e-9)
    assert r.s.min() == pytest.approx(smin, abs=1e-6)
    far = h.optimize("time", s_from=lo + 1e-5, s_to=hi, start_speed=-0.5 * r.limits.speed_max, jerk_max=2.0,
                     accel_max=0.05, intervals=100)
    assert far.status == "infeasible" and "stroke" in far.message
