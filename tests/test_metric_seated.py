"""clamp_force_seated[SIZE] in a metric of your own (--metric NAME=EXPR): per row the seated clamp of
hand.clamp(pipe, seated=True) on the row's design file; the words it parses to; synthesize refuses it
in one line (its derivative in sensitivity --local: tests/test_sensitivity_seated.py)."""

import numpy as np
import pytest

import pipeclamp
from pipeclamp.cli import main
from pipeclamp.errors import InputError
from pipeclamp.study.fields import hand_fields, row_design
from pipeclamp.study.metrics import parse_custom
from pipeclamp.study.sweep import plan, sweep


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


def test_parses_seated_pipes_in_newtons():
    e = parse_custom("gain", "clamp_force_seated[4-1/2in] - clamp_force_N[4-1/2in] + clamp_force_seated_N[5in]")
    assert e.seated_pipes == ["4-1/2in", "5in"] and e.pipes == ["4-1/2in"]
    assert e.unit == "N" and e.column == "gain_N"
    with pytest.raises(InputError, match="N and m"):
        parse_custom("bad", "max(clamp_force_seated[5in] + s)")
    with pytest.raises(InputError, match=r"clamp_force_seated\[SIZE\]"):
        parse_custom("bad", "clamp_force_sat[5in]")
    with pytest.raises(InputError, match="not a pipe size"):
        parse_custom("bad", "clamp_force_seated[9ft]")


def test_rows_equal_the_seated_clamp(design):
    p = plan(design, "master", ["l1=0.118:0.122:3"],
             metrics=["gain=clamp_force_seated[4-1/2in] - clamp_force[4-1/2in]", "kn=clamp_force_seated[5in] / 1 kN"])
    assert {"clamp_force", "clamp_force_seated"} <= set(p.study.options.metrics)
    cols = sweep(p)
    fields = hand_fields(design, "master")
    for i in range(len(cols["row"])):
        values = {name: float(cols[f.column][i]) for name, f in fields.items() if f.column in cols}
        h = pipeclamp.design.parse_design(row_design(design, "master", fields, values).to_toml(), "<row>").hand("master")
        gain = h.clamp("4-1/2in", seated=True).clamp_force - h.clamp("4-1/2in").clamp_force
        assert abs(cols["gain_N"][i] - gain) <= 1e-8 * h.clamp("4-1/2in").clamp_force, i
        kn = h.clamp("5in", seated=True).clamp_force / 1e3
        assert abs(cols["kn"][i] - kn) <= 1e-9 * kn, i
    assert np.all(cols["gain_N"] > 1e3)  # the seated 4-1/2in pipe is held harder than the fixed-centre one


def test_roller_refused(design):
    with pytest.raises(InputError, match="roller"):
        plan(design, "positioning", ["l1=0.1:0.12:2"], metrics=["x=clamp_force_seated[5in]"])


@pytest.mark.parametrize("argv", [
    ["synthesize", "master", "--metric", "x=clamp_force_seated[5in]", "--objective", "x", "--vary", "l1=0.11:0.13:3"],
    ["synthesize", "master", "--metric", "x=clamp_force_seated[5in]", "--objective", "swing", "--constraint", "x > 40 kN",
     "--vary", "l1=0.11:0.13:3"],
])
def test_refused_in_one_line(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "clamp_force_seated" in err and "--metric x" in err and len(err.splitlines()) == 1
