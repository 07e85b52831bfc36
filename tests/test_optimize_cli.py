"""``pipeclamp optimize``: JSON, exit statuses, the text summary, figures, the sequence."""

import json
import subprocess
import sys

import pytest


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", "optimize", *args], capture_output=True, text=True)


def test_cli_json():
    p = _cli("master", "--force-max", "20", "--force-min", "-20", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for k in ("status", "duration_s", "objective", "t", "s", "sdot", "sddot", "force", "solve_time_s", "limits", "violation",
              "method", "phases", "notes", "time_base"):
        assert k in out, k
    assert out["status"] == "optimal" and out["objective"] == out["duration_s"] and out["method"] == "reachability"
    assert out["limits"]["force_max_N"] == 20.0


@pytest.mark.slow
def test_cli_text_summary():
    p = _cli("master")
    assert p.returncode == 0, p.stderr
    assert "phases (binding limit): accelerate" in p.stdout and "(speed_max)" in p.stdout
    assert "acceleration unbounded by the model: the force profile depends on the grid; set --accel-max or --jerk-max" \
        in p.stdout
    p = _cli("master", "--accel-max", "0.05", "--method", "ipopt")
    assert p.returncode == 0 and "(accel_max)" in p.stdout and "unbounded" not in p.stdout and "ipopt" in p.stdout


@pytest.mark.slow
def test_cli_infeasible_exit_3():
    p = _cli("adjusting", "--force-max", "20", "--force-min", "-20", "--moment", "1")
    assert p.returncode == 3
    assert p.stderr.count("\n") == 1 and "infeasible" in p.stderr and "Traceback" not in p.stderr
    p = _cli("adjusting", "--force-max", "20", "--force-min", "-20", "--moment", "1", "--json")
    assert p.returncode == 3 and json.loads(p.stdout)["status"] == "infeasible"


@pytest.mark.slow
def test_cli_plot(tmp_path):
    p = _cli("positioning", "--force-max", "40", "--force-min", "-40", "--accel-max", "2", "--plot", str(tmp_path / "o.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "o.png").stat().st_size > 10_000


@pytest.mark.slow
def test_cli_jerk():
    p = _cli("adjusting", "--objective", "jerk", "--duration", "2", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["objective_name"] == "jerk" and out["duration_s"] == 2.0 and len(out["jerk"]) == len(out["t"]) - 1


@pytest.mark.slow
def test_cli_mix():
    p = _cli("master", "--objective", "mix", "--weights", "time=1,jerk=0.01", "--force-max", "20", "--force-min", "-20",
             "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["status"] == "optimal"


def test_cli_sequence():
    p = _cli("--sequence", "--overlap", "0.05", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert [h["hand"] for h in out["hands"]] == ["adjusting", "positioning", "master"]
    assert out["hands"][1]["start_s"] == pytest.approx(out["hands"][0]["duration_s"] - 0.05)


def test_cli_bad_method():
    p = _cli("master", "--method", "simplex")
    assert p.returncode == 2 and "invalid choice" in p.stderr
