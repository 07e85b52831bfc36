"""The drive's linearization (issue 22): the generated Jacobians against central differences of the
nonlinear right-hand side, the rod's pole pair against omega_h(s), the linear step response against the
nonlinear drive."""

import math

import numpy as np
import pytest

from pipeclamp.design import parse_design
from pipeclamp.drive.plant import Plant

from conftest import REFERENCE_TEXT

# seals without friction and little leakage: the rod's pole pair is lightly damped (the reference's
# supply, valves and hoses otherwise)
LIGHT = REFERENCE_TEXT.replace("cylinder = { bore = 0.063, rod = 0.040 }",
                               "cylinder = { bore = 0.063, rod = 0.040, seal_coulomb = 0.0, seal_breakaway = 0.0, "
                               "seal_viscous = 1.0, leakage = 1e-15 }")


@pytest.fixture(scope="module")
def light():
    return parse_design(LIGHT).hand("positioning")


# (not at rest: there the hoses' flow law, dp = R Q + k Q|Q|, has its kink in the second derivative at
# dp = 0, where a central difference of step h errs by k h / R^2 while the Jacobian is exact)
@pytest.mark.parametrize("sdot", [0.04, -0.06])
def test_jacobians_are_the_derivatives_of_the_right_hand_side(light, sdot):
    m = light.linearize(0.22, sdot=sdot)
    _assert_jacobians_are_central_differences(m, Plant(light))


def _assert_jacobians_are_central_differences(m, plant, step=1e-6):
    """m.A and m.B's command column against central differences of the plant's right-hand side (steps
    ``step`` of each state's scale), each column against its largest entry (the difference's error is
    relative to it)."""
    x0, (u0, M) = m.x0, m.u0
    A_fd = np.empty_like(m.A)
    for j in range(len(x0)):
        h = step * plant.state_scale[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        A_fd[:, j] = (plant.rhs(xp, u0, M)["xdot"] - plant.rhs(xm, u0, M)["xdot"]) / (2 * h)
    hu = min(1e-7, 0.5 * abs(u0)) or 1e-7
    b_fd = (plant.rhs(x0, u0 + hu, M)["xdot"] - plant.rhs(x0, u0 - hu, M)["xdot"]) / (2 * hu)
    for j in range(len(x0)):
        col = np.max(np.abs(A_fd[:, j])) or 1.0
        assert np.max(np.abs(m.A[:, j] - A_fd[:, j])) <= 1e-6 * col, j
    if u0 != 0.0:  # (at centre the edge's opening has a kink)
        assert np.max(np.abs(m.B[:, 0] - b_fd)) <= 1e-6 * np.max(np.abs(b_fd))


@pytest.mark.parametrize("sdot", [0.0, 0.04])
def test_the_rods_pole_pair_is_at_omega_h(light, sdot):
    """At mid-stroke, at rest and moving, the rod's complex pole pair lies at omega_h(s) (hoses included) within 2 %."""
    s = 0.5 * sum(light.stroke)
    m = light.linearize(s, sdot=sdot)
    A_b, A_a = light.cylinder.bore_area, light.cylinder.annulus_area
    beta, L = light.hydraulics.bulk_modulus, light.lines
    line = L.volume / L.bulk_modulus(beta)
    C_b = (light.cylinder.dead_volume_bore + A_b * (s - light.stroke[0])) / beta + line
    C_a = (light.cylinder.dead_volume_annulus + A_a * (light.stroke[1] - s)) / beta + line
    g = light.state(s).dphi1_ds
    w_h = math.sqrt((A_b**2 / C_b + A_a**2 / C_a) / (2 * light.J1 * g**2 + light.m_rod))
    assert m.omega_h == pytest.approx(w_h, rel=0.02)
    assert m.omega_h_formula == pytest.approx(w_h, rel=1e-12)
    assert 0 < m.zeta < 0.3


@pytest.mark.slow
def test_linear_step_response_follows_the_nonlinear_drive(light):
    """A small valve step about a steady motion: the linear model's rod position against the nonlinear drive's
    (1 % of the peak deviation)."""
    from scipy.linalg import expm

    plant = Plant(light)
    m = light.linearize(0.21, sdot=0.04)
    du, T, n = 0.002, 0.03, 301
    integ = plant.integrator(np.linspace(0, T, n)[1:])
    X, _ = plant.unpack(integ(x0=plant.pack(m.x0), p=[m.u0[0] + du, 0.0])["xf"])
    X0, _ = plant.unpack(integ(x0=plant.pack(m.x0), p=[m.u0[0], 0.0])["xf"])
    ds = X[:, 0] - X0[:, 0]
    t = np.linspace(0, T, n)[1:]
    nx = len(m.x0)
    M = np.zeros((nx + 1, nx + 1))
    M[:nx, :nx], M[:nx, nx] = m.A, m.B[:, 0] * du
    lin = np.array([(expm(M * tk)[:nx, nx])[0] for tk in t])
    assert np.max(np.abs(lin - ds)) <= 0.01 * np.max(np.abs(ds))


@pytest.mark.slow
def test_bode_resonance_and_state_space(light, tmp_path):
    m = light.linearize(0.22, sdot=0.04)
    w = np.linspace(0.5, 1.5, 2001) * m.omega_h
    g = np.abs(m.frequency_response(w, "p_bore"))
    assert w[np.argmax(g)] == pytest.approx(m.omega_h, rel=0.02)
    control = pytest.importorskip("control")
    sys = m.state_space()
    assert isinstance(sys, control.StateSpace)
    assert np.allclose(np.sort_complex(control.poles(sys)), m.poles, rtol=1e-9)


@pytest.mark.slow
def test_linearize_command_line(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "bode.png"
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "linearize", "positioning", "--s", "0.22", "--sdot", "0.04",
                        "--bode", str(out), "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert [s["name"] for s in d["states"]][:2] == ["s", "sdot"] and len(d["A"]) == len(d["states"])
    assert out.stat().st_size > 0 and p.stderr.strip() == f"wrote {out}"
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "linearize", "positioning", "--s", "0.5"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "stroke" in p.stderr
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "linearize", "positioning", "--s", "0.22", "--sdot", "0.04",
                        "--command", "0.3"], capture_output=True, text=True)
    assert p.returncode == 2 and "not both" in p.stderr


def test_the_stribeck_branch_is_named_and_the_nonlinear_drive_grows_at_its_rate(design):
    """Master at 10 mm/s, on the seal friction's falling branch: the linearization names the unstable rod
    pair, and the nonlinear drive started a little off its steady point grows at the pair's real part."""
    h = design.hand("master")
    m = h.linearize(0.22, sdot=0.01)
    note = next(n for n in m.notes if n.startswith("unstable:"))
    assert "the pole pair" in note and "Stribeck" in note
    lam = max(m.poles, key=lambda z: z.real)
    plant = Plant(h)
    t = np.linspace(0.0, 0.04, 161)[1:]
    x = m.x0.copy()
    x[1] *= 1 + 1e-5
    X, _ = plant.unpack(np.asarray(plant.integrator(t)(x0=plant.pack(x), p=list(m.u0))["xf"]))
    dv = np.abs(X[:, 1] - m.x0[1])
    first, last = dv[(t > 0.005) & (t <= 0.015)].max(), dv[t > 0.03].max()
    assert last / first == pytest.approx(math.exp(lam.real * 0.025), rel=0.15)


def test_the_reference_hands_are_stable_on_their_stroke_at_table1_speeds(design):
    """Every pole but the rod's position (of least modulus) in the left half plane, over the stroke at
    Table 1's extend and retract speeds (the retract speed at most what the hand's pump gives)."""
    from pipeclamp.supply import hand_supply

    for name in ("master", "positioning", "adjusting"):
        h = design.hand(name)
        q = hand_supply(h).max_flow
        retract = min(h.table1.retract_speed, 0.999 * q / h.cylinder.annulus_area)
        for s in np.linspace(*h.stroke, 7)[1:-1]:
            for v in (h.table1.extend_speed, -retract):
                m = h.linearize(float(s), sdot=v)
                p = m.poles[np.argsort(np.abs(m.poles))]
                assert abs(p[0]) < 1e-3 * abs(p[1]), (name, s, v)  # the position's near-zero pole
                assert np.all(p[1:].real < 0), (name, s, v, p)
                assert not any(n.startswith("unstable:") for n in m.notes)


@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
def test_the_rest_point_holds_a_load_either_way(design, name):
    """At rest under a load toward extension (a moment > 0, a heel < 0) or toward retraction, from a
    little to nearly what the supply holds: the nonlinear right-hand side vanishes at the point found,
    its pressures give the force the force drive's inverse dynamics needs (the seal friction is nil at
    rest), the command is small and opens the supply to the higher chamber; A and B against central
    differences. Beyond what the supply holds: one line naming the load and the range."""
    from pipeclamp.errors import InputError
    from pipeclamp.supply import hand_supply

    h = design.hand(name)
    s = float(np.mean(h.stroke))
    A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
    p_s = hand_supply(h).pressure
    per_moment = h.claws * float(h.state(s).dphi1_ds)  # the force that holds 1 N*m on each arm (Eq. 9 at rest)
    for force, tilt in ((-0.95 * p_s * A_a, 0.0), (-30.0, 0.0), (0.0, -30.0), (0.0, 30.0), (30.0, 0.0),
                        (0.95 * p_s * A_b, 0.0)):
        moment = force / per_moment
        m = h.linearize(s, moment=moment, tilt_deg=tilt)
        plant = Plant(h, tilt)
        x0, u0 = m.x0, m.u0[0]
        rates = plant.rhs(x0, u0, moment)["xdot"] / plant.state_scale
        assert x0[1] == 0.0 and np.max(np.abs(rates)) <= 1e-9 * 2 * math.pi * h.valve.bandwidth, (force, tilt)
        held = x0[5] * A_b - x0[6] * A_a
        needed = h.linearize(s, moment=moment, drive="force", tilt_deg=tilt).u0[0]
        assert held == pytest.approx(needed, rel=1e-6, abs=1e-9 * p_s * A_b), (force, tilt)
        assert 0 < abs(u0) < 0.05 and np.sign(u0) == np.sign(x0[5] - x0[6]), (force, tilt, u0)
        _assert_jacobians_are_central_differences(m, plant)
    for force, limit in ((-1.02 * p_s * A_a, -p_s * A_a), (1.02 * p_s * A_b, p_s * A_b)):
        with pytest.raises(InputError) as e:
            h.linearize(s, moment=force / per_moment)
        line = str(e.value)
        assert "\n" not in line and f"{force / 1e3:.4g} kN" in line and f"{limit / 1e3:.4g}" in line, line
        # the moment's range there (the cylinder's range at rest over the force that holds 1 N*m), and its
        # ends just inside held
        ends = sorted(f / per_moment for f in (A_b * h.hydraulics.return_pressure - p_s * A_a,
                                               p_s * A_b - A_a * h.hydraulics.return_pressure))
        assert f"moment: within ({ends[0]:.6g}, {ends[1]:.6g}) N*m" in line, line
        for m in ends:
            h.linearize(s, moment=m * (1 - 1e-3))
        f = h.linearize(s, moment=force / per_moment, drive="force")
        assert any("beyond what the supply" in n for n in f.notes)


@pytest.mark.parametrize("argv, line", [
    (["--command", "2"], "pipeclamp: error: --command: the valve command must be in [-1, 1], got 2"),
    (["--command", "nan"], "pipeclamp: error: --command: must be a finite number, got nan"),
    (["--command", "0.3", "--sdot", "0.04"], "pipeclamp: error: --command: give the speed (--sdot) or the valve command"),
    (["--command", "0.3", "--drive", "force"], "pipeclamp: error: --command: the valve command only with the valve drive "
                                               "(--drive valve)"),
    (["--bode", "x.bmp"], "pipeclamp: error: --bode 'x.bmp': the extension must be one of"),
    (["--plot", "x.bmp"], "pipeclamp: error: --plot 'x.bmp': the extension must be one of"),
    (["--bode", "x.png", "--drive", "force"], "pipeclamp: error: --bode: the frequency response from the valve command "
                                              "needs --drive valve"),
    (["--bode", "x.png", "--plot", "y.png"], "pipeclamp: error: --bode: the first spelling of --plot; give one of them"),
])
def test_linearize_errors_name_the_option_typed(argv, line, capsys):
    """Each refusal is one line naming the option as the user typed it (not the API's ``command:``, not
    ``--plot`` for ``--bode``), before any work."""
    from pipeclamp.cli import main

    assert main(["linearize", "master", "--s", "0.22", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(line), err


def test_cli_poles_print_without_a_negative_zero():
    from pipeclamp.cli.linearize import _complex

    assert _complex(complex(-0.0, 0.0)) == "0" and _complex(complex(-0.0, -0.0)) == "0"
    assert _complex(complex(-12.5, 0.0)) == "-12.5" and _complex(complex(-51.5, -3332.5)) == "-51.5-3332.5j"
    assert _complex(complex(0.0, -0.0)) == "0" and _complex(complex(-1.0, 2.0)) == "-1+2j"
