"""The studies' seated clamp (clamp_force_seated): per row equal to hand.clamp(pipe, seated=True) of
the row's design file, and the tolerance study that the fixed-centre clamp splits in two (a knife
edge: docs/studies.md) unimodal around the nominal."""

import json

import numpy as np
import pytest

import pipeclamp
from pipeclamp.cli import main
from pipeclamp.errors import InfeasibleError, InputError
from pipeclamp.study.fields import hand_fields, row_design
from pipeclamp.study.sweep import plan, sweep


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


@pytest.mark.slow
def test_rows_equal_the_seated_clamp(design):
    p = plan(design, "master", ["l1=0.118:0.122:3", "l3=0.058:0.062:3"], metrics=["clamp_force_seated"],
             pipes="5in,4-1/2in")
    cols = sweep(p)
    fields = hand_fields(design, "master")
    checked = 0
    for i in range(len(cols["row"])):
        values = {name: float(cols[f.column][i]) for name, f in fields.items() if f.column in cols}
        h = pipeclamp.design.parse_design(row_design(design, "master", fields, values).to_toml(), "<row>").hand("master")
        for pipe in ("5in", "4-1/2in"):
            got = cols[f"clamp_force_seated_N[{pipe}]"][i]
            try:
                ref = h.clamp(pipe, seated=True).clamp_force
            except InfeasibleError:
                assert np.isnan(got) and pipe in cols["notes"][i]
                continue
            assert abs(got - ref) <= 1e-9 * ref, (i, pipe)
            checked += 1
        least = np.nanmin([cols[f"clamp_force_seated_N[{q}]"][i] for q in ("5in", "4-1/2in")])
        assert cols["clamp_force_seated_N"][i] == least
    assert checked >= 12


def test_seated_refused_for_a_roller(design):
    with pytest.raises(InputError, match="clamp_force_seated.*roller"):
        plan(design, "positioning", ["l1=0.1:0.12:2"], metrics=["clamp_force_seated"], pipes="5in")


@pytest.mark.slow
def test_tolerance_seated_unimodal_around_nominal(capsys):
    """The example of docs/studies.md: the fixed-centre clamp splits between ~52 and ~74 kN, the
    seated one stays within a few % of the nominal 59.15 kN."""
    nominal = pipeclamp.load_design().hand("master").clamp("5in").clamp_force
    assert main(["tolerance", "master", "--tolerance", "l1=0.0002", "--tolerance", "l3=0.0001", "--metric",
                 "clamp_force_seated", "--metric", "clamp_force", "--pipes", "5in", "--count", "2000", "--json"]) == 0
    m = {x["column"]: x for x in json.loads(capsys.readouterr().out)["metrics"]}
    seated, fixed = m["clamp_force_seated_N"], m["clamp_force_N"]
    assert seated["missing"] == 0
    assert abs(seated["q01"] / nominal - 1) < 0.03 and abs(seated["q99"] / nominal - 1) < 0.03
    assert fixed["q01"] < 0.9 * nominal and fixed["q99"] > 1.1 * nominal  # the knife edge it replaces


def test_synthesize_refuses_seated(capsys):
    assert main(["synthesize", "master", "--objective", "clamp_force_seated", "--pipes", "5in", "--vary",
                 "l1=0.11:0.13:3"]) == 2
    assert "clamp_force_seated" in capsys.readouterr().err
