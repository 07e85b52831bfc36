"""Hands in step: pipeclamp.optimize.synchronized (Python) and pipeclamp_plan_synchronized (C)
time-scale planned moves to one end (or given offsets); the scaled moves keep every limit, and the
two agree."""

import ctypes
import shutil

import numpy as np
import pytest

from pipeclamp.design import PAPER_ORDER
from pipeclamp.errors import InputError
from pipeclamp.optimize import synchronized, time_scaled

needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
_pdbl = ctypes.POINTER(ctypes.c_double)


class SyncMove(ctypes.Structure):
    """``pipeclamp_sync_move`` of pipeclamp.h."""

    _fields_ = [("n", ctypes.c_size_t), ("t", _pdbl), ("sdot", _pdbl), ("sddot", _pdbl), ("jerk", _pdbl),
                ("force", _pdbl), ("hold", _pdbl), ("offset", ctypes.c_double), ("scale", ctypes.c_double)]


@needs_cc
@pytest.mark.parametrize("kw", [dict(jerk_max=50.0, force_max=20.0, force_min=-20.0, moment=0.1), dict()],
                         ids=["jerk-limited", "minimum time"])
def test_three_hands_end_together(design, kw):
    hands = [design.hand(n) for n in PAPER_ORDER]
    sync = synchronized(hands, [None, None, None], intervals=120, **kw)
    assert sync.status == "optimal"
    ends = [m.t[-1] for m in sync.moves]
    assert np.allclose(ends, sync.end, rtol=1e-12)
    assert min(sync.scales) == 1.0 and all(k >= 1.0 for k in sync.scales)
    for m in sync.moves:
        # every limit still met on a 10x finer grid, the path unchanged
        assert max(m.violation.values()) <= 5e-3, m.violation
    # with offsets: the positioning hand 0.2 s after the common end, the master 0.1 s before it
    off = synchronized(hands, [None, None, None], offsets=[0.0, 0.2, -0.1], intervals=120, **kw)
    assert np.allclose([m.t[-1] - off.end for m in off.moves], [0.0, 0.2, -0.1], atol=1e-12)


@needs_cc
def test_c_matches_python(design):
    """The C time scaling of the planned arrays gives the Python one (the force through the rest
    force at each node)."""
    from pipeclamp.compiled import compiled_hand
    from pipeclamp.optimize.move import coefficients

    hands = [design.hand(n) for n in ("positioning", "adjusting")]
    kw = dict(jerk_max=50.0, force_max=20.0, force_min=-20.0, moment=0.1, intervals=60)
    raw = [h.optimize("time", **kw) for h in hands]
    py = synchronized(hands, [None, None], offsets=[0.0, 0.05], **kw)
    lib = compiled_hand(hands[0]).lib
    fn = lib.pipeclamp_plan_synchronized
    fn.argtypes = [ctypes.POINTER(SyncMove), ctypes.c_size_t, _pdbl]
    fn.restype = ctypes.c_int
    keep, arr = [], (SyncMove * 2)()
    for i, (h, m) in enumerate(zip(hands, raw)):
        a = [np.array(x, dtype=float) for x in (m.t, m.sdot, m.sddot, np.append(m.jerk, 0.0), m.force)]
        hold = np.ascontiguousarray(coefficients(h, m.s, 0.1)[2], dtype=float)
        keep.append((a, hold))
        arr[i] = SyncMove(len(m.t) - 1, *(x.ctypes.data_as(_pdbl) for x in a), hold.ctypes.data_as(_pdbl),
                          [0.0, 0.05][i], 0.0)
    end = ctypes.c_double()
    assert fn(arr, 2, ctypes.byref(end)) == 0
    assert end.value == pytest.approx(py.end, rel=1e-12)
    for i, m in enumerate(py.moves):
        (t, v, a, j, f), _ = keep[i]
        assert arr[i].scale == pytest.approx(py.scales[i], rel=1e-12)
        for got, want in ((t, m.t), (v, m.sdot), (a, m.sddot), (j[:-1], m.jerk), (f, m.force)):
            assert np.allclose(got, want, rtol=1e-11, atol=1e-12)


def test_a_moving_start_is_not_slowed(design):
    h = design.hand("adjusting")
    m = h.optimize("time", jerk_max=50.0, start_speed=0.01, s_from=0.06, intervals=40)
    assert m.status == "optimal"
    with pytest.raises(InputError, match="moving start"):
        time_scaled(m, 1.5)
    with pytest.raises(InputError, match="targets: one per hand"):
        synchronized([h], [None, None])


def test_sequence_in_step_and_overlaps(capsys):
    """optimize --sequence --in-step: the three hands start at 0 s and end together (the JSON against
    the schema); the text of a sequence names how long each pair of hands moves at once."""
    import json
    from importlib import resources

    from pipeclamp.cli import main

    assert main(["optimize", "--sequence", "--in-step", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.validate(out, json.loads((resources.files("pipeclamp") / "schemas" / "optimize.schema.json").read_text()))
    assert [h["start_s"] for h in out["hands"]] == [0.0, 0.0, 0.0]
    assert all(h["duration_s"] == pytest.approx(out["cycle_time_s"], rel=1e-12) for h in out["hands"])
    assert main(["optimize", "--sequence", "--overlap", "0.1"]) == 0
    text = capsys.readouterr().out
    assert "moving together: adjusting and positioning 0.1 s, adjusting and master 0 s, positioning and master 0.1 s" in text
