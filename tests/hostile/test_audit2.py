"""Second audit of issues 19 and 25: the study commands' text in kN/MPa, ``--csv`` wherever arrays
come out, one JSON object for an infeasible result, bounds checked before the work."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from hostile import cli_inline
from pipeclamp.cli.output import readable


def test_readable_scales_forces_pressures_and_the_units_that_start_with_them():
    assert readable(49612.8, "N") == (49.6128, "kN")
    assert readable(2e7, "Pa") == (20.0, "MPa")
    assert readable(-300.0, "N/m") == (-0.3, "kN/m")
    assert readable(5.0, "deg") == (5.0, "deg") and readable(None, "N") == (None, "kN")


def test_sweep_text_shows_forces_in_kN_the_json_in_N():
    argv = ["sweep", "master", "--vary", "l1=0.1:0.12:2", "--metric", "peak_force"]
    code, out, _ = cli_inline(argv)
    assert code == 0
    code, js, _ = cli_inline([*argv, "--json"])
    m = json.loads(js)["metrics"]["peak_force_N"]
    line = next(x for x in out.splitlines() if x.strip().startswith("peak_force_N:"))
    lo, hi = (float(v) for v in re.findall(r"([-\d.e+]+) kN", line))
    assert lo == pytest.approx(m["min"] / 1e3, rel=1e-5) and hi == pytest.approx(m["max"] / 1e3, rel=1e-5)
    assert " N " not in line


def test_tolerance_and_local_sensitivity_text_in_kN():
    code, out, _ = cli_inline(["tolerance", "master", "--tolerance", "l1=0.0002", "--metric", "peak_force",
                               "--count", "8"])
    assert code == 0 and re.search(r"peak_force_N: 1 % [\d.e+-]+, 50 % [\d.e+-]+, 99 % [\d.e+-]+ kN", out), out
    code, out, _ = cli_inline(["sensitivity", "master", "--local", "--vary", "l1=0.11:0.13", "--metric", "peak_force"])
    code2, js, _ = cli_inline(["sensitivity", "master", "--local", "--vary", "l1=0.11:0.13", "--metric", "peak_force",
                               "--json"])
    m = json.loads(js)["metrics"][0]
    assert code == 0 and f"{m['value'] / 1e3:.8g} kN" in out and "kN/m" in out, out


def _read_csv(path):
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_eval_csv_over_the_stroke_matches_the_states_at_those_points(tmp_path):
    import numpy as np

    from pipeclamp.design import load_design as load

    path = tmp_path / "stroke.csv"
    code, out, _ = cli_inline(["eval", "master", "--csv", path])
    assert code == 0 and out == f"wrote {path}\n"
    head, rows = _read_csv(path)
    assert head[:3] == ["s (m)", "phi1 (deg)", "phi2 (deg)"] and "transmission_angle (deg)" in head
    s = np.array([float(r[0]) for r in rows])
    hand = load(None).hand("master")
    assert s[0] == hand.stroke[0] and s[-1] == hand.stroke[1]
    st = hand.state(s[7], sdot=1.0)  # an independent evaluation of one point
    assert float(rows[7][1]) == pytest.approx(math.degrees(float(st.phi1)), rel=1e-12)
    assert float(rows[7][3]) == pytest.approx(float(st.dphi1), rel=1e-12)


def test_hands_and_sea_state_csv(tmp_path):
    h, s = tmp_path / "q.csv", tmp_path / "m.csv"
    code, out, _ = cli_inline(["hands", "--csv", h, "--json"])
    assert code == 0
    head, rows = _read_csv(h)
    assert head[0] == "hand" and "toggle_distance (m)" in head
    assert {r[0] for r in rows} == {x["hand"] for x in json.loads(out)["hands"]}
    code, out, _ = cli_inline(["sea-state", "master", "--roll-deg", "10", "--roll-period", "8", "--pipe", "5in",
                               "--csv", s, "--json"])
    head, rows = _read_csv(s)
    assert head == ["t (s)", "roll (deg)", "pitch (deg)", "slip_margin[5in] (1)"]
    low = min(float(r[3]) for r in rows)
    assert low == pytest.approx(json.loads(out)["pipes"][0]["min_slip_margin"], rel=1e-9)
    assert max(abs(float(r[1])) for r in rows) == pytest.approx(10.0, rel=1e-3)


def test_the_capture_envelope_is_written_as_csv_or_parquet_and_nothing_else(tmp_path):
    from pipeclamp.capture.envelope import COLUMNS, write_rows

    cols = {k: [0.5, 1.0] for k in COLUMNS}
    cols["time_to_clamp_s"] = [float("nan"), 2.0]
    write_rows(cols, tmp_path / "e.csv")
    head, rows = _read_csv(tmp_path / "e.csv")
    assert head[0] == "offset_x_m (m)" and rows[0][list(COLUMNS).index("time_to_clamp_s")] == ""
    code, out, err = cli_inline(["capture", "--envelope", "--offset-range", "0,0", "--out", tmp_path / "e.txt"])
    assert code == 2 and "FILE.csv" in err and err.count("\n") == 1


def test_an_infeasible_clamp_prints_one_json_object_as_an_infeasible_optimize_does():
    from importlib import resources

    jsonschema = pytest.importorskip("jsonschema")
    code, out, err = cli_inline(["clamp", "master", "--pipe", "0.3", "--json"])
    assert code == 3 and err.count("\n") == 1 and err.startswith("pipeclamp: infeasible:")
    d = json.loads(out)
    assert d["status"] == "infeasible" and d["hand"] == "master" and d["message"] in err
    schema = json.loads((resources.files("pipeclamp") / "schemas" / "clamp.schema.json").read_text())
    jsonschema.validate(d, schema)
    with pytest.raises(jsonschema.ValidationError):  # nothing else passes as the infeasible object
        jsonschema.validate({**d, "status": "ok"}, schema)
    code, out, _ = cli_inline(["clamp", "master", "--pipe", "0.3"])
    assert code == 3 and out == ""  # without --json: the line alone


@pytest.mark.parametrize("pipe,why", [("0.5", "does not fit the open claws"), ("1e-300", "too small for the claws"),
                                      ("9in", "does not fit")])
def test_draw_refuses_a_pipe_out_of_reach_as_clamp_does(pipe, why, tmp_path):
    code, out, err = cli_inline(["draw", "master", "--pipe", pipe, "--plot", tmp_path / "d.png"])
    c2, _, err2 = cli_inline(["clamp", "master", "--pipe", pipe])
    if pipe == "9in":  # not a catalogue size: refused as an input by both
        assert code == c2 == 2 and err.count("\n") == 1
        return
    assert code == c2 == 3 and out == "" and why in err and err == err2
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("duration,speed,fps", [(1e-308, 1, 20), (0.1, 1, 20), (0.5, 10, 20), (0.3, 1, 5)])
def test_an_animated_stroke_has_a_few_frames_at_least(duration, speed, fps, tmp_path):
    from pipeclamp.mechanism_view.animate import MIN_FRAMES, check_stroke_duration, frame_times

    argv = ["draw", "master", "--animate", tmp_path / "x.gif", "--duration", duration, "--speed", speed, "--fps", fps]
    code, out, err = cli_inline(argv)
    assert code == 2 and err.count("\n") == 1 and "--duration" in err and list(tmp_path.iterdir()) == []
    shortest = float(re.search(r"give --duration ([\d.e+-]+) s or more", err).group(1))
    assert len(frame_times(0.0, shortest, speed, fps)) >= MIN_FRAMES  # the advice is enough
    assert check_stroke_duration(shortest, speed, fps) == shortest


def test_capture_checks_the_animations_frames_before_the_capture(monkeypatch, tmp_path):
    import pipeclamp.capture.run as R

    def no_capture(*a, **k):  # the refusal comes before any work
        raise AssertionError("the capture ran")

    monkeypatch.setattr(R, "capture", no_capture)
    code, out, err = cli_inline(["capture", "--animate", tmp_path / "c.gif", "--speed", "1e-3", "--duration", "2"])
    assert code == 2 and err.count("\n") == 1 and "--speed" in err and "3000" in err, err
    assert list(tmp_path.iterdir()) == []


def test_the_frames_guard_of_a_run_of_unknown_length():
    from pipeclamp.errors import InputError
    from pipeclamp.mechanism_view.animate import MAX_FRAMES, frame_times, frames_guard

    guard = frames_guard(1e-3, 20, None, 30.0)
    guard(0.1, 30.0)  # within the 0.15 s that 3000 frames show
    with pytest.raises(InputError) as e:
        guard(0.151, 30.0)
    speed = float(re.search(r"give --speed ([\d.e+-]+) or more", str(e.value)).group(1))
    assert len(frame_times(0.0, 30.0, speed, 20)) <= MAX_FRAMES and frames_guard(speed, 20, None, 30.0) is None


@pytest.mark.parametrize("force", ["5e7", "-9e8"])
def test_a_force_out_of_proportion_is_named_as_the_cause(force):
    from pipeclamp.design import load_design

    code, out, err = cli_inline(["simulate", "master", "--drive", "force", "--force", force, "--duration", "0.5"])
    assert code == 2 and err.count("\n") == 1 and "(--force)" in err and "masses" not in err, err
    hand = load_design(None).hand("master")
    supply = hand.hydraulics.supply_pressure * math.pi / 4 * hand.cylinder.bore ** 2  # p_s A, by hand
    ratio = float(re.search(r"is ([\d.e+]+) times", err).group(1))
    assert ratio == pytest.approx(abs(float(force)) / supply, rel=2e-3)


def test_a_force_in_proportion_keeps_the_design_advice():
    from pipeclamp.design import load_design
    from pipeclamp.forward import FORCE_PROPORTION, _advice
    from pipeclamp.integration import DESIGN_ADVICE

    hand = load_design(None).hand("master")
    supply = hand.hydraulics.supply_pressure * hand.cylinder.bore_area
    assert _advice(hand, 0.9 * FORCE_PROPORTION * supply) == DESIGN_ADVICE
    assert "--force-csv" in _advice(hand, (np.array([0.0, 1.0]), np.array([0.0, 2 * FORCE_PROPORTION * supply])))


def test_sea_state_with_its_one_pipe_out_of_reach_prints_the_json_and_the_line(monkeypatch):
    import pipeclamp.contact.statics as S
    from pipeclamp.errors import InfeasibleError

    def out_of_reach(hand, pipe, **kw):
        raise InfeasibleError(f"hand '{hand.name}': pipe {pipe.name} does not fit the open claws")

    monkeypatch.setattr(S, "clamp", out_of_reach)  # (sea-state imports it when it runs)
    code, out, err = cli_inline(["sea-state", "master", "--pipe", "5in", "--json"])
    d = json.loads(out)
    assert code == 3 and err.count("\n") == 1 and err.startswith("pipeclamp: infeasible:")
    assert d["pipes"][0]["reachable"] is False and d["pipes"][0]["message"] in err
