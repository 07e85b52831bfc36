"""The seated clamp (the pipe's centre free along the symmetry line) against the fixed-centre clamp
where both faces already touch, and against a penalty equilibrium solved by a generic root finder
on the faces' gaps alone (their derivatives by finite differences)."""

import json
import math
import numpy as np
import pytest
from scipy.optimize import fsolve

import pipeclamp
from pipeclamp.cli import main
from pipeclamp.contact.kinematics import claw_kinematics
from pipeclamp.errors import InfeasibleError


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


def test_seated_equals_fixed_where_both_faces_touch(design):
    h = design.hand("master")
    fixed, seated = h.clamp("5in"), h.clamp("5in", seated=True)
    assert all(f["active"] for f in fixed.contact.faces)
    assert seated.clamp_force == pytest.approx(fixed.clamp_force, rel=1e-9)
    assert abs(seated.pipe_shift) < 1e-9 and fixed.pipe_shift == 0.0
    assert not fixed.seated and seated.seated


def _gaps(h, kin, r, s, d):
    e = kin.frame.rod_direction
    u = np.array(e) / math.hypot(*e)
    c = np.array(h.pipe_center) + d * u
    return np.array([float(f["gap"][0]) for f in kin.at(np.array([s])).faces(h.claw, tuple(c), r)])


@pytest.mark.parametrize("name", ["master", "adjusting"])
def test_seated_against_penalty_equilibrium(design, name):
    """4-1/2 in (one face touches first with the centre held): the two gap equations g_j(s, d) = 0
    by fsolve give the seat; the normal forces from a stiff penalty contact N_j = k max(0, -g_j) in
    balance (the rod: F/claws = -sum N_j dg_j/ds, the free pipe: sum N_j dg_j/dd = 0, derivatives by
    central differences) give the clamping force."""
    h = design.hand(name)
    pipe = pipeclamp.pipes.get("4-1/2in")
    kin = claw_kinematics(h)
    r = pipe.radius
    fixed = h.clamp(pipe.name)
    assert sum(f["active"] for f in fixed.contact.faces) == 1
    cl = h.clamp(pipe.name, seated=True)
    s0, d0 = fsolve(lambda x: _gaps(h, kin, r, *x), [fixed.contact.s_contact, 0.0], xtol=1e-12)
    assert np.max(np.abs(_gaps(h, kin, r, s0, d0))) < 1e-12
    assert cl.contact.s_contact == pytest.approx(s0, abs=1e-10)
    assert cl.pipe_shift == pytest.approx(d0, abs=1e-10)
    k, step = 1e13, 1e-7
    half = cl.force / h.claws

    def balance(x):
        s, d = s0 + x[0] * 1e-6, d0 + x[1] * 1e-6  # micrometres: the penetrations are ~1e-9 m
        n = k * np.maximum(0.0, -_gaps(h, kin, r, s, d))
        ds = (_gaps(h, kin, r, s + step, d) - _gaps(h, kin, r, s - step, d)) / (2 * step)
        dd = (_gaps(h, kin, r, s, d + step) - _gaps(h, kin, r, s, d - step)) / (2 * step)
        return [(half + float(n @ ds)) / half, float(n @ dd) / half]

    x = fsolve(balance, [1e-3, 0.0], xtol=1e-8)
    assert np.max(np.abs(balance(x))) < 1e-6  # the gaps' rounding (1e-17 m of ~1e-9 m penetrations)
    n = k * np.maximum(0.0, -_gaps(h, kin, r, s0 + x[0] * 1e-6, d0 + x[1] * 1e-6))
    assert np.all(n > 0)
    assert np.allclose(n, cl.normal_forces[0], rtol=1e-5)
    assert cl.clamp_force == pytest.approx(h.claws * float(np.sum(n)), rel=1e-5)
    assert abs(cl.line_force) < 1e-9 * cl.clamp_force
    assert np.allclose(cl.newton_euler, cl.normal_forces, rtol=1e-9)
    fr = h.clamp(pipe.name, seated=True, friction=True)  # with joint friction: Newton-Euler agrees too
    assert np.allclose(fr.newton_euler, fr.normal_forces, rtol=1e-9) and fr.clamp_force < cl.clamp_force


def test_seated_roller_refused(design):
    with pytest.raises(InfeasibleError, match="pushes it out along the line|push it out along the line"):
        design.hand("positioning").clamp("4-1/2in", seated=True)


def test_cli_seated_json_and_text(capsys):
    args = ["clamp", "master", "--pipe", "4-1/2in", "--seated"]
    assert main(args + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["seated"] is True and out["pipe_shift_m"] > 1e-3
    assert main(args) == 0
    assert f"shifted {out['pipe_shift_m'] * 1e3:.4g} mm" in capsys.readouterr().out
    assert main(["clamp", "master", "--pipe", "5in", "--seated"]) == 0  # seated at pipe_center: no rounding noise
    assert "shifted 0 mm" in capsys.readouterr().out
    assert main(["clamp", "positioning", "--pipe", "5in", "--seated"]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "v_block" in err


@pytest.mark.slow
def test_seated_against_capture_free_pipe(design, capsys):
    """capture's hanging stand (free to move, the compliant contact, frictionless faces) settles
    where the seated clamp puts it: 4-1/2 in in the master hand, the force drive at the supply pressure."""
    assert main(["capture", "--pipe", "4-1/2in", "--sequence", "master", "--drive", "force", "--no-friction",
                 "--json"]) == 0
    run = json.loads(capsys.readouterr().out)
    cl = design.hand("master").clamp("4-1/2in", seated=True)
    assert run["final_clamp_force_N"] == pytest.approx(cl.clamp_force, rel=0.01)
    assert run["final_clamp_force_N"] > 1.1 * design.hand("master").clamp("4-1/2in").clamp_force
    assert run["hands"]["master"]["final_centring_error_m"] == pytest.approx(abs(cl.pipe_shift), abs=1e-4)
