"""Gaps an audit of issues 19 and 25 found in the commands added since (capture, draw's and every
command's --animate): each bad value is refused in one line (status 2) before the work, never an
integrator's failure or an internal error after it."""

from __future__ import annotations

import math

import pytest

from hostile import cli_inline
from pipeclamp.errors import InputError
from pipeclamp.mechanism_view.animate import MAX_FRAMES, frame_times


@pytest.mark.parametrize("argv,names", [
    (["capture", "--velocity", "1e10,0"], "--velocity"),
    (["capture", "--velocity", "0,-11"], "--velocity"),
    (["capture", "--sequence", "master@1e308"], "--sequence"),
    (["capture", "--sequence", "master@30.5"], "--sequence"),
])
def test_capture_refuses_starting_states_and_start_times_it_cannot_carry(argv, names):
    code, out, err = cli_inline(argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and names in err and "report it" not in err, err


@pytest.mark.parametrize("speed", [5e-324, 1e-300, 1e-3])
def test_an_animation_of_too_many_frames_is_one_line_with_a_readable_count(speed):
    with pytest.raises(InputError) as e:
        frame_times(0.0, 3.0, speed, 20)
    text = str(e.value)
    assert "\n" not in text and len(text) < 200 and str(MAX_FRAMES) in text
    assert "--speed 0.02 or more" in text


def test_frame_times_at_the_limit():
    t = frame_times(0.0, 3.0, 3.0 * 20 / (MAX_FRAMES - 1), 20)
    assert len(t) == MAX_FRAMES and math.isclose(t[-1], 3.0)


@pytest.mark.parametrize("argv", [
    ["linearize", "master", "--s", "0.22", "--sdot", "1e308"],
    ["linearize", "master", "--s", "0.22", "--moment", "1e308"],
    ["linearize", "master", "--s", "0.22", "--moment", "-1e308", "--command", "0.5"],
])
def test_linearize_beyond_the_numbers_is_no_steady_point_not_a_lapack_error(argv, capfd):
    code, out, err = cli_inline(argv)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "no steady operating point" in err, err
    assert "DLASCL" not in capfd.readouterr().out  # LAPACK's own text is never reached


def test_linearize_refuses_a_valve_command_with_the_force_drive():
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", "--drive", "force", "--command", "0.3"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "command" in err and "valve" in err


V2 = ["--vary", "l1=0.11:0.13", "--vary", "l3=0.05:0.07"]


@pytest.mark.parametrize("extra,option", [
    (["--count", "8"], "--count"), (["--seed", "3"], "--seed"), (["--method", "morris"], "--method"),
    (["--out", "x.csv"], "--out"), (["--plot", "x.png"], "--plot"), (["--workers", "2"], "--workers"),
])
def test_sensitivity_local_refuses_the_options_it_does_not_use(extra, option, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli_inline(["sensitivity", "master", "--local", *V2, "--metric", "swing", *extra])
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith(f"pipeclamp: error: {option}:"), err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["sweep", "master", "--vary", "l1=0.1:0.12:2", "--metric", "swing", "--profile", "table1"],
    ["tolerance", "master", "--tolerance", "l1=0.0002", "--metric", "swing", "--count", "8", "--profile", "table1"],
    ["sensitivity", "master", *V2, "--metric", "swing", "--profile", "table1"],
])
def test_a_profile_no_metric_uses_is_refused(argv):
    code, out, err = cli_inline(argv)
    assert code == 2 and out == "" and err.count("\n") == 1 and "--profile: only with a metric" in err, err


def test_a_profile_that_a_metric_or_constraint_uses_is_taken():
    code, out, err = cli_inline(["sweep", "master", "--vary", "l1=0.1:0.12:2", "--metric", "swing", "--constraint",
                                 "peak_force < 100", "--profile", "table1"])
    assert code == 0, err
    code, out, err = cli_inline(["tolerance", "master", "--tolerance", "l1=0.0002", "--constraint", "peak_force > 1",
                                 "--count", "4", "--profile", "table1"])
    assert code == 0 and "fails peak_force > 1" in out, err


def test_tolerance_reports_the_tolerance_as_given():
    import json

    code, out, err = cli_inline(["tolerance", "master", "--tolerance", "l1=0.0002", "--metric", "swing", "--count", "4",
                                 "--json"])
    assert code == 0, err
    assert json.loads(out)["tolerances"][0]["tolerance"] == 0.0002  # not 0.00020000000000000573 (high - nominal)


BAD_ARRAYS = {
    "complex": lambda np: np.array([0.22 + 1j, 0.21]), "datetime64": lambda np: np.array(["2020-01-01"], "datetime64[D]"),
    "timedelta64": lambda np: np.array([1, 2], "timedelta64[s]"), "bool": lambda np: np.array([True, False]),
    "text": lambda np: np.array(["0.2", "0.21"]), "object": lambda np: np.array([0.22, None], dtype=object),
    "python complex": lambda np: 0.22 + 0j,
}


@pytest.mark.parametrize("kind", BAD_ARRAYS)
def test_solve_loop_and_a_moves_instants_refuse_what_is_not_real_numbers(kind):
    import numpy as np

    import pipeclamp

    hand = pipeclamp.load_design().hand("master")
    with pytest.raises(InputError, match="^s: "):
        hand.solve_loop(BAD_ARRAYS[kind](np))
    with pytest.raises(InputError, match="^times: "):
        hand.optimize().at(BAD_ARRAYS[kind](np))


def test_solve_loop_refuses_values_that_are_not_finite_and_takes_numbers():
    import numpy as np

    import pipeclamp

    hand = pipeclamp.load_design().hand("master")
    with pytest.raises(InputError, match="finite"):
        hand.solve_loop(np.array([0.22, np.nan]))
    assert np.isfinite(hand.solve_loop([0.21, 0.22]).p1).all()


@pytest.mark.parametrize("address", ["tcp://", "inproc://x", "http://h:1", "ucx://h:1", "tcp://h:99999", "tcp://h:1/x"])
def test_capture_envelope_checks_the_scheduler_address_as_the_studies_do(address):
    code, out, err = cli_inline(["capture", "--envelope", "--scheduler", address, "--offset-range", "0:0.01:2,0"])
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("pipeclamp: error: --scheduler:") and "internal error" not in err


def test_capture_envelope_counts_its_states_before_building_them():
    code, out, err = cli_inline(["capture", "--envelope", "--offset-range", "0:0.01:1000000000000,0"])
    assert code == 2 and err.count("\n") == 1 and "1000000000000 starting states, more than 2000" in err, err


def test_every_moment_option_states_its_sign_convention():
    """Issue 19: the moment described the same way everywhere (Eq. 9's sign, what M > 0 does)."""
    import argparse

    from pipeclamp.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    seen = 0
    for name, parser in sub.choices.items():
        for action in parser._actions:
            if "--moment" in action.option_strings:
                seen += 1
                assert "Eq. 9" in action.help and ("assists" in action.help or "simulate --help" in action.help), name
    assert seen >= 6


@pytest.mark.parametrize("option", ["--plot", "--bode"])
def test_linearize_draws_with_plot_as_every_command_does(option, tmp_path):
    path = tmp_path / "b.png"
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", option, path, "--dpi", "60"])
    assert code == 0, err
    assert f"wrote {path}" in out and path.stat().st_size > 0
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", option, tmp_path / "c.png", "--quiet"])
    assert code == 0 and "wrote" not in out + err and (tmp_path / "c.png").stat().st_size > 0


def test_linearize_checks_the_figure_before_the_work(tmp_path):
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", "--dpi", "60"])
    assert code == 2 and "--dpi: only with --plot" in err
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", "--plot", tmp_path / "b.txt"])
    assert code == 2 and "--plot" in err and "extension" in err


def test_capture_writes_its_series_with_csv(tmp_path):
    """Issue 19: --csv wherever arrays come out; capture's time series, read back against its JSON."""
    import csv
    import json

    path = tmp_path / "c.csv"
    argv = ["capture", "--sequence", "master@0", "--drive", "force", "--duration", "0.04", "--dt", "0.005"]
    code, out, err = cli_inline([*argv, "--csv", path, "--json"])
    assert code == 0, err
    assert err == f"wrote {path}\n"
    summary = json.loads(out)
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 9 and float(rows[-1]["t (s)"]) == pytest.approx(0.04)
    assert all(k.endswith(")") for k in rows[0])  # every column names its unit
    assert max(abs(float(r["master.claw1_normal (N)"])) for r in rows) <= \
        summary["hands"]["master"]["claws"][0]["peak_contact_force_N"] + 1e-9
    code, out, err = cli_inline([*argv, "--csv", tmp_path / "d.csv", "--quiet"])
    assert code == 0 and "wrote" not in out + err
    code, out, err = cli_inline(["capture", "--envelope", "--offset-range", "0:0.01:2,0", "--csv", tmp_path / "e.csv"])
    assert code == 2 and "--csv: not with --envelope" in err


@pytest.mark.parametrize("option,value", [("--height", "1e308"), ("--height", "-1e4"), ("--margin", "1e308")])
def test_sea_state_bounds_height_and_margin_before_the_work(option, value):
    code, out, err = cli_inline(["sea-state", "master", "--pipe", "5in", option, value, "--json"])
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith(f"pipeclamp: error: {option}:"), err
    assert "not finite" not in err


def test_sea_state_flags_the_relief_pressure_as_clamp_does():
    """Issue 19: clamp and sea-state flag a required pressure alike (above the supply; above the relief: out of reach)."""
    import json

    import pipeclamp
    from pipeclamp.supply import hand_supply

    sup = hand_supply(pipeclamp.load_design().hand("master"))
    code, out, err = cli_inline(["sea-state", "master", "--all-pipes", "--json"])
    assert code == 0, err
    rows = json.loads(out)["pipes"]
    flags = {(r["within_supply"], r["within_relief"]) for r in rows}
    assert (True, True) in flags and (False, False) in flags  # the reference design has both
    for r in rows:
        assert r["within_supply"] == (r["required_pressure_Pa"] <= sup.pressure)
        assert r["within_relief"] == (r["required_pressure_Pa"] <= sup.relief_pressure)
    code, text, err = cli_inline(["sea-state", "master", "--all-pipes"])
    for r in rows:
        line = next(x for x in text.splitlines() if x.startswith(r["pipe"] + " "))
        assert ("out of reach" in line) == (not r["within_relief"]), line
    cl = json.loads(cli_inline(["clamp", "master", "--pipe", "5in", "--json"])[1])
    assert cl["within_relief"] == (cl["required_pressure_Pa"] <= sup.relief_pressure)


@pytest.mark.parametrize("argv", [["clamp", "master", "--pipe", "5in"], ["sea-state", "master", "--pipe", "5in"]])
def test_a_given_pressure_stays_within_a_design_files_range(argv):
    code, out, err = cli_inline([*argv, "--pressure", "1e308"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "--pressure: must be at most 1e+10 Pa" in err, err
    assert cli_inline([*argv, "--pressure", "1e10"])[0] == 0


@pytest.mark.parametrize("extra,option", [
    (["--sample-dt", "1e-308"], "--sample-dt"), (["--accel-max", "1e-308"], "--accel-max"),
    (["--speed-max", "1e-308"], "--speed-max"), (["--speed-min", "-1e-308"], "--speed-min"),
])
def test_optimize_names_the_option_that_makes_a_move_too_fine_or_too_slow(extra, option):
    code, out, err = cli_inline(["optimize", "master", *extra])
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith(f"pipeclamp: error: {option}:"), err


def test_optimize_takes_slow_limits_down_to_their_least_magnitude():
    code, out, err = cli_inline(["optimize", "master", "--speed-max", "1e-6", "--json"])
    assert code == 0, err
    import json

    assert json.loads(out)["duration_s"] == pytest.approx(0.0416 / 1e-6, rel=1e-3)  # stroke / speed


def test_a_forward_run_refuses_forces_that_overflow_its_rates(tmp_path):
    """1e308 N ran to a 'result' in which the piston never moved (status 0)."""
    code, out, err = cli_inline(["simulate", "master", "--drive", "force", "--force", "1e308", "--duration", "0.1"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "--force: must be within" in err, err
    table = tmp_path / "f.csv"
    table.write_text("t,force\n0,1e308\n0.1,1e308\n")
    code, out, err = cli_inline(["simulate", "master", "--drive", "force", "--force-csv", table, "--duration", "0.1"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "the force table: every force" in err, err


@pytest.mark.parametrize("command", [["capture", "--sequence", "master@0", "--duration", "0.01"],
                                     ["clamp", "master", "--pipe", "5in"], ["sea-state", "master", "--pipe", "5in"]])
@pytest.mark.parametrize("length", ["0.4", "70"])
def test_every_command_takes_one_range_of_stand_lengths(command, length):
    code, out, err = cli_inline([*command, "--stand-length", length])
    assert code == 2 and "--stand-length: must be a stand length from 0.5 to 60 m" in err, err


def test_a_list_or_range_beginning_with_a_negative_number_is_a_value():
    """``capture --offset -0.01,0`` was 'expected one argument'."""
    code, out, err = cli_inline(["capture", "--offset", "-0.005,0", "--velocity", "-0.01,-0.01", "--sequence", "none",
                                 "--duration", "0.004", "--json"])
    assert code == 0, err
    code, out, err = cli_inline(["capture", "--envelope", "--offset-range", "-0.01:0.01:100000,0"])
    assert code == 2 and "100000 starting states" in err, err
    code, out, err = cli_inline(["capture", "--offset", "-x,0"])
    assert code == 2 and "expected one argument" in err


@pytest.mark.parametrize("token,near", [("--verison", "--version"), ("--hepl", "--help")])
def test_a_misspelt_option_without_a_command_gets_did_you_mean(token, near):
    code, out, err = cli_inline([token])
    assert code == 2 and err.count("\n") == 1 and f"did you mean {near}?" in err and "pipeclamp --help" in err, err


@pytest.mark.parametrize("objective", ["energy", "jerk"])
def test_optimize_bounds_a_given_duration_as_a_profile_is_bounded(objective):
    code, out, err = cli_inline(["optimize", "master", "--objective", objective, "--duration", "1e308"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "--duration: must be at most 100000 s" in err, err
