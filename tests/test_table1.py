"""The Table 1 consistency check on designs other than the reference."""

import pytest

from pipeclamp.design import parse_design
from pipeclamp.table1 import check_design, check_hand

from conftest import replace_in_reference


def test_consistent_positioning_when_retract_time_fits():
    # 133 mm/s for 0.3008 s would bring the rod back; printed to 0.01 s that is 0.30 s
    text = replace_in_reference("retract_speed = 0.13300, retract_time = 0.28", "retract_speed = 0.13300, retract_time = 0.30")
    c = {x.hand: x for x in check_design(parse_design(text))}["positioning"]
    assert c.returns_to_start
    assert c.difference == pytest.approx(0.0399 - 0.04, abs=1e-12)


def test_overshoot_is_reported():
    text = replace_in_reference("retract_speed = 0.01630, retract_time = 2.55", "retract_speed = 0.01630, retract_time = 2.80")
    c = {x.hand: x for x in check_design(parse_design(text))}["master"]
    assert not c.returns_to_start and "past its start" in c.statement


def test_extension_longer_than_stroke():
    text = replace_in_reference("extend_speed = 0.08000, extend_time = 0.50", "extend_speed = 0.08000, extend_time = 0.60")
    c = {x.hand: x for x in check_design(parse_design(text))}["positioning"]
    assert not c.fits_stroke and "does not fit" in c.statement


def test_flow_ratio_master(design):
    c = check_hand(design.hand("master"))
    assert c.flow_ratio == pytest.approx(1.0, abs=2e-4)
