"""Work-cycle simulation: arrays and summary, the cycle of three hands, energy over the cycle,
time-step convergence, figures, the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp import profiles as P
from pipeclamp.design import PAPER_ORDER
from pipeclamp.simulate import peak_force_convergence, simulate, simulate_cycle, simulate_forward

from conftest import slow_after


def test_columns_and_summary(design):
    h = design.hand("positioning")
    run = simulate(h, P.table1(h))
    cols = run.columns()
    n = len(run.t)
    assert all(len(v) == n for v in cols.values())
    sm = run.summary()
    assert sm["stroke_reached_m"] == pytest.approx(0.04, abs=1e-12)
    assert sm["returns_to_start"] is False and sm["end_offset_m"] == pytest.approx(0.04 - 0.133 * 0.28, abs=1e-12)
    assert sm["peak_force_N"] == pytest.approx(np.max(np.abs(cols["force"])))
    assert any("impulse" in note for note in sm["notes"])


def test_cycle_in_the_papers_order(design):
    runs = simulate_cycle(design, "table1-smooth")
    # the paper: "adjusting hand contacting with pipeline at first ... After that, positioning hand ...", the
    # master hand at last
    assert [r.hand.name for r in runs] == list(PAPER_ORDER) == ["adjusting", "positioning", "master"]
    for a, b in zip(runs, runs[1:]):
        assert b.t[0] == pytest.approx(a.t[-1])
    by_name = {r.hand.name: r.summary() for r in runs}
    assert by_name["adjusting"]["returns_to_start"] and by_name["master"]["returns_to_start"] is False


@pytest.mark.parametrize("friction", [False, True])
def test_energy_over_the_cycle(hand, friction):
    """At rest at both ends: work of the cylinder = work against the moments + friction loss."""
    M = 1.0
    pr = P.table1_smooth(hand, kind="step5", dt=1e-4)
    run = simulate(hand, pr, "multibody", friction, moment=M)
    c = run.columns()
    work = np.sum(0.5 * (c["force"][1:] * c["sdot"][1:] + c["force"][:-1] * c["sdot"][:-1]) * np.diff(c["t"]))
    moments = hand.claws * M * (c["phi1"][-1] - c["phi1"][0])
    loss = -np.sum(0.5 * (c["friction_power"][1:] + c["friction_power"][:-1]) * np.diff(c["t"]))
    scale = np.sum(np.abs(c["force"] * c["sdot"]) * np.gradient(c["t"]))
    assert abs(work - (moments + loss)) <= 1e-6 * scale
    assert (loss > 0) == friction and loss >= 0


@pytest.mark.parametrize("profile", ["table1", "table1-smooth"])
def test_default_time_step_converged(design, profile):
    for h in design:
        assert peak_force_convergence(h, profile, "multibody") < 1e-3


def test_forward_summary(design):
    run = simulate_forward(design.hand("adjusting"), 15.0, 2.0)
    sm = run.summary()
    assert sm["end"] == "stroke end" and sm["stroke_reached_m"] == pytest.approx(0.06, abs=1e-12)
    assert sm["energy_used_J"] == pytest.approx(15.0 * 0.06, rel=1e-3)


def _sums(e):
    """The two sums of the energy account (Simulation.energy_account), each side's difference."""
    first = e["supply_work_J"] - e["returned_work_J"] - e["cylinder_work_J"]
    second = (e["cylinder_work_J"] + e["moment_work_J"] - e["kinetic_energy_change_J"] - e["contact_energy_J"]
              - e["contact_loss_J"] - e["friction_loss_J"] - e["balance_error_J"])
    return first, second


def test_one_energy_account_of_a_forward_run(design):
    """A constant force's work is F times the way it went (independent of the integrator's
    quadratures), all of it going into kinetic energy without a pipe; through contact the claws'
    rebounds give work back, and the terms still add up to the integrator's tolerance."""
    h = design.hand("positioning")
    F = 25.0
    run = simulate_forward(h, F, 2.0)
    e = run.summary()["energy"]
    way = run.s[-1] - run.s[0]
    assert e["method"] == "integrator" and e["returned_work_J"] == 0.0
    assert e["cylinder_work_J"] == pytest.approx(F * way, rel=1e-9) and e["supply_work_J"] == pytest.approx(F * way, rel=1e-9)
    assert e["kinetic_energy_change_J"] == pytest.approx(F * way, rel=1e-8) and abs(e["balance_error_J"]) < 1e-8 * F * way
    assert all(abs(x) < 1e-12 for x in _sums(e))
    sm = simulate_forward(design.hand("master"), 3000.0, 0.1, pipe="5in").summary()
    e = sm["energy"]
    assert e["returned_work_J"] > 0.1 * e["supply_work_J"]  # the claws strike, rebound and push the rod back
    assert e["contact_loss_J"] > 0 and abs(e["balance_error_J"]) < 1e-6 * e["supply_work_J"]
    assert all(abs(x) < 1e-9 * e["supply_work_J"] for x in _sums(e))
    assert sm["energy_used_J"] == e["supply_work_J"] and sm["net_work_J"] == e["cylinder_work_J"]
    assert sm["contact"]["cylinder_work_J"] == e["cylinder_work_J"]


def test_one_energy_account_of_a_profile(design):
    """A cycle from rest to rest: the cylinder's and the moment's work go into the joint friction
    (multibody) or nowhere (equivalent); the positive and negative parts of the power add up to the net."""
    h = design.hand("master")
    for model, friction in (("equivalent", 0.0), ("multibody", None)):
        e = simulate(h, "table1-smooth", model, moment=20.0).summary()["energy"]
        assert e["method"] == "trapezoid" and e["kinetic_energy_change_J"] == pytest.approx(0.0, abs=1e-15)
        assert (e["friction_loss_J"] == friction) if friction is not None else e["friction_loss_J"] > 1.0
        assert abs(e["balance_error_J"]) < 1e-6 * e["supply_work_J"]
        assert all(abs(x) < 1e-12 * e["supply_work_J"] for x in _sums(e))


def test_signed_integrals_split_at_the_sign_change():
    from pipeclamp.simulate import _integral, _signed_integrals

    assert _signed_integrals(np.array([1.0, -1.0]), np.array([0.0, 1.0])) == (0.25, 0.25)
    t = np.linspace(0.0, 2 * np.pi, 4001)
    y = np.sin(t) + 0.3
    pos, neg = _signed_integrals(y, t)
    assert pos - neg == pytest.approx(_integral(y, t), abs=1e-13)
    z = np.arcsin(0.3)  # sin t + 0.3 < 0 on (pi + z, 2 pi - z)
    exact_neg = 2 * np.cos(z) - 0.3 * (np.pi - 2 * z)
    assert neg == pytest.approx(exact_neg, rel=1e-6)


@pytest.mark.slow
def test_figures_written(design, tmp_path):
    from pipeclamp.plots import plot_runs

    runs = simulate_cycle(design, "table1-smooth", "multibody")
    p = plot_runs(runs, tmp_path / "cycle.png")
    data = p.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", "simulate", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_json_and_csv(tmp_path):
    p = _cli("master", "--profile", "table1-smooth", "--model", "multibody", "--json", "--csv", str(tmp_path / "m.csv"))
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    n = len(out["t"])
    for k in ("s", "sdot", "sddot", "phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "friction_power"):
        assert len(out[k]) == n, k
    assert set(out["reactions"]) == {"pivot", "arm_coupler", "coupler_rod", "rod_guide"}
    assert all(len(v) == n for v in out["reactions"].values())
    assert out["summary"]["peak_reactions_N"]["pivot"] > 0
    lines = (tmp_path / "m.csv").read_text().splitlines()
    assert lines[0].startswith("hand,t (s),s (m)") and len(lines) == n + 1


@pytest.mark.slow
def test_cli_all_and_plot(tmp_path):
    p = _cli("--all", "--json", "--plot", str(tmp_path / "f.png"), "--model", "multibody")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert len(out["reactions"]["pivot"]) == len(out["t"]) == len(out["hand"])
    assert out["hand"][0] == "adjusting" and out["hand"][-1] == "master"
    assert [h["hand"] for h in out["summary"]["hands"]] == list(PAPER_ORDER)
    assert (tmp_path / "f.png").stat().st_size > 10_000


@pytest.mark.slow
def test_cli_forward(tmp_path):
    f = tmp_path / "force.csv"
    f.write_text("t,force\n0,20\n1,20\n")
    for args in (("--force", "20"), ("--force-csv", str(f))):
        p = _cli("master", "--drive", "force", *args, "--duration", "3", "--json")
        assert p.returncode == 0, p.stderr
        sm = json.loads(p.stdout)["summary"]
        assert sm["end"] == "stroke end"
    a = json.loads(_cli("master", "--drive", "force", "--force", "20", "--duration", "3", "--json").stdout)
    b = json.loads(_cli("master", "--drive", "force", "--force-csv", str(f), "--duration", "3", "--json").stdout)
    assert a["summary"]["end_time_s"] == pytest.approx(b["summary"]["end_time_s"], rel=1e-9)


@pytest.mark.parametrize(
    "args, pattern",
    slow_after(3, [
        ((), "give one HAND or --all"),
        (("master", "--all"), "give one HAND or --all"),
        (("master", "--dt", "-1"), "dt: must be a finite number > 0 s"),
        (("master", "--profile", "table1-smooth", "--ramp", "9"), "ramp: must not exceed"),
        (("master", "--drive", "force", "--duration", "1"), "give --force N or --force-csv FILE"),
        (("master", "--drive", "force", "--force", "10"), "give --duration S"),
        (("master", "--drive", "force", "--force", "10", "--duration", "-2"), "duration: must be a finite number > 0 s"),
        (("thumb",), "hand 'thumb' is not in the design"),
    ]),
)
def test_cli_errors(args, pattern):
    p = _cli(*args)
    assert p.returncode == 2 and pattern in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_every_run_names_what_bounded_its_speed(design):
    """As the drive and the optimizer do: a profile's speed is its own (the reference it prescribes),
    a forward run's the force's, and a run that does not move has none."""
    h = design.hand("positioning")
    assert simulate(h, "table1-smooth").summary()["speed_limited_by"] == "reference"
    assert simulate_forward(h, 25.0, 0.5).summary()["speed_limited_by"] == "force"
    assert simulate_forward(design.hand("adjusting"), -50.0, 0.1).summary()["speed_limited_by"] == "none"
