"""The design as a Python object: written back as a design file, derived into new designs, shown at the prompt."""

import math

import numpy as np
import pytest

import pipeclamp
from pipeclamp.design import BUILTIN_LOOPS, parse_design
from pipeclamp.errors import DesignError, InputError

from conftest import ROOT


@pytest.mark.parametrize("path", [None, ROOT / "examples" / "swing_cylinder.toml"])
def test_to_toml_reads_back_to_the_same_hands(path):
    d = pipeclamp.load_design(path)
    back = parse_design(d.to_toml(), "back.toml")
    assert list(back.hands) == list(d.hands)
    for h in d:
        assert back.hand(h.name).digest == h.digest
        assert back.hand(h.name).to_table() == h.to_table()
    assert back.hydraulics == d.hydraulics and back.friction == d.friction
    assert parse_design(back.to_toml()).to_toml() == back.to_toml()


def test_with_hand_changes_one_field_and_solves_the_start_angles_again(design):
    new = design.with_hand("master", l1=0.125)
    h, old = new.hand("master"), design.hand("master")
    assert h.geometry["l1"] == 0.125 and h.geometry["l2"] == old.geometry["l2"]
    assert h.branch == old.branch
    # the start angles close the loop at the stroke start (an independent check of the residual)
    rx, ry = h.loop.residual(*h.start_angles, h.stroke[0], h.geometry)
    assert abs(rx) < 1e-12 and abs(ry) < 1e-12
    assert abs(h.p1_start_deg - old.p1_start_deg) > 0.1  # they did change
    # the other hands are the same hands (of a design of another name)
    assert new.hand("positioning") == design.hand("positioning")
    assert new.hand("positioning").digest == design.hand("positioning").digest
    assert new.hand("positioning").design == new.name != design.name
    assert new.digest != design.digest and "l1=0.125" in new.source
    s = np.linspace(*h.stroke, 5)
    assert np.all(np.isfinite(h.state(s, sdot=0.01).force))


def test_with_hand_tables_stroke_and_explicit_angles(design):
    new = design.with_hand("positioning", cylinder={"bore": 0.07}, stroke=(0.2, 0.235))
    h = new.hand("positioning")
    assert h.cylinder.bore == 0.07 and h.cylinder.rod == design.hand("positioning").cylinder.rod
    assert h.stroke == (0.2, 0.235)
    same = design.with_hand("master", m_rod=6.0, p1_start=85.649, p2_start=-17.354)
    assert same.hand("master").p1_start_deg == 85.649 and same.hand("master").m_rod == 6.0


@pytest.mark.parametrize("changes, pattern", [
    ({"l1": -0.1}, r"hands\.master\.l1: must be >= 1e-06 m"),
    ({"mass": 3.0}, r"hands\.master: unknown field 'mass'"),
    ({"l2": 0.01}, r"hands\.master: with these changes the loop does not close|does not close"),
    ({"p1_start": 10.0, "p2_start": 0.0}, r"matches no assembly branch"),
])
def test_with_hand_validates_like_a_design_file(design, changes, pattern):
    with pytest.raises(DesignError, match=pattern):
        design.with_hand("master", **changes)


def test_reprs_are_short(design):
    assert repr(design) == "Design('<reference design>', hands: master, positioning, adjusting)"
    assert repr(design.hand("master")) == "Hand('master', loop eq1, stroke [0.2, 0.2416] m, l1=0.12 m, l2=0.2 m, l3=0.06 m)"
    assert len(repr(BUILTIN_LOOPS["eq3"])) < 80
    assert all(math.isfinite(x) for x in design.hand("adjusting").start_angles)


def test_a_design_has_a_short_name(design, tmp_path):
    assert design.name == "reference" and all(h.design == "reference" for h in design)
    path = tmp_path / "long arm.toml"
    path.write_text(design.with_hand("master", l1=0.125).to_toml())
    d = pipeclamp.load_design(path)
    assert d.name == "long arm" and d.hand("master").design == "long arm"
    assert parse_design(d.to_toml()).name == "design"
    r = d.renamed("B")
    assert r.name == "B" and {h.design for h in r} == {"B"} and r.hand("master") == d.hand("master")
    with pytest.raises(InputError, match="name: give a non-empty name"):
        d.renamed("  ")
    with pytest.raises(InputError, match="name: expected a string"):
        d.renamed(3)


def test_a_hand_pickles_to_an_equal_hand_that_evaluates_alike(design):
    import pickle

    for h in design:
        back = pickle.loads(pickle.dumps(h))
        assert back == h and back.digest == h.digest and back.design == h.design and back.friction == h.friction
        assert type(back.geometry) is type(h.geometry)
        with pytest.raises(TypeError):
            back.geometry["l1"] = 1.0  # read-only again
        s = np.linspace(*h.stroke, 7)
        assert np.array_equal(back.state(s, 0.013).force, h.state(s, 0.013).force)


def test_results_carry_the_hand_itself(design):
    from pipeclamp.simulate import simulate

    hand = design.hand("positioning")
    run = simulate(hand, "table1-smooth")
    assert run.hand is hand and run.summary()["hand"] == "positioning"


def test_with_hand_a_claw_of_another_kind_replaces_the_whole_claw(design):
    pad = design.with_hand("adjusting", claw={"kind": "pad", "point": [0.03, 0.26], "radius": 0.05}).hand("adjusting")
    assert pad.claw.kind == "pad" and pad.claw.bisector_deg is None and pad.claw.radius == 0.05
    master = design.hand("master")
    v = design.with_hand("master", claw={"kind": "v_block", "half_angle": 55.0}).hand("master")
    assert v.claw.half_angle_deg == 55.0 and v.claw.bisector_deg == master.claw.bisector_deg  # same kind: merged
    with pytest.raises(DesignError, match="claw"):
        design.with_hand("master", claw={"kind": "roller", "point": [0.2, -0.2]})  # a roller needs its radius
