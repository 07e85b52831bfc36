"""The compiled minimum-time planner: its C contract, its accuracy against converged and independent
minimum times, the limits on a finer grid, and its agreement with IPOPT through Python."""

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import pipeclamp
from pipeclamp.compiled import STRICT_FLAGS, build_folder, reset_backends
from pipeclamp.design import parse_design
from pipeclamp.optimize import minimum_time, phase_plane_minimum_time
from pipeclamp.optimize.limits import default_limits, limits_with
from pipeclamp.optimize.planner import CODES, planner

from conftest import ROOT, replace_in_reference

CC = os.environ.get("CC", "cc")
needs_cc = pytest.mark.skipif(shutil.which(CC) is None, reason="no C compiler")
GENERATED_C = ROOT / "generated" / "c"

CASES = [
    dict(),  # the hydraulic defaults: the speed limit binds
    dict(force_max=20.0, force_min=-20.0),  # the force limits bind
    dict(force_max=60.0, force_min=-30.0, accel_max=0.05),  # the acceleration limit binds
]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("c")
    for f in GENERATED_C.iterdir():
        shutil.copy(f, folder / f.name)
    build_folder(folder, force=True)
    return folder


@needs_cc
@pytest.mark.slow
def test_c_contract(built):
    exe = built / "test_planner"
    p = subprocess.run([CC, *STRICT_FLAGS, "-I", str(built), "-o", str(exe), str(ROOT / "tests" / "c" / "test_planner.c"),
                        str(built / "libpipeclamp.a"), "-lm"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout
    assert run.stdout.strip().endswith(" 0 failed")


@needs_cc
@pytest.mark.slow
def test_planner_compiles_pedantic(built, tmp_path):
    p = subprocess.run([CC, *STRICT_FLAGS, "-pedantic", "-c", str(built / "pipeclamp_planner.c"), "-o",
                        str(tmp_path / "x.o")], capture_output=True, text=True)
    assert p.returncode == 0 and p.stderr == "", p.stderr


@needs_cc
@pytest.mark.slow
def test_example_replans(built):
    p = subprocess.run([str(built / "example")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "planned " in p.stdout and "re-planned, " in p.stdout and "arrived at s = " in p.stdout


def test_header_documents_the_planner():
    h = (GENERATED_C / "pipeclamp.h").read_text()
    for text in ("int pipeclamp_master_min_time(double s0, double s1, const pipeclamp_limits *limits, size_t n, double *duration,",
                 "int pipeclamp_eq1_min_time_parametric(", "#define PIPECLAMP_E_INFEASIBLE (-7)",
                 "double start_speed;", "double end_speed;", "force_min < 0", "sddot     out, n + 1, or NULL"):
        assert text in h, text


def test_the_status_names_are_the_headers_ones():
    h = "".join(p.read_text() for p in sorted(GENERATED_C.glob("*.h")))
    macros = {int(v): k for k, v in re.findall(r"^#define (PIPECLAMP_E_\w+) \((-\d+)\)", h, re.M)}
    assert {k: v for k, v in CODES.items() if k} == macros


@needs_cc
@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("direction", ["extend", "retract"])
def test_accuracy_against_the_converged_minimum_time(hand, case, direction):
    """n = 200 within 0.2 %, n = 2,000 within 0.05 % of the converged minimum time (n = 100,000,
    which an independent phase-plane integration confirms below); every limit met on a 10x finer grid."""
    a, b = hand.stroke if direction == "extend" else (hand.stroke[1], hand.stroke[0])
    plan, _ = planner(hand)
    lim = limits_with(default_limits(hand, hand.hydraulics), **CASES[case])
    for moment in (0.0, 0.5):
        rc, conv, *_ = plan(a, b, lim, 100_000, moment)
        assert rc == 0
        for n, tol in ((200, 2e-3), (2000, 5e-4)):
            r = minimum_time(hand, a, b, moment=moment, intervals=n, **CASES[case])
            assert r.status == "optimal" and r.method == "reachability"
            assert 0 <= r.duration / conv - 1 <= tol
            assert max(r.violation.values()) <= 1e-9, r.violation


@needs_cc
@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.slow
def test_converged_minimum_time_is_the_phase_plane_one(design, case):
    h = design.hand("positioning")
    lim = limits_with(default_limits(h, h.hydraulics), **CASES[case])
    plan, _ = planner(h)
    rc, conv, *_ = plan(h.stroke[0], h.stroke[1], lim, 100_000, 0.4)
    pp, _, _ = phase_plane_minimum_time(h, limits=lim, moment=0.4, points=20001)
    assert rc == 0 and abs(pp / conv - 1) <= 2e-4  # the uniform-grid reference's own error


@needs_cc
def test_agrees_with_ipopt(design):
    for name in ("master", "positioning", "adjusting"):
        h = design.hand(name)
        lim = dict(force_max=20.0, force_min=-20.0)
        c = minimum_time(h, moment=0.3, method="reachability", **lim)
        i = minimum_time(h, moment=0.3, method="ipopt", **lim)
        assert c.status == i.status == "optimal"
        assert c.duration == pytest.approx(i.duration, rel=2e-5)
        np.testing.assert_allclose(c.sdot, i.sdot, atol=2e-4 * np.max(np.abs(i.sdot)))
        np.testing.assert_allclose(c.s, i.s, rtol=0, atol=1e-12)
        # force[k]: the model's force at node k with sddot[k]
        st = h.state(c.s, c.sdot, c.sddot, 0.3)
        np.testing.assert_allclose(c.force, st.force, rtol=0, atol=1e-9 * 20)


@needs_cc
def test_infeasible_through_python(design):
    h = design.hand("positioning")
    r = minimum_time(h, force_max=20.0, force_min=-20.0, moment=1.0)
    assert r.status == "infeasible" and r.method == "reachability"
    assert "cannot stop the rod against the moment" in r.message


@needs_cc
def test_replanning_from_a_moving_start(design):
    """Bellman: from any node of an optimal move, the rest of it is the optimal move from there."""
    h = design.hand("master")
    plan, _ = planner(h)
    lim = limits_with(default_limits(h, h.hydraulics), force_max=20.0, force_min=-20.0)
    rc, T, t, s, v, a, f = plan(h.stroke[0], h.stroke[1], lim, 400)
    assert rc == 0
    for k in (3, 60, 200, 390):
        rc, T2, t2, s2, v2, a2, f2 = plan(float(s[k]), h.stroke[1], lim, 400, 0.0, float(v[k]))
        assert rc == 0 and v2[0] == v[k] and v2[-1] == 0
        assert T2 == pytest.approx(T - t[k], rel=1e-3, abs=1e-6)
    # too fast to stop before the end: refused, nothing written
    rc, T2, *_ = plan(h.stroke[1] - 1e-5, h.stroke[1], lim, 400, 0.0, 0.013)
    assert CODES[rc] == "PIPECLAMP_E_INFEASIBLE"


@needs_cc
def test_parametric_planner_for_another_geometry():
    """A changed design runs its loop type's parametric planner; IPOPT agrees."""
    h = parse_design(replace_in_reference("m_rod = 5.0", "m_rod = 7.5")).hand("master")
    from pipeclamp.compiled import compiled_hand

    assert compiled_hand(h).parametric
    c = minimum_time(h, force_max=25.0, force_min=-25.0)
    i = minimum_time(h, force_max=25.0, force_min=-25.0, method="ipopt")
    assert c.method == "reachability" and c.status == "optimal"
    assert c.duration == pytest.approx(i.duration, rel=2e-5)


@needs_cc
def test_custom_loop_type_planner():
    from pipeclamp.optimize import Limits

    h = pipeclamp.load_design(ROOT / "examples" / "swing_cylinder.toml").hand("swing")
    lim = Limits(300.0, -300.0, 0.05, -0.05)
    c = minimum_time(h, limits=lim)
    i = minimum_time(h, limits=lim, method="ipopt")
    assert c.method == "reachability" and c.status == "optimal"
    assert c.duration == pytest.approx(i.duration, rel=2e-5)


def test_falls_back_to_ipopt_without_the_compiled_library(design, monkeypatch):
    monkeypatch.setenv("PIPECLAMP_BACKEND", "casadi")
    reset_backends()
    try:
        h = design.hand("adjusting")
        r = minimum_time(h, force_max=20.0, force_min=-20.0)
        assert r.status == "optimal" and r.method == "ipopt"
        assert any("solved by IPOPT instead of the compiled planner" in n for n in r.notes)
    finally:
        monkeypatch.delenv("PIPECLAMP_BACKEND")
        reset_backends()


def test_method_choice(design):
    h = design.hand("master")
    from pipeclamp.errors import InputError

    with pytest.raises(InputError, match="method: must be one of auto, reachability, ipopt"):
        h.optimize("time", method="simplex")
    with pytest.raises(InputError, match="reachability takes a constant moment"):
        h.optimize("time", method="reachability", moment=(np.array([0.0, 2.0]), np.array([0.0, 1.0])))
    with pytest.raises(InputError, match="reachability is the minimum-time move"):
        h.optimize("jerk", duration=5.0, method="reachability")
    assert h.optimize("time", method="ipopt").method == "ipopt"
