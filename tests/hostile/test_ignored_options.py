"""Options and input data that would do nothing are refused in one line (issue 25): a CSV row longer
or shorter than its header, a header naming a column twice, a --track JSON that the same motion in
a CSV would fail, sea-state --duration with a motion file. (The options of the command lines are in
cases.toml.) Each: status 2, one line naming the option or the file, nothing written."""

from __future__ import annotations

import json
import os
import re

import pytest

from hostile import cli_inline

#: Commands that read a CSV file of numbers, with the columns each needs.
CSV_READERS = {
    "valve": (["simulate", "master", "--drive", "valve", "--valve-csv", "@"], "t,u", "0,0.5", "1,0.5"),
    "force": (["simulate", "master", "--drive", "force", "--duration", "0.2", "--force-csv", "@"], "t,force", "0,100",
              "1,100"),
    "motion": (["sea-state", "--pipe", "5in", "--motion-csv", "@"], "t,roll_deg", "0,0", "1,1"),
    "track": (["simulate", "master", "--drive", "valve", "--track", "@"], "t,s", "0,0.2", "1,0.201"),
}


def _run(args, path):
    return cli_inline([str(path) if a == "@" else a for a in args])


def _refused(code, out, err):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("reader", list(CSV_READERS))
@pytest.mark.parametrize("shape, pattern", [
    ("longer", r"row 2 has 3 values, more than the 2 columns of the header"),
    ("shorter", r"row 3 has fewer values than the 2 columns of the header"),
    ("twice", r"the header names the column '\w+' twice"),
])
def test_csv_rows_and_headers_that_do_not_match_are_refused(tmp_path, reader, shape, pattern):
    args, header, row1, row2 = CSV_READERS[reader]
    lines = {"longer": [header, row1 + ",7", row2], "shorter": [header, row1, row2.split(",")[0]],
             "twice": [header + "," + header.split(",")[1], row1 + ",0", row2 + ",0"]}[shape]
    if reader == "track":
        lines.append("2,0.202")  # a profile needs three samples
    path = tmp_path / "in.csv"
    path.write_text("\n".join(lines) + "\n")
    before = sorted(os.listdir(tmp_path))
    err = _refused(*_run(args, path))
    assert re.search(pattern, err), err
    assert sorted(os.listdir(tmp_path)) == before


def _track_json(tmp_path, **changes):
    n = 101
    d = {"t": [i * 0.01 for i in range(n)], "s": [0.2 + 0.0004 * i for i in range(n)], "sdot": [0.04] * n}
    d.update(changes)
    path = tmp_path / "move.json"
    path.write_text(json.dumps(d))
    return path


@pytest.mark.parametrize("changes, pattern", [
    (dict(s=[0.2 + 0.05 * i for i in range(101)]), r"--track '.*move\.json': s = 0\.25 m at t = 0\.01 s is outside the "
                                                   r"stroke of hand 'master'"),
    (dict(t=[0.0, 0.02] + [i * 0.01 for i in range(2, 101)]), r"time must increase strictly"),
    (dict(t=[-1.0] + [i * 0.01 for i in range(1, 101)]), r"time must not be negative"),
    (dict(t=[0.0, 1e300] + [1e301] * 99), r"time must end by 100000 s"),
    (dict(s=["a"] * 101), r"s: expected a real number in m, got text"),
    (dict(sdot=[True] * 101), r"sdot: expected a real number in m/s, got a boolean"),
    (dict(sdot=[0.04] * 100), r"sdot must have as many samples as t"),
    (dict(t=[0.0, 0.01]), r"t and s must be one-dimensional and of one length"),
])
def test_track_json_is_validated_as_the_csv_is(tmp_path, changes, pattern):
    path = _track_json(tmp_path, **changes)
    err = _refused(*cli_inline(["simulate", "master", "--drive", "valve", "--track", str(path)]))
    assert re.search(pattern, err), err


def test_track_json_with_nan_or_not_an_object(tmp_path):
    path = _track_json(tmp_path)
    path.write_text(path.read_text().replace("0.04", "NaN", 1))
    assert "must be a finite number" in _refused(*cli_inline(["simulate", "master", "--drive", "valve", "--track",
                                                              str(path)]))
    path.write_text("[1, 2, 3]")
    assert "needs a JSON object with arrays t (s), s (m), sdot (m/s)" in _refused(
        *cli_inline(["simulate", "master", "--drive", "valve", "--track", str(path)]))


def test_sea_state_duration_with_a_motion_file_is_refused(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("t,roll_deg\n0,0\n1,1\n2,0\n")
    err = _refused(*cli_inline(["sea-state", "--pipe", "5in", "--motion-csv", path, "--duration", "5"]))
    assert "--duration: has no effect with --motion-csv" in err
    code, out, err = cli_inline(["sea-state", "--pipe", "5in", "--motion-csv", path])
    assert code == 0, err
