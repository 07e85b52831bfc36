"""One convention for the command line's options: the hand positional everywhere, a typo answered
with the nearest option and the command's own --help, defaults shown (zeros too), --csv where arrays
come out, --pipe for one size and --pipes for several."""

import csv
import json
import subprocess
import sys

import pytest


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("args, said", [
    (("eval", "master", "--s", "0.22", "--sdott", "1"), "pipeclamp eval: error: unrecognized option --sdott (did you mean --sdot?) (see pipeclamp eval --help)"),
    (("evl", "master"), "(did you mean 'eval'?) (see pipeclamp --help)"),
    (("simulate", "master", "--profile", "tabel1"), "(did you mean 'table1'?) (see pipeclamp simulate --help)"),
    (("design", "fix", "x.toml", "--ot", "y"), "unrecognized option --ot (did you mean --out?) (see pipeclamp design fix --help)"),
    (("eval", "master", "--s", "0.22", "surplus"), "pipeclamp eval: error: unexpected argument 'surplus' (see pipeclamp eval --help)"),
    (("eval", "master", "--s", "0.22", "--zzzz"), "unrecognized option --zzzz (see pipeclamp eval --help)"),
])
def test_a_typo_gets_the_nearest_option_and_the_commands_help(args, said):
    p = run(*args)
    assert p.returncode == 2 and p.stdout == ""
    line = p.stderr.strip()
    assert "\n" not in line and said in line, line


@pytest.mark.slow
def test_the_hand_is_positional_in_sweep_and_sea_state_and_the_old_option_still_works():
    a = run("sea-state", "positioning", "--pipe", "5in", "--json")
    b = run("sea-state", "--hand", "positioning", "--pipe", "5in", "--json")
    c = run("sea-state", "--pipe", "5in", "--json")  # the default hand: master
    assert a.returncode == b.returncode == c.returncode == 0, a.stderr + b.stderr + c.stderr
    assert a.stdout == b.stdout != c.stdout
    clash = run("sea-state", "master", "--hand", "positioning")
    assert clash.returncode == 2 and "give the hand once" in clash.stderr
    missing = run("sweep", "--vary", "l1=0.11:0.13:3")
    assert missing.returncode == 2 and "the hand is required" in missing.stderr and "pipeclamp sweep --help" in missing.stderr
    x = run("sweep", "master", "--vary", "l1=0.11:0.13:3", "--json")
    y = run("sweep", "--hand", "master", "--vary", "l1=0.11:0.13:3", "--json")
    assert x.returncode == y.returncode == 0
    assert json.loads(x.stdout)["rows"] == json.loads(y.stdout)["rows"]


def test_zero_defaults_are_shown_in_the_help():
    p = run("synthesize", "--help")
    assert p.returncode == 0
    text = " ".join(p.stdout.split())
    assert "moment M on each arm, N*m (default 0)" in text  # synthesize --moment, as simulate's
    for line in ("--speed-min", "--force-min"):  # every option shows its default, zero or none
        assert line in text


def test_optimize_writes_its_nodes_as_csv_the_numbers_of_its_json(tmp_path):
    out = tmp_path / "move.csv"
    p = run("optimize", "adjusting", "--csv", str(out), "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[0] == ["t (s)", "s (m)", "sdot (m/s)", "sddot (m/s^2)", "jerk (m/s^3)", "force (N)"]
    body = rows[1:]
    assert len(body) == len(res["t"])
    for k, name in enumerate(("t", "s", "sdot", "sddot")):
        assert [float(r[k]) for r in body] == res[name]  # every digit: shortest round-trip reprs
    assert [float(r[5]) for r in body] == res["force"]
    assert body[-1][4] == "" and all(r[4] for r in body[:-1])
    refused = run("optimize", "--sequence", "--csv", str(tmp_path / "x.csv"))
    assert refused.returncode == 2 and "--csv" in refused.stderr and not (tmp_path / "x.csv").exists()


@pytest.mark.slow
def test_pipes_takes_several_sizes_as_pipe_takes_one():
    both = run("sea-state", "--pipes", "5in,3-1/2in", "--json")
    one = run("sea-state", "--pipe", "5in", "--json")
    assert both.returncode == one.returncode == 0, both.stderr
    rows = json.loads(both.stdout)
    first = json.loads(one.stdout)
    key = next(k for k in rows if isinstance(rows[k], list))
    assert len(rows[key]) == 2 and rows[key][0] == first[key][0]
    empty = run("sea-state", "--pipes", ",")
    assert empty.returncode == 2 and "--pipes" in empty.stderr
