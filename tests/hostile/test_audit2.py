"""Second audit of issues 19 and 25: the study commands' text in kN/MPa, ``--csv`` wherever arrays
come out, one JSON object for an infeasible result, bounds checked before the work."""

from __future__ import annotations

import json
import re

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
