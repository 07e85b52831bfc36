"""Forces that mean something: the force profile converges with the grid wherever a limit bounds
the acceleration, the result says so where none does, every phase names its binding limit, and
force[k] is the force at node k."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp.optimize.checks import UNBOUNDED_NOTE, active_limit_lines


def _peak(h, n, **kw):
    return float(np.max(np.abs(h.optimize("time", intervals=n, **kw).force)))


@pytest.mark.parametrize("kw", [dict(accel_max=0.05), dict(force_max=20.0, force_min=-20.0)])
def test_force_converges_where_a_limit_binds(hand, kw):
    for method in ("reachability", "ipopt"):
        a, b = (_peak(hand, n, method=method, **kw) for n in (100, 200))
        assert b == pytest.approx(a, rel=1e-2)
        r = hand.optimize("time", method=method, **kw)
        assert UNBOUNDED_NOTE not in r.notes


def test_grid_dependent_force_is_said(design):
    """The default limits leave the rigid model's acceleration unbounded: the peak force grows with
    the grid while the time converges, and the result says so."""
    h = design.hand("master")
    r100, r200 = (h.optimize("time", intervals=n) for n in (100, 200))
    assert r200.duration == pytest.approx(r100.duration, rel=2e-3)
    assert np.max(np.abs(r200.force)) > 1.5 * np.max(np.abs(r100.force))
    assert UNBOUNDED_NOTE in r100.notes
    assert [p["limit"] for p in r100.phases] == ["none", "speed_max", "none"]


def test_phases_name_the_binding_limits(design):
    h = design.hand("positioning")
    r = h.optimize("time", force_max=20.0, force_min=-20.0)
    assert [(p["phase"], p["limit"]) for p in r.phases] == [("accelerate", "force_max"), ("cruise", "speed_max"),
                                                             ("decelerate", "force_min")]
    assert r.phases[0]["start"] == 0.0 and r.phases[-1]["end"] == pytest.approx(r.duration)
    r = h.optimize("time", force_max=60.0, force_min=-30.0, accel_max=0.05)
    assert [p["limit"] for p in r.phases if p["phase"] != "cruise"] == ["accel_max", "accel_max"]
    lines = active_limit_lines(r)
    assert sorted(v for v, _ in lines["sddot"]) == [-0.05, 0.05]


@pytest.mark.parametrize("args", [[], ["--method", "ipopt"], ["--objective", "jerk", "--duration", "2"]])
def test_json_force_is_at_the_nodes(design, args):
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "optimize", "adjusting", "--force-max", "25",
                        "--force-min", "-25", "--moment", "0.2", "--json", *args], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    h = design.hand("adjusting")
    st = h.state(np.array(out["s"]), np.array(out["sdot"]), np.array(out["sddot"]), 0.2)
    np.testing.assert_allclose(out["force"], st.force, rtol=0, atol=1e-9 * 25)
    for k in ("t", "s", "sdot", "sddot", "force"):
        assert len(out[k]) == len(out["t"]) and k in out["time_base"]
    assert ("jerk" in out) == ("--objective" in args) == ("jerk" in out["time_base"])
    assert all({"phase", "start", "end", "limit"} <= set(ph) for ph in out["phases"])
