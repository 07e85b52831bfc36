"""Metrics of your own (--metric NAME=EXPR): the grammar, the units, and each quantity against an
independent computation (the study's own refined metrics, the public API's quality and clamp)."""

import math
import re

import numpy as np
import pytest

import pipeclamp
from pipeclamp.contact import quality
from pipeclamp.errors import InputError
from pipeclamp.study.metrics import parse_custom
from pipeclamp.study.sweep import plan, sweep


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


def _sweep(design, metrics, vary=("l1=0.10:0.14:3", "l2=0.19:0.21:2"), **kw):
    p = plan(design, "master", list(vary), metrics=metrics, **kw)
    return p, sweep(p)


def test_units_are_checked_and_errors_name_both(design):
    for text, message in [("max(force) + s", "'+' of N and m"), ("min(phi1) < 2 kN", "'<' of deg and N"),
                          ("min(transmission_angle, s)", "'min' of deg and m")]:
        with pytest.raises(InputError, match=re.escape(message)):
            parse_custom("x", text)
    e = parse_custom("x", "max(abs(force)) / 1 kN")
    assert e.unit == "1" and e.column == "x"
    e = parse_custom("x", "sqrt(max(force) * 2 m)")
    assert e.unit == "m^0.5*kg^0.5/s" or e.dim == (0.5 + 0.5, 0.5, -1.0, 0.0)
    assert parse_custom("y", "mean(dphi1_ds)").column == "y_rad_m"
    assert parse_custom("z", "min(omega_h) / 2").column == "z_rad_s"


@pytest.mark.parametrize("text, message", [
    ("phi1", "one value per point of the stroke"),
    ("min(swing)", "one value per design already"),
    ("max(force) + s", "different units"),
    ("max(force - s * 1 N / 1 m)", "one over the profile"),
    ("at(force, s=0.21)", "quantities over the stroke"),
    ("at(s=0.21)", "at takes one expression and s=X"),
    ("min(transmission_angle", "expected ')'"),
    ("__import__('os')", "unexpected"),
    ("__import__", "is not a quantity"),
    ("min(phi1) ^ x", "plain number after '^'"),
    ("clamp_force[9xin]", "is not a pipe size"),
])
def test_bad_expressions_are_refused_in_one_line(text, message):
    with pytest.raises(InputError, match=re.escape(message)) as exc:
        parse_custom("m", text)
    assert "\n" not in str(exc.value)


def test_taken_names_are_refused(design):
    for m in ["swing=min(phi1)", "l1=min(phi1)", "a=min(phi1)", "1a=min(phi1)"]:
        with pytest.raises(InputError):
            plan(design, "master", ["l1=0.10:0.14:2"], metrics=["a=max(phi1)", m])


def test_quantities_agree_with_the_study_and_the_public_api(design):
    h = design.hand("master")
    s0, s1 = h.stroke
    p, c = _sweep(design, ["swing", "peak_force", "natural_frequency", "clamp_force",
                           f"sw=abs(at(phi1, s={s1!r}) - at(phi1, s={s0!r}))",
                           "f=max(abs(force))", "w=min(omega_h)", "cf=clamp_force[5in] / 1 kN",
                           "ok=min(transmission_angle) > 60 and swing > 20", "ta=min(transmission_angle)",
                           "r=range(s)", "m=mean(s)"], pipes="5in", points=401)
    ok = c["assembles"]
    assert ok.all()
    np.testing.assert_allclose(c["sw_deg"], c["swing_deg"], rtol=1e-12)
    np.testing.assert_allclose(c["f_N"], c["peak_force_N"], rtol=1e-12)
    # the grid's least omega_h is at least the refined one, and close to it
    w_ref = 2 * math.pi * c["natural_frequency_Hz"]
    assert np.all(c["w_rad_s"] >= w_ref * (1 - 1e-12)) and np.all(c["w_rad_s"] <= w_ref * (1 + 1e-5))
    np.testing.assert_allclose(c["cf"], c["clamp_force_N[5in]"] / 1e3, rtol=1e-15)
    np.testing.assert_array_equal(c["ok"], ((c["ta_deg"] > 60) & (c["swing_deg"] > 20)).astype(float))
    np.testing.assert_allclose(c["r_m"], s1 - s0, rtol=1e-12)
    np.testing.assert_allclose(c["m_m"], (s0 + s1) / 2, rtol=1e-12)


def test_transmission_angle_and_mechanical_advantage_match_hand_quality(design):
    """The base design's row against pipeclamp.contact.quality (the hands command's figures)."""
    h = design.hand("master")
    p, c = _sweep(design, ["ta=min(transmission_angle)", "tx=max(transmission_angle)", "ma=min(mechanical_advantage)",
                           "mx=max(mechanical_advantage)"], vary=("l1=0.12:0.12:1",), points=201)
    q = quality(h, 201)
    assert abs(c["ta_deg"][0] - np.min(q.transmission_angle)) < 1e-9
    assert abs(c["tx_deg"][0] - np.max(q.transmission_angle)) < 1e-9
    assert abs(c["ma"][0] - np.nanmin(q.mechanical_advantage)) < 1e-9 * np.nanmax(q.mechanical_advantage)
    assert abs(c["mx"][0] - np.nanmax(q.mechanical_advantage)) < 1e-9 * np.nanmax(q.mechanical_advantage)


def test_at_outside_the_stroke_has_no_value_and_says_why(design):
    p, c = _sweep(design, ["x=at(phi1, s=5)"], vary=("l1=0.10:0.14:2",))
    assert np.isnan(c["x_deg"]).all()
    assert all("x: s = 5 m is outside the stroke" in n for n in c["notes"])


def test_a_constraint_reads_a_metric_of_your_own(design):
    p, c = _sweep(design, ["ta=min(transmission_angle)"], constraints=["ta >= 65"])
    np.testing.assert_array_equal(c["feasible"], c["ta_deg"] >= 65)


@pytest.mark.slow
def test_synthesize_builds_a_metric_of_your_own_as_a_casadi_expression(design):
    """The least transmission angle written as one's own metric, and swing as at(...) differences: the
    same optimum as the study's own metrics (their expressions are derived independently)."""
    from pipeclamp.study.synthesize import synthesize

    h = design.hand("master")
    s0, s1 = h.stroke
    vary = ["l1=0.10:0.14:5", "l2=0.18:0.22:5"]
    own = plan(design, "master", vary, metrics=["ta=min(transmission_angle)",
                                                 f"sw=abs(at(phi1, s={s1!r}) - at(phi1, s={s0!r}))"],
               constraints=["sw >= 20"])
    own.sense = -1
    mine = synthesize(own, "ta", starts=2)
    ref = synthesize(plan(design, "master", vary, metrics=["min_transmission_angle"], constraints=["swing >= 20"]),
                     "min_transmission_angle", starts=2)
    assert mine.improved and ref.improved
    assert mine.value == pytest.approx(ref.value, rel=1e-7)
    assert mine.columns["sw_deg"] >= 20 - 1e-9


def test_pareto_takes_a_metric_of_your_own_by_name(design, tmp_path):
    from pipeclamp.study.pareto import pareto, front
    from pipeclamp.study.results import read, write
    from pipeclamp.study.sweep import metadata

    p, c = _sweep(design, ["ta=min(transmission_angle)", "swing"], vary=("l1=0.10:0.14:4", "l2=0.18:0.22:4"))
    write(c, tmp_path / "r.parquet", metadata(p))
    cols, meta = read(tmp_path / "r.parquet")
    idx, names, signs = pareto(cols, maximize=["ta", "swing"], meta=meta)
    assert names == ["ta_deg", "swing_deg"]
    ok = np.asarray(cols["assembles"], dtype=bool)
    vals = -np.column_stack([cols["ta_deg"], cols["swing_deg"]])[ok]
    assert list(idx) == list(np.nonzero(ok)[0][front(vals)])
