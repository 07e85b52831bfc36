"""pipeclamp draw: the joints drawn equal the loop's solution; an animation's frames and size."""

import math

import numpy as np
import pytest

from pipeclamp.cli import main
from pipeclamp.design import load_design
from pipeclamp.mechanism_view.figure import draw_hand, joints_from_figure
from pipeclamp.mechanism_view.pose import mirror

DESIGN = load_design()


def _circle_intersections(c0, r0, c1, r1):
    """Both intersections of two circles (plain geometry, independent of the loop code)."""
    dx, dy = c1[0] - c0[0], c1[1] - c0[1]
    d = math.hypot(dx, dy)
    a = (r0 * r0 - r1 * r1 + d * d) / (2 * d)
    h = math.sqrt(max(r0 * r0 - a * a, 0.0))
    mx, my = c0[0] + a * dx / d, c0[1] + a * dy / d
    return [(mx - h * dy / d, my + h * dx / d), (mx + h * dy / d, my - h * dx / d)]


def _paper_solution(hand, s):
    """Pivot, tip and pin of claw 1 from the paper's loop equations (2) and (4) by circle intersection."""
    l1, l2, l3 = (hand.geometry[k] for k in ("l1", "l2", "l3"))
    if hand.loop.name == "eq1":  # O = 0, A = l1 (cos p1, sin p1), B = (s, l3)
        pivot, pin = (0.0, 0.0), (s, l3)
    else:  # Q = (0, l3), X = (l1 cos p1, l3 - l1 sin p1), P = (s, 0)
        pivot, pin = (0.0, l3), (s, 0.0)
    return pivot, _circle_intersections(pivot, l1, pin, l2), pin


@pytest.mark.parametrize("name, units", [("master", "m"), *(pytest.param(n, u, marks=pytest.mark.slow) for n, u in (
    ("positioning", "m"), ("adjusting", "m"), ("master", "mm"), ("positioning", "mm"), ("adjusting", "mm")))])
def test_drawn_joints_equal_the_loop_solution(name, units):
    hand = DESIGN.hand(name)
    for frac in (0.0, 0.37, 1.0):
        s = hand.stroke[0] + frac * (hand.stroke[1] - hand.stroke[0])
        fig, ps = draw_hand(hand, s, "5in", units=units)
        drawn = joints_from_figure(fig, units)
        pivot, tips, pin = _paper_solution(hand, s)
        c1 = drawn["claw1"]
        tip = min(tips, key=lambda p: math.dist(p, c1["tip"]))
        for got, want in ((c1["pivot"], pivot), (c1["tip"], tip), (c1["pin"], pin)):
            assert math.dist(got, want) <= 1e-12, (name, s, got, want)
        # the branch: the design's start angle at the stroke start
        if frac == 0.0:
            p1 = math.degrees(math.atan2(tip[1] - pivot[1], tip[0] - pivot[0]))
            want_p1 = hand.p1_start_deg if hand.loop.name == "eq1" else -hand.p1_start_deg
            assert abs((p1 - want_p1 + 180) % 360 - 180) < 1e-3  # the design gives the angles to 1e-3 deg
        # claw 2: the mirror image about the rod pin's line (through the pin, along the rod's axis)
        e = (1.0, 0.0)
        c2 = drawn["claw2"]
        for key in ("pivot", "tip"):
            assert math.dist(c2[key], mirror(c1[key], pin, e)) <= 1e-12
        assert math.dist(c2["pin"], pin) <= 1e-12
        # the links drawn as lines end on the joints
        links = drawn["_links"]
        assert np.max(np.abs(links["claw1:arm"] - np.array([pivot, tip]))) <= 1e-12
        assert np.max(np.abs(links["claw2:coupler"] - np.array([c2["tip"], pin]))) <= 1e-12


def test_the_pipe_and_the_contact_point_at_contact():
    hand = DESIGN.hand("master")
    ct = hand.contact("5in")
    fig, ps = draw_hand(hand, ct.s_contact, "5in")
    art = {a.get_gid(): a for a in fig.axes[0].get_children() if a.get_gid()}
    assert art["pipe"].get_radius() == pytest.approx(ct.pipe.radius, abs=1e-15)
    # the contact point drawn lies on the pipe's circle (the face touches it there)
    cp = ps.claws[0].contact_point
    assert abs(math.dist(cp, hand.pipe_center) - ct.pipe.radius) <= 1e-9
    active = [f for f in ct.faces if f["active"]][0]
    assert math.dist(cp, active["point"]) <= 1e-9


@pytest.mark.slow
def test_draw_writes_a_figure(tmp_path, capsys):
    f = tmp_path / "m.svg"
    assert main(["draw", "master", "--s", "0.21", "--pipe", "5in", "--plot", str(f), "--dimensions", "--units", "mm"]) == 0
    assert f.stat().st_size > 1000 and "wrote" in capsys.readouterr().out


@pytest.mark.parametrize("argv, text", [
    (["--s", "0.5"], "--s: must be a number in the stroke"),
    (["--animate", "x.mp4"], "ffmpeg"),
    (["--speed", "0.1"], "--speed: only with --animate"),
    (["--dimensions"], "only with --plot"),
])
def test_draw_bad_input_is_one_line(argv, text, capsys, monkeypatch):
    if "x.mp4" in argv:
        from matplotlib import animation

        monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    assert main(["draw", "master", *argv]) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_animation_frames_and_size(tmp_path):
    from PIL import Image

    from pipeclamp.mechanism_view.animate import animate_stroke

    f = tmp_path / "m.gif"
    info = animate_stroke(DESIGN.hand("adjusting"), f, pipe="5in", duration=0.3, speed=0.5, fps=10, dpi=30)
    # 0.3 s at half speed is 0.6 s of video: frames at 0, 0.1, ..., 0.6 s
    assert info["frames"] == 7
    with Image.open(f) as im:
        assert im.n_frames == 7
        assert im.size == (info["width_px"], info["height_px"]) == (210, 180)


@pytest.mark.slow
def test_simulate_animates_the_run(tmp_path, capsys):
    from PIL import Image

    from pipeclamp.simulate import make_profile, simulate

    f = tmp_path / "p.gif"
    assert main(["simulate", "positioning", "--animate", str(f), "--fps", "4", "--animate-dpi", "20", "--speed", "2"]) == 0
    assert f"wrote {f}" in capsys.readouterr().out
    hand = DESIGN.hand("positioning")
    run = simulate(hand, make_profile(hand, "table1", 1e-3, 0.05))
    frames = math.floor(float(run.t[-1]) * 4 / 2 * (1 + 1e-12)) + 1
    with Image.open(f) as im:
        assert im.n_frames == frames and im.size == (140, 120)


@pytest.mark.slow
def test_optimize_animates_the_move(tmp_path, capsys):
    from PIL import Image

    f = tmp_path / "o.gif"
    assert main(["optimize", "positioning", "--animate", str(f), "--fps", "5", "--animate-dpi", "20"]) == 0
    assert f"wrote {f}" in capsys.readouterr().out
    res = DESIGN.hand("positioning").optimize("time")
    with Image.open(f) as im:
        assert im.n_frames == math.floor(float(res.t[-1]) * 5 * (1 + 1e-12)) + 1 and im.size == (140, 120)
