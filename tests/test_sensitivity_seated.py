"""sensitivity --local of the seated clamp (clamp_force_seated, and clamp_force_seated[SIZE] in a
metric of your own): the exact derivative (the seat's stroke and shift by the implicit function
theorem, the faces' split) against central differences of the study's own clamp_force_seated."""

import pytest

import pipeclamp
from pipeclamp.cli import main
from pipeclamp.study.fields import hand_fields
from pipeclamp.study.sensitivity import local
from pipeclamp.study.sweep import plan, sweep

#: The central difference's step relative to the field (rounding of the seat's solve below it).
STEP = 1e-5


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


def central(design, hand, metric, column, name, pipes):
    v = hand_fields(design, hand)[name].value
    h = STEP * abs(v)
    c = sweep(plan(design, hand, [f"{name}={v - h!r}:{v + h!r}:2"], metrics=[metric], pipes=pipes))[column]
    return (c[1] - c[0]) / (2 * h)


@pytest.mark.parametrize("hand,pipes,names", [
    ("master", "4-1/2in", ["l1", "l3", "claw.point.0"]),
    ("master", "5in,4-1/2in", ["l2", "hydraulics.supply_pressure"]),
    ("adjusting", "5in", ["l1", "l3", "cylinder.bore", "claw.point.1"]),
])
def test_against_central_differences(design, hand, pipes, names):
    r = local(design, hand, "clamp_force_seated", names, pipes=pipes)
    assert r["metric"] == "clamp_force_seated_N" and abs(r["value"] - r["expected"]) <= 1e-9 * r["expected"]
    for n in names:
        fd = central(design, hand, "clamp_force_seated", "clamp_force_seated_N", n, pipes)
        assert abs(r["derivatives"][n] - fd) <= 1e-6 * abs(fd), (n, r["derivatives"][n], fd)


def test_own_metric_and_the_hand(design):
    names = ["l1", "l2"]
    own = local(design, "master", "x=clamp_force_seated[4-1/2in] - clamp_force[4-1/2in]", names)
    assert own["metric"] == "x_N"
    for n in names:
        fd = central(design, "master", "x=clamp_force_seated[4-1/2in] - clamp_force[4-1/2in]", "x_N", n, ())
        assert abs(own["derivatives"][n] - fd) <= 1e-6 * abs(fd), n
    got = design.hand("adjusting").sensitivities("clamp_force_seated", ["l1"], pipes=["5in"])
    assert got["l1"] == local(design, "adjusting", "clamp_force_seated", ["l1"], pipes="5in")["derivatives"]["l1"]


def test_cli(capsys):
    assert main(["sensitivity", "master", "--local", "--metric", "clamp_force_seated", "--pipes", "4-1/2in",
                 "--vary", "l1"]) == 0
    out = capsys.readouterr().out
    assert "clamp_force_seated_N = 58.5" in out and "d/dl1" in out
