"""Numeric extremes (issue 25): work bounded before it starts, integrators that fail in one line, designs
whose numbers the models cannot carry refused at load. Every case: the right status, one line, no
traceback, no file left behind."""

from __future__ import annotations

import os

import casadi as ca
import numpy as np
import pytest

from pipeclamp.design import parse_design, reference_design_text
from pipeclamp.errors import DesignError, InputError
from pipeclamp.integration import OPTIONS, failure_reason, guarded

from hostile import cli_inline


def _one_line(code, out, err, status=2):
    assert code == status, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


def _design(tmp_path, *replacements):
    text = reference_design_text()
    for a, b in replacements:
        assert a in text, a
        text = text.replace(a, b, 1)
    path = tmp_path / "extreme.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_a_stiff_undamped_contact_under_the_valve_drive_stops_in_one_line(tmp_path):
    """The contact's stiffness at its largest, no damping: the work is bounded (the model's
    evaluations are counted) and the run ends in one line naming the cause and what to change,
    instead of minutes of CVODES's retries and NaN warnings."""
    path = _design(tmp_path, ("stiffness = 1.0e8", "stiffness = 1.0e13"), ("damping = 5.0e3", "damping = 0.0"))
    before = sorted(os.listdir(tmp_path))
    err = _one_line(*cli_inline(["simulate", "master", "--drive", "valve", "--valve", "1", "--pipe", "5in",
                                 "--design", path]))
    assert "the drive's integrator (CVODES) failed" in err and "check the design's masses" in err
    assert "evaluations of the model" in err or "stopped being finite" in err
    assert sorted(os.listdir(tmp_path)) == before


@pytest.mark.parametrize("replacements, field", [
    ((("m_rod = 5.0", "m_rod = 1e-9"),), r"hands\.master\.m_rod: must be >= 0\.001 kg"),
    ((("J2 = 0.0055", "J2 = 1e-300"),), r"hands\.master\.J2: must be >= 1e-09 kg\*m\^2"),
    ((("bore = 0.100, rod = 0.045", "bore = 1e-300, rod = 1e-301"),), r"hands\.master\.cylinder\.bore: must be >= 0\.001 m"),
])
def test_masses_and_bores_the_numbers_cannot_carry_are_refused_at_load(replacements, field):
    text = reference_design_text()
    for a, b in replacements:
        text = text.replace(a, b, 1)
    with pytest.raises(DesignError, match=field):
        parse_design(text, "case.toml")


def test_optimize_and_a_forward_contact_run_with_degenerate_designs_end_in_one_line(tmp_path):
    bore = _design(tmp_path, ("bore = 0.100, rod = 0.045", "bore = 1e-300, rod = 1e-301"))
    assert "cylinder.bore" in _one_line(*cli_inline(["optimize", "master", "--design", bore]))
    light = _design(tmp_path, ("m1 = 8.0", "m1 = 1e-9"))
    err = _one_line(*cli_inline(["simulate", "master", "--drive", "force", "--force", "1000", "--duration", "0.5",
                                 "--pipe", "5in", "--design", light]))
    assert "m1" in err


def test_guarded_turns_an_integrator_failure_into_one_line(capsys):
    """A right-hand side that becomes NaN (sqrt of a negative number past t = 0.5): InputError at once,
    with the reason and the advice, and nothing of CasADi's text on standard error."""
    x, t = ca.MX.sym("x"), ca.MX.sym("t")
    dae = {"x": x, "t": t, "ode": ca.sqrt(0.5 - t) + 0 * x}
    integ = ca.integrator("bad", "cvodes", dae, 0.0, [0.25, 1.0], {**OPTIONS, "max_num_steps": 100_000})
    call = guarded(integ, "the test's integrator", "change nothing")
    with pytest.raises(InputError) as exc:
        call(x0=0.0)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("the test's integrator failed: ") and msg.endswith("change nothing")
    # too much work between two outputs: the reason says so
    fast = ca.integrator("fast", "cvodes", {"x": x, "t": t, "ode": -1e9 * (x - ca.sin(1e6 * t))}, 0.0, [1.0],
                         {**OPTIONS, "max_num_steps": 50})
    with pytest.raises(InputError, match="more steps than allowed"):
        guarded(fast, "fast")(x0=1.0)
    assert capsys.readouterr().err == ""


def test_an_evaluation_budget_stops_the_integrator_and_says_where():
    from pipeclamp.integration import EvaluationBudget

    x, t = ca.MX.sym("x", 2), ca.MX.sym("t")
    budget = EvaluationBudget(500)
    ode = ca.vertcat(x[1] + budget(t), -1e12 * x[0])  # a stiff, undamped oscillator
    integ = ca.integrator("osc", "cvodes", {"x": x, "t": t, "ode": ode}, 0.0, [0.5, 1.0], {**OPTIONS, "max_num_steps": 10**6})
    with pytest.raises(InputError):
        guarded(integ, "osc")(x0=[1.0, 0.0])
    assert budget.spent and budget.count == 501 and 0.0 < budget.t < 0.5


def test_failure_reasons_name_the_cause():
    assert "stopped being finite" in failure_reason("drive:daeF failed: NaN detected for output ode")
    assert "more steps" in failure_reason('CVode returned "CV_TOO_MUCH_WORK". Consult CVODES documentation.')
    assert "did not converge" in failure_reason('CVode returned "CV_CONV_FAILURE"')
    assert "(SOMETHING)" in failure_reason('IDASolve returned "IDA_SOMETHING"')
    assert failure_reason("something else") == "the integrator stopped"


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(command=1.0, dt=1e-308), r"dt: 1e-308 s is outside \["),
    (dict(command=1.0, dt=1e308), r"dt: 1e\+308 s is outside \["),
    (dict(command=1.0, duration=1e9), r"duration: 1e\+09 s is longer than the 600 s"),
    (dict(command=1.0, s0=1.0), r"s0: 1\.0 m is outside the stroke of hand 'master'"),
    (dict(command=1.0, s0=float("nan")), r"s0: must be a finite number in m, got nan"),
    (dict(command=([0.0, 1e300], [1.0, 1.0])), r"the valve command table: t must end by 600 s"),
    (dict(command=([0.0, float("inf")], [1.0, 1.0])), r"the valve command table: every t and u must be a finite number"),
    (dict(command=([0.0, 1.0, 0.5], [1.0, 1.0, 1.0])), r"the valve command table: t must start at 0 s or later and "
                                                       r"increase strictly"),
    (dict(command=([0.0, 1.0], [1.0 + 1j, 1.0])), r"the valve command table: u: expected a real number"),
])
def test_the_valve_drive_bounds_its_work_before_it_starts(kwargs, pattern, design):
    from pipeclamp.drive import simulate_valve

    with pytest.raises(InputError, match=pattern):
        simulate_valve(design.hand("master"), **kwargs)


def test_the_drive_grid_bound_is_the_one_stated(design):
    """The refused dt's range is [duration / 1e5, min(duration / 10, 20 periods of the lowest omega_h)]:
    its ends are taken, just beyond them is refused."""
    from pipeclamp.drive.run import MAX_DT_PERIODS, MAX_STEPS, MIN_STEPS, Plant, check_run_grid, lowest_natural_frequency

    h = design.hand("positioning")
    plant = Plant(h)
    period = 2 * np.pi / lowest_natural_frequency(h, plant)[0]
    duration = 1.0
    hi = min(duration / MIN_STEPS, MAX_DT_PERIODS * period)
    check_run_grid(plant, duration, hi)
    check_run_grid(plant, duration, duration / MAX_STEPS)
    for dt in (hi * (1 + 1e-9), duration / MAX_STEPS * (1 - 1e-9)):
        with pytest.raises(InputError, match=r"dt: .* is outside"):
            check_run_grid(plant, duration, dt)


def test_sea_state_and_clamp_stand_lengths(design):
    from pipeclamp.contact.vessel import VesselMotion, slip_margins

    h = design.hand("master")
    for bad in (1e-308, 0.0, -1.0, 1e9, float("nan"), True):
        with pytest.raises(InputError, match="stand_length: must be a stand length from 0.5 to 60 m"):
            slip_margins(h, ["5in"], stand_length=bad)
        with pytest.raises(InputError, match="stand_length"):
            h.clamp("5in").holding(bad)
    series = VesselMotion(series=(np.array([0.0, 1.0, 2.0]), np.zeros(3), np.zeros(3), np.zeros(3)))
    with pytest.raises(InputError, match="duration, dt: a motion time series sets its own"):
        slip_margins(h, ["5in"], series, duration=5.0)


def test_a_sweep_of_many_designs_in_chunks_of_one_is_refused_at_once(design):
    from pipeclamp.study.sweep import MAX_TASKS, plan, sweep

    p = plan(design, "master", ["l1=0.11:0.13:100", "l2=0.19:0.21:100"])
    with pytest.raises(InputError, match=rf"chunk: must be an integer from {10000 // MAX_TASKS} "):
        sweep(p, chunk=1)
