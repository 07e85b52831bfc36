"""Parsing of the linear expressions used for loop lengths and angles."""

import math

import pytest

from pipeclamp.errors import DesignError
from pipeclamp.loop import parse_linear


@pytest.mark.parametrize(
    "text, coef, const",
    [
        ("p1", {"p1": 1.0}, 0.0),
        ("-p1 + pi/2", {"p1": -1.0}, math.pi / 2),
        ("s + 0.5*l0", {"s": 1.0, "l0": 0.5}, 0.0),
        ("2*l1/4 - 3", {"l1": 0.5}, -3.0),
        ("pi", {}, math.pi),
        (0, {}, 0.0),
        ("p1 - p1", {}, 0.0),
        ("-3*pi/2 + p2 - 2*p1", {"p2": 1.0, "p1": -2.0}, -3 * math.pi / 2),
    ],
)
def test_parses(text, coef, const):
    e = parse_linear(text, "f")
    assert dict(e.coef) == coef
    assert e.const == pytest.approx(const, abs=1e-15)


@pytest.mark.parametrize("text", ["-(p1)", "p1 p2", "p1*p2", "p1 +", "1/p1", "", "p1 / 0", "p1 ^ 2", True, [1]])
def test_rejects(text):
    with pytest.raises(DesignError, match=r"^f"):
        parse_linear(text, "f")


def test_evaluate():
    e = parse_linear("2*l1 - s + pi", "f")
    assert e.evaluate({"l1": 0.5, "s": 0.25}) == pytest.approx(1.0 - 0.25 + math.pi)
