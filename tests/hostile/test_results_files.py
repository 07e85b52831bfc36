"""pareto on hostile results files: each is refused in one line naming the column, nothing written."""

import json

import numpy as np
import pytest

from pipeclamp.errors import InputError
from pipeclamp.study.pareto import check_results, left_out
from pipeclamp.study.results import read, write

from hostile import cli_inline

META = {"kind": "pipeclamp sweep", "units": {"swing_deg": "deg", "clamp_force_N": "N"}}


def _cols(n=6):
    rng = np.random.default_rng(1)
    return {"row": np.arange(n, dtype=np.int64), "assembles": np.ones(n, dtype=bool),
            "swing_deg": rng.uniform(15, 25, n), "clamp_force_N": rng.uniform(4e4, 7e4, n),
            "notes": np.array([""] * n, dtype=object)}


def _csv(tmp_path, name, edit, meta=META):
    path = tmp_path / "good.csv"
    write(_cols(), path, meta)
    lines = path.read_text().splitlines()
    out = tmp_path / name
    out.write_text("\n".join(edit(lines)) + "\n")
    return out


def _column(lines, col, value):
    head = lines[1].split(",")
    j = head.index(col)
    body = []
    for line in lines[2:]:
        cells = line.split(",")
        cells[j] = value
        body.append(",".join(cells))
    return [lines[0], lines[1], *body]


CASES = [
    ("norow.csv", lambda ls: [ls[0], ",".join(ls[1].split(",")[1:])] + [",".join(x.split(",")[1:]) for x in ls[2:]],
     "no 'row' column"),
    ("rowfloat.csv", lambda ls: _column(ls, "row", "1.5"), r"column 'row': '1.5' is not a row number"),
    ("rowtext.csv", lambda ls: _column(ls, "row", "x"), r"column 'row': 'x' is not a row number"),
    ("text.csv", lambda ls: _column(ls, "swing_deg", "abc"), r"column 'swing_deg' holds text"),
    ("nul.csv", lambda ls: _column(ls, "swing_deg", "1\x00"), r"column 'swing_deg' holds text"),
]


@pytest.mark.parametrize("name, edit, message", CASES, ids=[c[0] for c in CASES])
def test_a_damaged_results_csv_is_refused_in_one_line_naming_the_column(tmp_path, name, edit, message):
    path = _csv(tmp_path, name, edit)
    code, out, err = cli_inline(["pareto", path, "--maximize", "clamp_force", "--maximize", "swing_deg",
                                 "--out", tmp_path / "front.csv"])
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "internal error" not in err, err
    assert __import__("re").search(message, err), err
    assert not (tmp_path / "front.csv").exists()


def test_nan_in_the_metadata_units_and_mathtext_in_a_column_name(tmp_path):
    path = tmp_path / "r.csv"
    write(_cols(), path, META)
    lines = path.read_text().splitlines()
    meta = json.loads(lines[0][len("# pipeclamp: "):])
    meta["units"]["swing_deg"] = float("nan")
    (tmp_path / "nan.csv").write_text("\n".join(["# pipeclamp: " + json.dumps(meta), *lines[1:]]) + "\n")
    code, _, err = cli_inline(["pareto", tmp_path / "nan.csv", "--maximize", "swing", "--out", tmp_path / "o.csv"])
    assert code == 2 and "metadata's 'units'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o.csv").exists()
    cols = _cols()
    cols[r"$\frac{$"] = cols.pop("swing_deg")
    write(cols, tmp_path / "math.csv", {"units": {r"$\frac{$": "deg"}})
    code, out, err = cli_inline(["pareto", tmp_path / "math.csv", "--maximize", r"$\frac{$", "--maximize",
                                 "clamp_force", "--plot", tmp_path / "m.png"])
    assert code == 0, err
    assert (tmp_path / "m.png").stat().st_size > 1000


def test_parquet_rows_that_are_not_whole_numbers_and_names_that_are_not_printable():
    cols = _cols()
    cols["row"] = np.array([0.0, 1.0, 2.5, 3.0, 4.0, 5.0])
    with pytest.raises(InputError, match="column 'row' has values that are not whole numbers"):
        check_results(cols, META)
    cols = _cols()
    cols["row"] = np.array([0, 1, 1, 2, 3, 4])
    with pytest.raises(InputError, match="negative or repeated"):
        check_results(cols, META)
    cols = _cols()
    cols["a\x1b[31m"] = cols["swing_deg"]
    with pytest.raises(InputError, match="not printable"):
        check_results(cols, META)


def test_left_out_counts_each_reason_once():
    cols = _cols(8)
    cols["assembles"][[0, 1]] = False
    cols["feasible"] = cols["assembles"].copy()
    cols["feasible"][2] = False
    cols["clamp_force_N"][[1, 3, 4]] = np.nan  # row 1 does not assemble: counted there only
    skipped = left_out(cols, ["clamp_force_N", "swing_deg"])
    assert skipped == {"not_assembled": 2, "infeasible": 1, "without_value": {"clamp_force_N": 2, "swing_deg": 0}}


def test_pareto_says_how_many_rows_it_left_out_and_why(tmp_path):
    cols = _cols(8)
    cols["assembles"][0] = False
    cols["clamp_force_N"][[2, 5]] = np.nan
    write(cols, tmp_path / "r.csv", META)
    code, out, err = cli_inline(["pareto", tmp_path / "r.csv", "--maximize", "clamp_force", "--maximize", "swing"])
    assert code == 0, err
    assert "left out 3 of 8 rows: 1 do not assemble; 2 have no clamp_force_N" in out
    got, _ = read(tmp_path / "r.csv")
    assert np.count_nonzero(np.isnan(got["clamp_force_N"])) == 2
