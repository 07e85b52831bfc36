"""Through contact: the energy balance of a forward run, its settling on the static clamp, moves that
end at contact."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from independent_geometry import _arm_angles, face_distances
from pipeclamp import profiles as P
from pipeclamp.forward import forward
from pipeclamp.simulate import simulate, simulate_forward

RUNS = {"adjusting": (600.0, "5in"), "master": (3000.0, "3-1/2in")}


@pytest.fixture(scope="module")
def runs(design):
    return {name: forward(design.hand(name), f, 0.25, dt=1e-3, pipe=size) for name, (f, size) in RUNS.items()}


@pytest.mark.parametrize("name", sorted(RUNS))
def test_energy_balance_through_contact(design, runs, name):
    """Cylinder work F*(s - s0) = kinetic energy + contact deformation energy + the contact's loss at
    every instant; the work and the deformation energy computed here, the latter from the independent
    geometry of the claw and the design's contact stiffness."""
    h = design.hand(name)
    F, _ = RUNS[name]
    r = runs[name]
    c = r.contact
    assert c["t_contact"] is not None and r.end == "duration"
    work = F * (r.s - h.stroke[0])
    g = h.state(np.clip(r.s, *h.stroke)).dphi1_ds
    kinetic = 0.5 * (h.claws * h.J1 * g**2 + h.m_rod) * r.sdot**2
    O, theta = _arm_angles(h, r.s)
    radius = c["pipe"].radius
    k = h.contact_settings.stiffness
    overlap = np.array([[max(0.0, radius - d) for d in face_distances(h.claw, O, t, np.array(h.pipe_center))]
                        for t in theta])
    deformation = h.claws * 0.5 * k * np.sum(overlap**2, axis=1)
    np.testing.assert_allclose(c["contact_energy"], deformation, atol=1e-9 * np.max(work))
    residual = work - kinetic - deformation - c["contact_loss"]
    assert np.max(np.abs(residual)) <= 1e-6 * np.max(work)
    assert np.all(np.diff(c["contact_loss"]) >= -1e-9 * np.max(work))  # the loss only grows
    np.testing.assert_allclose(c["cylinder_work"], work, rtol=1e-7, atol=1e-9 * np.max(work))


@pytest.mark.parametrize("name", sorted(RUNS))
def test_settles_on_the_static_clamp(design, runs, name):
    h = design.hand(name)
    F, size = RUNS[name]
    c = runs[name].contact
    static = h.clamp(size, force=F)
    assert c["clamp_force"][-1] == pytest.approx(static.clamp_force, rel=1e-4)
    # the pipe's moment on each arm resists the closing (Eq. 9's M < 0 here) and matches the static one
    assert c["contact_moment"][-1] == pytest.approx(static.arm_moment, rel=1e-4)
    assert c["contact_moment"][-1] < 0


@pytest.mark.parametrize("name", sorted(RUNS))
def test_contact_instant(design, runs, name):
    """Before contact only the cylinder works: F*(s_c - s0) = m_eq(s_c) * v_c^2 / 2 at the contact."""
    h = design.hand(name)
    F, size = RUNS[name]
    c = runs[name].contact
    sc = h.contact(size).s_contact
    g = float(h.state(sc).dphi1_ds)
    v = math.sqrt(2 * F * (sc - h.stroke[0]) / (h.claws * h.J1 * g**2 + h.m_rod))
    assert c["s_contact"] == sc and c["sdot_contact"] == pytest.approx(v, rel=1e-7)


def test_simulation_columns_and_the_model_force(design):
    h = design.hand("adjusting")
    run = simulate_forward(h, 600.0, 0.1, dt=2e-3, pipe="5in")
    cols = run.columns()
    assert {"clamp_force", "contact_moment", "moment"} <= set(cols)
    # the equivalent model with the pipe's moment gives back the cylinder force everywhere
    np.testing.assert_allclose(cols["force"], 600.0, rtol=1e-8)
    sm = run.summary()["contact"]
    assert sm["static_clamp_force_N"] == pytest.approx(h.clamp("5in", force=600.0).clamp_force)
    assert abs(sm["energy_balance_error_J"]) <= 1e-6 * sm["cylinder_work_J"]


def test_a_profile_ends_at_contact(design):
    h = design.hand("master")
    sc = h.contact("5in").s_contact
    run = simulate(h, P.table1(h), pipe="5in")
    ve = h.table1.extend_speed
    c = run.contact
    assert c["t_contact_s"] == pytest.approx((sc - h.stroke[0]) / ve, rel=1e-12)
    assert c["arm_speed_at_contact_rad_s"] == pytest.approx(abs(float(h.state(sc).dphi1_ds)) * ve, rel=1e-12)
    assert run.t[-1] == c["t_contact_s"] and run.columns()["s"][-1] == pytest.approx(sc, abs=1e-15)
    smooth = simulate(h, P.table1_smooth(h), pipe="5in", end_arm_speed=0.2)
    assert smooth.columns()["s"][-1] == pytest.approx(sc, abs=1e-12) and smooth.contact["within_end_arm_speed"]


def test_an_optimal_move_ends_at_contact(design):
    h = design.hand("positioning")
    sc = h.contact("4in").s_contact
    rest = h.optimize("time", pipe="4in")
    assert rest.status == "optimal" and rest.s[-1] == pytest.approx(sc) and rest.contact["arm_speed_at_contact_rad_s"] == 0
    gentle = h.optimize("time", pipe="4in", end_arm_speed=0.5)
    assert gentle.status == "optimal" and gentle.duration < rest.duration
    assert 0 < gentle.contact["arm_speed_at_contact_rad_s"] <= 0.5 * (1 + 1e-6)


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_simulate_with_a_pipe():
    p = run("simulate", "adjusting", "--drive", "force", "--force", "600", "--duration", "0.05", "--dt", "0.002",
            "--pipe", "5in", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert len(out["clamp_force"]) == len(out["t"]) and out["summary"]["contact"]["pipe"] == "5in"
    p = run("simulate", "master", "--pipe", "5in", "--end-arm-speed", "0.05")
    from pipeclamp.design import load_design

    sc = load_design().hand("master").contact("5in").s_contact
    assert p.returncode == 3 and "above --end-arm-speed 0.05 rad/s" in p.stderr and f"contact at s = {sc:.6g} m" in p.stdout
    p = run("optimize", "master", "--pipe", "5in", "--to", "0.21")
    assert p.returncode == 2 and "not with a pipe" in p.stderr
    h = " ".join((run("simulate", "--help").stdout + run("eval", "--help").stdout).split())
    assert h.count("M > 0 assists the extension") == 2
