"""Every kind of figure, rendered and inspected: its size and shape, the number of panels, an x and a
y label with a unit on every axis and one quantity per axis, every trace in its axis' legend, traces
that coincide told apart, titles that say what was run, limits drawn and marked where they bind."""

import re
import struct
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp.contact.plots import clamp_chart, quality_plot
from pipeclamp.drive.control import track, track_profile
from pipeclamp.drive.plots import plot_drive
from pipeclamp.drive.run import simulate_valve
from pipeclamp.errors import InputError
from pipeclamp.optimize.plots import plot_move, plot_sequence
from pipeclamp.plots import DPI, plot_runs, save_figure
from pipeclamp.simulate import simulate, simulate_cycle, simulate_forward
from pipeclamp import optimize

UNIT = re.compile(r"\(([^()]+)\)\s*$")


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def lines_of(ax):
    """The drawn traces of an axis (data lines and limit lines; not the grid)."""
    return [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]


def check(fig, panels: int):
    """What every figure must be; returns its axes."""
    w, h = fig.get_size_inches()
    assert 8 <= w <= 14 and 3.5 <= h <= 15, (w, h)  # reads on a laptop, in a report
    assert 0.7 <= w / h <= 3.0, (w, h)  # a grid, not a strip
    axes = fig.get_axes()
    assert len(axes) == panels
    for ax in axes:
        xl, yl = ax.get_xlabel(), ax.get_ylabel()
        assert UNIT.search(xl), xl
        assert UNIT.search(yl), yl
        assert ";" not in yl and yl.count("(") == 1, yl  # one quantity per axis
        assert ax.get_title(), "every panel says what it shows"
        drawn = lines_of(ax)
        # a line without a label is only a further piece of a labelled trace (drawn alike)
        look = {_look(ln) for ln in drawn}
        unlabelled = [ln for ln in ax.get_lines() if ln.get_label().startswith("_") and len(ln.get_xdata())
                      and _look(ln) not in look]
        assert not unlabelled, [ln.get_label() for ln in unlabelled]
        legend = ax.get_legend()
        assert legend is not None, ax.get_title()
        names = [t.get_text() for t in legend.get_texts()]
        for ln in drawn:
            assert ln.get_label() in names, (ax.get_title(), ln.get_label())
        # coinciding traces: no two traces of a panel drawn alike
        looks = [_look(ln) for ln in drawn if len(ln.get_xdata())]
        assert len(set(looks)) == len(looks), ax.get_title()
    assert fig._suptitle is not None and fig._suptitle.get_text()
    return axes


def _look(ln):
    return ln.get_color(), ln.get_linestyle(), ln.get_marker(), ln.get_linewidth()


def title(fig):
    return fig._suptitle.get_text()


def panel(fig, words):
    hits = [ax for ax in fig.get_axes() if words in ax.get_title()]
    assert len(hits) == 1, words
    return hits[0]


@pytest.mark.slow
def test_one_hand_is_a_grid_with_every_quantity_on_its_own_axis(design, tmp_path):
    run = simulate(design.hand("master"), "table1-smooth", moment=1.5)
    fig = plot_runs([run])
    check(fig, 8)
    t = title(fig)
    for fact in ("hand master", "profile table1-smooth", "equivalent model", "moment 1.5 N*m", "design reference"):
        assert fact in t, t
    # the angular acceleration is drawn, and in the legend (it used to be missing)
    ax = panel(fig, "angular acceleration (Figs. 8a")
    assert {ln.get_label() for ln in lines_of(ax)} == {"arm d2phi1/dt2", "coupler d2phi2/dt2"}
    np.testing.assert_array_equal(lines_of(ax)[0].get_ydata(), run.ddphi1)
    # velocity in its own panel at its own scale (not flattened beside an acceleration)
    ax = panel(fig, "piston velocity")
    np.testing.assert_allclose(lines_of(ax)[0].get_ydata(), run.sdot * 1e3)
    assert "mm/s" in ax.get_ylabel()
    p = plot_runs([run], tmp_path / "one.png")
    assert p == tmp_path / "one.png"
    w, h = png_size(p)
    fw, fh = fig.get_size_inches()
    assert (w, h) == (round(fw * DPI), round(fh * DPI))
    w3, h3 = png_size(plot_runs([run], tmp_path / "one300.png", dpi=300))
    assert abs(w3 - 3 * w) <= 3 and abs(h3 - 3 * h) <= 3


def test_multibody_reactions_that_coincide_are_told_apart(design):
    run = simulate(design.hand("master"), "table1-smooth", "multibody")
    fig = plot_runs([run])
    check(fig, 9)
    assert "multibody model, joint friction" in title(fig)
    ax = panel(fig, "joint reactions")
    drawn = lines_of(ax)
    assert [ln.get_label() for ln in drawn] == ["pivot", "arm-coupler", "coupler-rod", "rod-guide"]
    # pivot, arm-coupler and coupler-rod nearly coincide: each its own line style and marker,
    # the markers at staggered samples so they do not hide one another
    assert len({ln.get_linestyle() for ln in drawn}) == 4 and len({ln.get_marker() for ln in drawn}) == 4
    starts = {ln.get_markevery()[0] for ln in drawn}
    assert len(starts) == 4


def test_the_cycle_shares_panels_and_names_each_hand(design):
    runs = simulate_cycle(design, "table1-smooth")
    fig = plot_runs(runs)
    check(fig, 8)
    assert "hand" not in title(fig).split("|")[0] and "profile table1-smooth" in title(fig)
    names = [ln.get_label() for ln in lines_of(panel(fig, "driving force"))]
    assert names == ["positioning", "adjusting", "master"]


def test_two_designs_are_labelled_by_design(design):
    other = design.with_hand("master", l1=0.125).renamed("long arm")
    runs = [simulate(d.hand("master"), "table1-smooth") for d in (design, other)]
    fig = plot_runs(runs)
    check(fig, 8)
    assert "design" not in title(fig)
    names = [ln.get_label() for ln in lines_of(panel(fig, "driving force"))]
    assert names == ["reference", "long arm"]
    # the two traces of s coincide: the first is drawn wider, so the second leaves it visible
    a, b = lines_of(panel(fig, "piston displacement"))
    np.testing.assert_array_equal(a.get_ydata(), b.get_ydata())
    assert a.get_linewidth() > b.get_linewidth() and a.get_zorder() <= b.get_zorder()
    # two designs of one name (from text): told apart by the hand's digest
    same = [simulate(d.hand("master"), "table1") for d in (design.renamed("x"), other.renamed("x"))]
    labels = [ln.get_label() for ln in lines_of(panel(plot_runs(same), "driving force"))]
    assert len(set(labels)) == 2 and all(lb.startswith("x (") for lb in labels)


def test_a_design_name_is_shown_literally(design):
    odd = design.renamed("cost $5 \\alpha_{x} ^ 2")
    fig = plot_runs([simulate(odd.hand("master"), "table1")])
    assert r"cost \$5" in title(fig)
    fig.canvas.draw()  # renders: no mathematics parsed from a name
    with pytest.raises(InputError, match="name"):
        design.renamed("two\nlines")


@pytest.mark.slow
def test_a_pipe_and_a_forward_run(design):
    run = simulate_forward(design.hand("master"), 2000.0, 0.6, pipe="5in")
    fig = plot_runs([run])
    check(fig, 9)
    assert "pipe 5in" in title(fig) and "forward under a force" in title(fig)
    ax = panel(fig, "clamping force")
    np.testing.assert_array_equal(lines_of(ax)[0].get_ydata(), run.clamp_force)


def _limit_names(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_a_minimum_time_move_draws_every_limit_and_where_it_binds(design):
    move = design.hand("positioning").optimize("time", force_max=20.0, force_min=-20.0, accel_max=0.5)
    assert [p["limit"] for p in move.phases] == ["accel_max", "speed_max", "accel_max"]
    fig = plot_move(move)
    check(fig, 8)
    assert "minimum-time move" in title(fig) and "hand positioning" in title(fig)
    names = _limit_names(panel(fig, "driving force"))
    assert any(n.startswith("force_max = 20 N") for n in names) and any(n.startswith("force_min = -20 N") for n in names)
    assert not any("force_max binds" in n for n in names)
    names = _limit_names(panel(fig, "piston velocity"))
    assert any(n.startswith("speed_max = ") for n in names) and any(n.startswith("speed_min = ") for n in names)
    assert "speed_max binds" in names
    ax = panel(fig, "piston acceleration")
    names = _limit_names(ax)
    assert any(n.startswith("accel_max = 0.5 m/s^2") for n in names)
    assert any(n.startswith("accel_max = -0.5 m/s^2") for n in names)
    assert names.count("accel_max binds") == 1
    marks = [ln for ln in ax.get_lines() if ln.get_linestyle() in ("None", "none", "")]
    ys = np.concatenate([ln.get_ydata() for ln in marks])
    assert ys.min() == pytest.approx(-0.5, rel=3e-3) and ys.max() == pytest.approx(0.5, rel=3e-3)
    # the marks are where the phases say the limits bind
    xs = np.concatenate([ln.get_xdata() for ln in marks])
    acc, _, dec = move.phases
    assert np.all((xs <= acc["end"] + 1e-9) | (xs >= dec["start"] - 1e-9))


def test_a_far_limit_does_not_squash_the_trace(design):
    move = design.hand("master").optimize("jerk", duration=6.0, jerk_max=0.5)
    fig = plot_move(move)
    check(fig, 9)
    ax = panel(fig, "driving force")
    f = lines_of(ax)[0].get_ydata()
    lo, hi = ax.get_ylim()
    assert hi - lo < 3 * (f.max() - f.min())  # the force limits (about 1e5 N) are off scale
    assert any("force_max" in n and "above, off scale" in n for n in _limit_names(ax))
    ax = panel(fig, "piston jerk")
    assert "m/s^3" in ax.get_ylabel()
    assert any(n.startswith("jerk_max = 0.5 m/s^3") for n in _limit_names(ax))
    j = lines_of(ax)[0].get_ydata()
    assert np.max(np.abs(j)) <= 0.5 * (1 + 1e-6) and np.allclose(np.unique(np.round(j, 12)).size, np.unique(np.round(move.jerk, 12)).size)


def test_the_sequence_on_one_time_axis(design):
    seq = optimize.sequence(design)
    fig = plot_sequence(seq)
    check(fig, 8)
    assert "cycle time" in title(fig)
    ends = [ln.get_xdata()[-1] for ln in lines_of(panel(fig, "piston displacement"))]
    assert ends[-1] == pytest.approx(seq.cycle_time, rel=1e-9)


def test_drive_runs(design):
    h = design.hand("master")
    run = track(h, track_profile(h, "table1-smooth"))
    fig = plot_drive(run)
    check(fig, 7)
    assert "hydraulic drive" in title(fig) and "design reference" in title(fig)
    ax = panel(fig, "tracking error")
    np.testing.assert_allclose(lines_of(ax)[0].get_ydata(), run.columns()["tracking_error"] * 1e3)
    fig = plot_drive(simulate_valve(h, 0.5, pipe="5in"))
    check(fig, 7)
    assert "pipe 5in" in title(fig)


def test_contact_charts(design):
    hands = [h for h in design if h.claw is not None]
    check(clamp_chart(hands, points=9), 2)
    check(quality_plot(list(design)), 3)


def test_bad_figure_arguments(design, tmp_path):
    run = simulate(design.hand("master"), "table1")
    with pytest.raises(InputError, match="--dpi: must be a whole number from 50 to 600"):
        plot_runs([run], tmp_path / "a.png", dpi=1000)
    with pytest.raises(InputError, match="extension"):
        plot_runs([run], tmp_path / "a.jpg")
    with pytest.raises(InputError, match="at least one run"):
        plot_runs([])
    with pytest.raises(InputError, match="infeasible"):
        plot_move(design.hand("master").optimize("time", moment=50.0, force_max=1.0, force_min=-1.0))
    with pytest.raises(InputError, match="--dpi"):
        save_figure(plot_runs([run]), tmp_path / "b.png", dpi=0)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args", [
    ["simulate", "master", "--dpi", "300"],
    ["simulate", "master", "--plot", "x.png", "--dpi", "20"],
    ["hands", "--plot", "x.png", "--dpi", "99.5"],
])
def test_cli_dpi_errors(args, tmp_path):
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2 and "--dpi" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) <= 2
    assert not (tmp_path / "x.png").exists()


@pytest.mark.slow
def test_cli_writes_the_figure_at_the_dpi(tmp_path):
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "optimize", "master", "--plot", "m.png", "--dpi", "60"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    w, h = png_size(tmp_path / "m.png")
    assert 700 <= w <= 900
