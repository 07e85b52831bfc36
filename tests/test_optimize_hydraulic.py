"""The minimum time under the hydraulic drive's bounds (``model="hydraulic"``), checked against the
dynamic drive: its steady speed at full opening, and its position controller following the move."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from pipeclamp.cli import main
from pipeclamp.drive.control import _move_profile, track
from pipeclamp.drive.plant import Plant
from pipeclamp.drive.run import simulate_valve
from pipeclamp.errors import InputError


def _peak(r, key):
    return float(np.max(np.abs(r.drive[key] if key in r.drive else getattr(r, key))))


@pytest.mark.parametrize("name, reverse, n", [("master", False, 200), ("adjusting", True, 100)])
@pytest.mark.slow
def test_converges_with_the_grid(design, name, reverse, n):
    """The spool's rate bounds the acceleration: the duration, the peak force and the peak pressures
    agree between N and 2N intervals (the issue: force and pressure within 1 %). On an ideal source, where
    the valve's opening (not the pump's flow) bounds the cruise."""
    from drive_designs import VALVE_ONLY

    from pipeclamp.design import parse_design

    h = parse_design(VALVE_ONLY).hand(name)
    ends = dict(s_from=h.stroke[1], s_to=h.stroke[0]) if reverse else {}
    a, b = (h.optimize("time", model="hydraulic", intervals=k, **ends) for k in (n, 2 * n))
    assert a.status == b.status == "optimal", (a.message, b.message)
    assert b.duration == pytest.approx(a.duration, rel=2e-3)
    for key in ("force", "p_bore", "p_annulus"):
        assert _peak(b, key) == pytest.approx(_peak(a, key), rel=1e-2), key
    assert max(b.violation.values()) <= 5e-3
    assert {p["limit"] for p in b.phases} >= {"spool_rate", "valve"}
    assert len(b.drive["u"]) == len(b.t) and max(np.abs(b.drive["u"])) <= 1 + 1e-6


@pytest.mark.parametrize("supply", ["ideal", "pump"])
def test_cruise_is_the_drives_steady_speed(design, supply):
    """Where the move cruises with the valve fully open (an ideal source) or at the pump's flow (the
    reference's pumps), its speed is the dynamic drive's under a constant full command (CVODES,
    compressible oil, spool dynamics, hoses, the pump's compensator) at the same stroke, to 0.5 %; both name
    the same limit."""
    from drive_designs import VALVE_ONLY

    from pipeclamp.design import parse_design

    h = (parse_design(VALVE_ONLY) if supply == "ideal" else design).hand("master")
    r = h.optimize("time", model="hydraulic", intervals=200)
    run = simulate_valve(h, 1.0)
    s_run, v_run = run.state("s"), run.state("sdot")
    mid = 0.5 * (h.stroke[0] + h.stroke[1])
    k = int(np.argmax(s_run >= mid))
    v_move = float(np.interp(mid, r.s, r.sdot))
    assert v_move == pytest.approx(float(v_run[k]), rel=5e-3)
    limit = "valve" if supply == "ideal" else "speed_max"
    assert any(p["phase"] == "cruise" and p["limit"] == limit for p in r.phases)
    named = "valve_opening" if supply == "ideal" else "pump_flow"
    assert r.speed_limited_by == run.speed_limited_by == named
    if supply == "pump":
        assert v_move == pytest.approx(h.pump_flow / h.cylinder.bore_area, rel=5e-3)


@pytest.mark.slow
def test_the_dynamic_drive_follows_the_move(design):
    """The drive's position controller (feedforward from the inverse model, feedback) on the dynamic
    plant follows the move closely and keeps the chamber pressures within tank and relief. (On an ideal
    source: on the reference's pump the move cruises at exactly the pump's flow, and no controller can
    make up a lag at the largest speed the supply gives.)"""
    from drive_designs import VALVE_ONLY

    from pipeclamp.design import parse_design

    h = parse_design(VALVE_ONLY).hand("positioning")
    r = h.optimize("time", model="hydraulic", intervals=150)
    assert r.status == "optimal", r.message
    run = track(h, _move_profile(h, "hydraulic", r.t, r.s, r.sdot, r.sddot), dt=2e-4, settle=0.05)
    err = run.reference["s"] - run.state("s")
    stroke = h.stroke[1] - h.stroke[0]
    assert np.max(np.abs(err)) < 0.03 * stroke
    assert abs(err[-1]) < 1e-3 * stroke
    v = Plant(h).values
    p = run.x[:, 5:]
    assert np.max(p) <= v["p_relief"] * 1.01 and np.min(p) >= v["p_t"] - 1e-3 * v["p_s"]


def test_a_lower_pressure_limit_never_shortens_the_move(design):
    h = design.hand("adjusting")
    v = Plant(h).values
    ends = dict(s_from=h.stroke[1], s_to=h.stroke[0], moment=40.0)
    free = h.optimize("time", model="hydraulic", **ends)
    tight = h.optimize("time", model="hydraulic", pressure_max=v["p_s"], **ends)
    assert free.status == tight.status == "optimal"
    assert tight.duration >= free.duration * (1 - 1e-6)
    assert max(np.max(tight.drive["p_bore"]), np.max(tight.drive["p_annulus"])) <= v["p_s"] * (1 + 5e-3)


def test_bad_input_and_infeasible_loads(design):
    h = design.hand("master")
    with pytest.raises(InputError, match="pressure_max"):
        h.optimize("time", model="hydraulic", pressure_max=1.0)
    with pytest.raises(InputError, match="force_max"):
        h.optimize("time", model="hydraulic", force_max=100.0)
    with pytest.raises(InputError, match="objective"):
        h.optimize("energy", model="hydraulic", duration=1.0)
    with pytest.raises(InputError, match="pressure_max"):
        h.optimize("time", pressure_max=1e7)
    r = h.optimize("time", model="hydraulic", moment=-1e5)
    assert r.status == "infeasible" and "stall force" in r.message


def _cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_cli(design):
    code, out, err = _cli("optimize", "master", "--model", "hydraulic", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["model"] == "hydraulic" and d["status"] == "optimal"
    assert all(len(d["drive"][k]) == len(d["t"]) for k in ("u", "p_bore", "p_annulus", "pressure_force"))
    assert "drive" in d["time_base"]
    code, out, err = _cli("optimize", "master", "--model", "hydraulic", "--force-max", "100")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--pressure-max" in err
    code, out, err = _cli("optimize", "master", "--pressure-max", "1e7")
    assert code == 2 and "--model hydraulic" in err
