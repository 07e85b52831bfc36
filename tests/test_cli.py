"""The command line: JSON and table output, exit codes, one-line errors without traceback."""

import json
import subprocess
import sys

import pytest

from pipeclamp.cli import main

from conftest import slow_after

KEYS = ["hand", "s", "sdot", "sddot", "moment", "phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper"]


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


def test_eval_json_keys_and_values(design):
    p = run("eval", "master", "--s", "0.22", "--sdot", "0.013", "--sddot", "0.1", "--moment", "5", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert list(out) == KEYS
    st = design.hand("master").state(0.22, sdot=0.013, sddot=0.1, moment=5.0)
    for k in KEYS[1:]:
        assert out[k] == pytest.approx(getattr(st, k), rel=1e-15)


def test_eval_table(capsys):
    assert main(["eval", "adjusting", "--s", "0.08", "--sdot", "0.063"]) == 0
    text = capsys.readouterr().out
    assert "hand adjusting (loop eq3)" in text
    for unit in ("rad/s^2", "N*m", "m/s"):
        assert unit in text


@pytest.mark.slow
def test_eval_design_file(tmp_path):
    from conftest import replace_in_reference

    f = tmp_path / "d.toml"
    f.write_text(replace_in_reference("m_rod = 5.0", "m_rod = 6.0"))
    a = json.loads(run("eval", "master", "--s", "0.21", "--sddot", "1", "--json").stdout)
    b = json.loads(run("eval", "master", "--s", "0.21", "--sddot", "1", "--json", "--design", str(f)).stdout)
    assert b["force"] - a["force"] == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize(
    "args, pattern",
    slow_after(4, [
        (["eval", "master", "--s", "0.3"], "outside the stroke of hand 'master': valid range [0.2, 0.2416] m"),
        (["eval", "master", "--s", "0.1999"], "valid range [0.2, 0.2416] m"),
        (["eval", "master", "--s", "nan"], "s: must be a finite number in m"),
        (["eval", "master", "--s", "0.21", "--sdot", "inf"], "sdot: must be a finite number"),
        (["eval", "master", "--s", "0.21", "--moment=-inf"], "moment: must be a finite number"),
        (["eval", "master", "--s", "abc"], "invalid float value"),
        (["eval", "master"], "eval: give --s S (m, the piston-rod coordinate), or --plot FILE"),
        (["eval", "thumb", "--s", "0.2"], "hand 'thumb' is not in the design"),
        (["eval", "master", "--s", "0.2", "--design", "/nonexistent.toml"], "cannot be read"),
        (["frobnicate"], "invalid choice"),
    ]),
)
def test_errors_are_one_line_exit_2(args, pattern):
    p = run(*args)
    assert p.returncode == 2
    assert p.stdout == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert pattern in lines[0]
    assert "Traceback" not in p.stderr


def test_bad_design_file_is_one_line(tmp_path):
    from conftest import replace_in_reference

    f = tmp_path / "d.toml"
    f.write_text(replace_in_reference("l2 = 0.200\n", "l2 = -0.2\n"))
    p = run("eval", "master", "--s", "0.21", "--design", str(f))
    assert p.returncode == 2 and p.stderr.strip() == "pipeclamp: error: hands.master.l2: must be >= 1e-06 m and <= 1000 m, got -0.2 m"


def test_equations_json():
    p = run("equations", "--json")
    assert p.returncode == 0
    rep = json.loads(p.stdout)
    assert [e["verdict"] for e in rep["equations"]][-1] == "differs"
    assert len(rep["table1"]) == 3


def test_equations_text(capsys):
    assert main(["equations"]) == 0
    out = capsys.readouterr().out
    assert "Kinetic equation after Eq. 14" in out and "differs" in out and "positioning" in out


def test_hands(capsys):
    assert main(["hands", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["hands"]
    assert [r["hand"] for r in rows] == ["master", "positioning", "adjusting"]
    assert rows[0]["phi1_deg"][0] == pytest.approx(85.649, abs=1e-3)


def test_console_script_installed():
    import shutil

    exe = shutil.which("pipeclamp")
    if exe is None:
        pytest.skip("package not installed with its entry point")
    p = subprocess.run([exe, "eval", "positioning", "--s", "0.22", "--json"], capture_output=True, text=True)
    assert p.returncode == 0 and json.loads(p.stdout)["hand"] == "positioning"


def test_equations_in_the_terminal_are_plain_text(capsys):
    assert main(["equations"]) == 0
    out = capsys.readouterr().out
    assert "\\" not in out and "phi1dot^2" in out and "(l1 w cos(phi1))/R" in out


def test_every_command_help_says_what_it_does_and_shows_defaults():
    from pipeclamp.cli import COMMANDS, build_parser

    ap = build_parser()
    sub = next(a for a in ap._actions if a.dest == "command")
    for cmd in COMMANDS:
        help_text = sub.choices[cmd.NAME].format_help()
        first = help_text.split("\n\n")[1].strip()
        assert first and first[0].isupper(), (cmd.NAME, first)
        for action in sub.choices[cmd.NAME]._actions:
            if action.option_strings and action.default not in (None, False) and action.help != "==SUPPRESS==" \
                    and action.dest != "help":
                assert "default" in sub.choices[cmd.NAME]._get_formatter()._get_help_string(action), (cmd.NAME, action.dest)
    assert "(default: 0.001)" in sub.choices["simulate"].format_help() or "default 0.001" in sub.choices["simulate"].format_help()


def test_every_commands_moment_reads_as_newton_metres():
    # one metavar for --moment everywhere: NM (N*m per arm, cli.common.MOMENT_HELP), not M (metres)
    from pipeclamp.cli import COMMANDS, build_parser
    from pipeclamp.cli.common import MOMENT_HELP

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    found = {cmd.NAME: a for cmd in COMMANDS for a in sub.choices[cmd.NAME]._actions if "--moment" in a.option_strings}
    assert {"eval", "linearize", "optimize", "simulate"} <= set(found)
    for name, action in found.items():
        assert action.metavar == "NM" and "N*m" in action.help, name
    assert "N*m" in MOMENT_HELP


def test_hands_table_aligns_long_names(capsys, tmp_path):
    from conftest import REFERENCE_TEXT

    f = tmp_path / "d.toml"
    f.write_text(REFERENCE_TEXT.replace("[hands.adjusting", "[hands.adjusting_hand_with_a_long_name"))
    assert main(["hands", "--design", str(f)]) == 0
    lines = capsys.readouterr().out.splitlines()
    table = lines[1:5]
    starts = {line.index("eq") for line in table[1:]}
    assert len(starts) == 1 and table[0].index("loop") == starts.pop()


def test_a_missing_value_is_not_reported_as_none():
    p = run("optimize", "master", "--objective", "energy")
    assert p.returncode == 2 and "got None" not in p.stderr
