"""The study commands: sweep, pareto, synthesize; one-line errors for hostile input before any work."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from pipeclamp.cli import main


def run(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True, timeout=timeout)


SMALL = ["sweep", "--hand", "master", "--vary", "l1=0.10:0.14:4", "--vary", "l2=0.18:0.22:3"]


@pytest.mark.slow
def test_sweep_writes_parquet_and_csv_and_pareto_reads_them(tmp_path):
    for suffix in (".parquet", ".csv"):
        out = tmp_path / f"r{suffix}"
        p = run(*SMALL, "--metric", "swing", "--metric", "natural_frequency", "--constraint", "swing >= 20",
                "--out", str(out), "--json")
        assert p.returncode == 0, p.stderr
        assert p.stderr == f"wrote {out}\n"  # no progress bar when stderr is not a terminal; the file named (--json)
        s = json.loads(p.stdout)
        assert s["rows"] == 12 and s["assembled"] == 12 and s["feasible"] <= 12
        q = run("pareto", str(out), "--minimize", "swing", "--maximize", "natural_frequency", "--json",
                "--plot", str(tmp_path / f"p{suffix}.png"))
        assert q.returncode == 0, q.stderr
        front = json.loads(q.stdout)["front"]
        assert front and all(r["swing_deg"] >= 20 for r in front)
        assert (tmp_path / f"p{suffix}.png").stat().st_size > 1000


def test_sweep_table_and_plot(tmp_path, capsys):
    assert main([*SMALL, "--plot", str(tmp_path / "s.png"), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "12 designs, 12 assemble" in text and "swing_deg" in text and "min_transmission_angle_deg" in text
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_sweep_moment_is_min_time_s_moment_as_its_help_says(capsys):
    """--moment reaches min_time's move (the help said: during the profile): the sweep's min_time with a
    resisting moment is pipeclamp optimize's under the same limits and moment, and longer than without."""
    import pipeclamp

    args = ["sweep", "master", "--vary", "l1=0.12:0.12:1", "--metric", "min_time", "--force-max", "500",
            "--force-min", "-500", "--speed-max", "1", "--speed-min", "-1", "--json", "--quiet"]
    got = {}
    for m in (0.0, -20.0):
        assert main([*args, "--moment", str(m)]) == 0
        got[m] = json.loads(capsys.readouterr().out)["metrics"]["min_time_s"]["min"]
    ref = pipeclamp.load_design().hand("master").optimize("time", force_max=500.0, force_min=-500.0, speed_max=1.0,
                                                           speed_min=-1.0, moment=-20.0)
    assert got[-20.0] == pytest.approx(ref.duration, rel=1e-12) and got[-20.0] > 1.1 * got[0.0]
    main_help = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "sweep", "--help"], capture_output=True,
                               text=True).stdout
    assert "during the profile and min_time's move" in " ".join(main_help.split())


@pytest.mark.slow
def test_export_design_is_a_valid_design_file(tmp_path):
    out = tmp_path / "best.toml"
    p = run(*SMALL, "--export-design", "7", "--out", str(out))
    assert p.returncode == 0, p.stderr
    import pipeclamp

    d = pipeclamp.load_design(out)
    assert d.hand("master").geometry["l1"] == pytest.approx(np.linspace(0.10, 0.14, 4)[2], rel=0, abs=0)
    assert d.hand("master").geometry["l2"] == np.linspace(0.18, 0.22, 3)[1]
    # a row that does not assemble exits with status 3 and says why
    q = run("sweep", "--hand", "master", "--vary", "l2=0.01:0.02:2", "--export-design", "0", "--out", str(out))
    assert q.returncode == 3 and "not a valid design" in q.stderr and q.stderr.count("\n") == 1


@pytest.mark.slow
def test_synthesize_cli(tmp_path):
    out = tmp_path / "s.toml"
    p = run("synthesize", "master", "--objective", "min_transmission_angle", "--vary", "l1=0.10:0.14:3",
            "--vary", "l2=0.18:0.22:3", "--constraint", "swing >= 20", "--starts", "2", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["value"] >= r["best_sweep_value"] and r["metrics"]["swing_deg"] >= 20
    import pipeclamp

    assert pipeclamp.load_design(out).hand("master").geometry["l1"] == r["design"]["l1_m"]


@pytest.mark.parametrize("args, message", [
    (["--vary", "zz=0:1:3"], "'zz' is not a numeric field"),
    (["--vary", "l1=0.1:0.2"], "give the number of values"),
    (["--vary", "l1=0.2:0.1:3"], "LOW 0.2 must not exceed HIGH 0.1"),
    (["--vary", "l1=-1:0.2:3"], "l1 must be >= 1e-06 m"),
    (["--vary", "l1=0.1:0.2:0"], "COUNT must be 1 to"),
    (["--vary", "l1=0.1:0.2:3", "--vary", "l1=0.1:0.2:3"], "given twice"),
    (["--vary", "l1=0.1:nan:3"], "expected NAME=LOW:HIGH:COUNT"),
    (["--vary", "l1=0.1:0.2:3;rm"], "expected NAME=LOW:HIGH:COUNT"),
    (["--vary", "cylinder.nope=1:2:3"], "fields of that table: cylinder.bore"),
    (["--vary", "l1=0.1:0.2:3", "--count", "5"], "--count: only with --sample sobol or lhs"),
    (["--vary", "l1=0.1:0.2:3", "--sample", "sobol", "--count", "5"], "COUNT is for --sample grid"),
    (["--vary", "l1=0.1:0.2", "--sample", "lhs"], "give the number of designs, --count N"),
    (["--vary", "l1=0.1:0.2", "--sample", "sobol", "--count", "100000000000"], "--count: must be 1 to"),
    (["--vary", "l1=0.1:0.2:10000", "--vary", "l2=0.1:0.3:10000"], "more than the 10,000,000 a study may have"),
    (["--vary", "l1=0.1:0.2:5000", "--vary", "l2=0.1:0.3:2000", "--metric", "natural_frequency", "--metric", "reach"],
     "point evaluations"),
    (["--vary", "l1=0.1:0.2:3", "--pipes", "5in", "--metric", "swing"], "--pipes: only with --metric clamp_force"),
    (["--vary", "l1=0.1:0.2:3", "--constraint", "swing >>= 3"], "expected a metric or a number"),
    (["--vary", "l1=0.1:0.2:3", "--constraint", "swing > 3 or"], "expected a metric or a number"),
    (["--vary", "l1=0.1:0.2:3", "--constraint", "exec('x') > 1"], "unexpected"),
    (["--vary", "l1=0.1:0.2:3", "--constraint", "bogus > 1"], "not a metric of this sweep"),
    (["--vary", "l1=0.1:0.2:3", "--metric", "clamp_force"], "give the pipe sizes"),
    (["--vary", "l1=0.1:0.2:3", "--constraint", "clamp_force_seated[5in] > 40 kN"],
     "--constraint 'clamp_force_seated[5in] > 40 kN' reads clamp_force_seated: give the pipe sizes"),
    (["--vary", "l1=0.1:0.2:3", "--pipes", "9in"], "--pipes:"),
    (["--vary", "l1=0.1:0.2:3", "--metric", "min_time", "--intervals", "1"], "--intervals: must be a whole number"),
    (["--vary", "l1=0.1:0.2:3", "--intervals", "50"], "--intervals: only with --metric min_time"),
    (["--vary", "l1=0.1:0.2:3", "--points", "1"], "--points: must be an integer from 2"),
    (["--vary", "l1=0.1:0.2:3", "--dt", "0.01"], "--dt: only with --profile"),
    (["--vary", "l1=0.1:0.2:3", "--profile", "table1", "--dt", "1e-9"], "time steps"),
    (["--vary", "l1=0.1:0.2:3", "--out", "r.txt"], "must end in .parquet or .csv"),
    (["--vary", "l1=0.1:0.2:3", "--export-design", "99", "--out", "x.toml"], "ROW must be a row of the sweep, 0 to 2"),
    (["--vary", "l1=0.1:0.2:3", "--export-design", "1"], "give the design file to write"),
    (["--vary", "l1=0.1:0.2:3", "--export-design", "1", "--out", "x.toml", "--metric", "swing"],
     "--metric: only with a sweep"),
    (["--vary", "l1=0.1:0.2:3", "--scheduler", "nowhere"], "is neither an address nor a scheduler file that exists; expected tcp://HOST:PORT"),
])
def test_hostile_sweep_arguments_are_one_line_errors_before_work(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t = time.perf_counter()
    code = main(["sweep", "--hand", "master", *args])
    err = capsys.readouterr().err
    assert code == 2, (code, err)
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert time.perf_counter() - t < 10  # refused before any work


@pytest.mark.parametrize("args, message", [
    (["results.txt", "--minimize", "swing"], "must end in .parquet or .csv"),
    (["missing.parquet", "--minimize", "swing"], "cannot be read"),
])
def test_hostile_pareto_arguments(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["pareto", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_pareto_refuses_a_damaged_file_and_unknown_objectives(tmp_path, capsys):
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(b"PAR1 not really")
    assert main(["pareto", str(bad), "--minimize", "swing"]) == 2
    assert "not a Parquet file of results" in capsys.readouterr().err
    csv = tmp_path / "r.csv"
    assert main([*SMALL, "--out", str(csv)]) == 0
    capsys.readouterr()
    assert main(["pareto", str(csv), "--minimize", "clamp_force"]) == 2
    assert "not a metric of these results" in capsys.readouterr().err
    assert main(["pareto", str(csv)]) == 2
    assert "give the objectives" in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["--objective", "swing"], "give the fields to vary"),
    (["--objective", "swing", "--vary", "l1=0.1:0.14:3", "--constraint", "swing > 20 or swing < 10"],
     "only comparisons"),
    (["--objective", "peak_force", "--vary", "l1=0.1:0.14:3", "--vary", "table1.extend_time=3:3.2:2"],
     "peak_force needs a fixed profile"),
    (["--objective", "swing", "--vary", "l1=0.1:0.14:3", "--starts", "0"], "--starts: must be 1 to 100"),
])
def test_hostile_synthesize_arguments(args, message, capsys):
    assert main(["synthesize", "master", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
