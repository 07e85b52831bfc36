"""Every kind of figure the project makes, built from small inputs and inspected as a reviewer would:
rendered, then checked for what can go wrong in a report: an offset or scientific notation on an
axis, an empty axis, a legend smaller than 7.5 pt or with one entry, text under 7 pt, a colour
outside the palette, an axis label without its unit (or ``(1)`` for a dimensionless one), a figure
wider than the page; and for each figure what its issue asked (the hydraulic move's title and
limits, lower limits by their own names, a flat trace on an axis around its value, "against s"
panels per hand, a zoom on the valve step's ringing, the clamp chart's sizes named above it)."""

import re
import struct

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.text import Text

import pipeclamp.figstyle as fs
from pipeclamp import optimize
from pipeclamp.cli import main
from pipeclamp.contact import vessel as V
from pipeclamp.contact.plots import clamp_chart, clamp_pipe_plot, quality_plot, sea_state_plot, stroke_plot
from pipeclamp.drive.control import track, track_profile
from pipeclamp.drive.plots import plot_drive
from pipeclamp.drive.run import simulate_valve
from pipeclamp.errors import InputError
from pipeclamp.optimize.plots import plot_move, plot_sequence
from pipeclamp.plots import DPI, plot_runs, save_figure
from pipeclamp.simulate import simulate, simulate_cycle, simulate_forward

UNIT = re.compile(r"\(([^()]+)\)$")
ALLOWED = {c.lower() for c in fs.PALETTE + fs.NEUTRALS}


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def _one_line(text):
    return " ".join(text.split())


def audit(fig):
    """What every figure must be, checked on the rendered figure; returns its panels (no colour bars)."""
    fs.finish(fig)
    FigureCanvasAgg(fig).draw()
    w, h = fig.get_size_inches()
    assert w <= fs.DOUBLE + 1e-9 and h <= 11.0, (w, h)  # a report page
    assert fig._suptitle is not None and fig._suptitle.get_text()
    axes = [ax for ax in fig.get_axes() if ax.get_label() != "<colorbar>"]
    for ax in axes:
        title = _one_line(ax.get_title())
        assert title, "every panel says what it shows"
        assert ax.has_data(), f"an empty panel: {title}"
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == "", (title, axis.get_offset_text().get_text())
            label = _one_line(axis.label.get_text())
            assert UNIT.search(label), (title, label)
            assert "(1)" not in label and label.count(" (") == 1, (title, label)  # the unit once, "-" if none
        for ln in ax.get_lines():
            assert to_hex(ln.get_color()) in ALLOWED, (title, ln.get_label(), ln.get_color())
        for coll in ax.collections:
            if coll.get_array() is None:  # a colour map's points: the second varied field
                for c in coll.get_facecolors():
                    assert to_hex(c) in ALLOWED, (title, to_hex(c))
        legend = ax.get_legend()
        if legend is not None:
            texts = [t.get_text() for t in legend.get_texts()]
            assert len(texts) >= 2 or " = " in texts[0], f"a one-entry legend says nothing: {title}"  # bar a limit
    for legend in [ax.get_legend() for ax in axes if ax.get_legend() is not None] + list(fig.legends):
        assert all(t.get_fontsize() >= fs.LEGEND_FONT for t in legend.get_texts())
    for t in fig.findobj(Text):
        if t.get_visible() and t.get_text().strip():
            assert t.get_fontsize() >= fs.MIN_FONT, (t.get_text(), t.get_fontsize())
    return axes


def title(fig):
    return _one_line(fig._suptitle.get_text())


def panel(fig, words, exact=False):
    hits = [ax for ax in fig.get_axes() if (words == _one_line(ax.get_title()) if exact else words in _one_line(ax.get_title()))]
    assert len(hits) == 1, (words, [ax.get_title() for ax in fig.get_axes()])
    return hits[0]


def legend_names(ax):
    leg = ax.get_legend()
    return [t.get_text().replace("\n", " ") for t in leg.get_texts()] if leg is not None else []


def drawn(ax):
    """The traces of an axis (named, or a run's in a figure legend), not the off-scale marks."""
    return [ln for ln in ax.get_lines() if ln.get_label() != "_off scale"
            and (not ln.get_label().startswith("_") or len(ln.get_xdata()) > 2)]


# ---- the style module --------------------------------------------------------------------------

@pytest.mark.parametrize("n, shape", [(1, (1, 1)), (4, (2, 2)), (7, (4, 2)), (9, (3, 3)), (11, (4, 3))])
def test_a_grid_has_no_empty_cell(n, shape):
    assert fs.grid_shape(n) == shape
    fig, axes = fs.new_figure(panels=n)
    assert len(axes) == n == len(fig.get_axes())
    # the last row's panels widen to fill it: together they span the figure's columns
    rows, cols = shape
    last = [ax.get_subplotspec() for ax in axes[(rows - 1) * cols:]]
    spans = sorted((s.colspan.start, s.colspan.stop) for s in last)
    assert spans[0][0] == 0 and spans[-1][1] == last[0].get_gridspec().ncols
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:]))


def test_a_flat_trace_shows_its_value_without_an_offset():
    fig, (ax,) = fs.new_figure(panels=1, width=fs.SINGLE)
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, 600.0 + 1e-9 * np.sin(40 * t))
    ax.set_xlabel(fs.label("time t", "s"))
    ax.set_ylabel(fs.label("force", "N"))
    ax.set_title("flat")
    fs.suptitle(fig, "a flat trace")
    audit(fig)
    lo, hi = ax.get_ylim()
    assert lo < 600.0 < hi and hi - lo >= 10.0
    ticks = [float(t.get_text().replace("\u2212", "-")) for t in ax.get_yticklabels() if t.get_text()]
    assert ticks and all(540 <= v <= 660 for v in ticks)


def test_units_scale_and_read():
    assert fs.force_scale([120_000.0]) == (1e-3, "kN") and fs.force_scale([600.0]) == (1.0, "N")
    assert fs.pressure_scale(1.6e7) == (1e-6, "MPa")
    assert fs.label("mechanical advantage", "1") == "mechanical advantage (-)"
    assert fs.label("cost $5", "kN") == r"cost \$5 (kN)"
    assert fs.scale_to("L/min") == pytest.approx(6e4)


def test_spikes_run_off_a_scale_that_serves_the_rest():
    t = np.linspace(0.0, 1.0, 1000)
    y = np.sin(2 * np.pi * t)
    y[300:303] = 50.0  # a ramp's spike
    fig, (ax,) = fs.new_figure(panels=1, width=fs.SINGLE)
    ax.plot(t, y)
    assert fs.clip_spikes(ax, [(t, y)], "kN")
    lo, hi = ax.get_ylim()
    assert -1.5 < lo < -1.0 and 1.0 < hi < 2.0  # the sine fills the axis
    assert any("50" in tx.get_text() for tx in ax.texts)  # the peak is noted
    marks = [ln for ln in ax.get_lines() if ln.get_label() == "_off scale"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == pytest.approx(t[300])
    fig, (ax,) = fs.new_figure(panels=1, width=fs.SINGLE)
    assert not fs.clip_spikes(ax, [(t, np.sin(2 * np.pi * t))])  # no spikes: the limits are left alone


# ---- runs, moves, the drive --------------------------------------------------------------------

@pytest.mark.slow
def test_one_run(design, tmp_path):
    run = simulate(design.hand("master"), "table1-smooth", moment=1.5)
    fig = plot_runs([run])
    axes = audit(fig)
    assert len(axes) == 8
    for fact in ("hand master", "profile table1-smooth", "equivalent model", "moment 1.5 N*m", "design reference"):
        assert fact in title(fig), title(fig)
    ax = panel(fig, "angular acceleration (Figs. 8a")
    assert legend_names(ax) == ["arm d2phi1/dt2", "coupler d2phi2/dt2"]
    np.testing.assert_array_equal(drawn(ax)[0].get_ydata(), run.ddphi1)
    ax = panel(fig, "piston velocity")
    np.testing.assert_allclose(drawn(ax)[0].get_ydata(), run.sdot * 1e3)
    assert ax.get_legend() is None  # one trace: its axis label says what it is
    p = plot_runs([run], tmp_path / "one.png")
    w, h = png_size(p)
    fw, fh = fig.get_size_inches()
    assert (w, h) == (round(fw * DPI), round(fh * DPI))


@pytest.mark.slow
def test_vector_figures_are_the_same_bytes_each_time(design, tmp_path):
    run = simulate(design.hand("positioning"), "table1")
    w3, _ = png_size(plot_runs([run], tmp_path / "one300.png", dpi=300))
    w1, _ = png_size(plot_runs([run], tmp_path / "one100.png"))
    assert abs(w3 - 3 * w1) <= 3
    for ext in ("svg", "pdf"):  # each a figure of its own, written once: no date, no random ids
        a = plot_runs([run], tmp_path / f"one.{ext}").read_bytes()
        assert a == plot_runs([run], tmp_path / f"two.{ext}").read_bytes()
    assert (tmp_path / "one.svg").read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "one.pdf").read_bytes()[:4] == b"%PDF"


@pytest.mark.slow
def test_multibody_reactions_each_their_own_look(design):
    run = simulate(design.hand("master"), "table1-smooth", "multibody")
    fig = plot_runs([run])
    audit(fig)
    assert "multibody model, joint friction" in title(fig)
    ax = panel(fig, "joint reactions")
    lines = drawn(ax)
    assert [ln.get_label() for ln in lines] == ["pivot", "arm-coupler", "coupler-rod", "rod-guide"]
    assert len({to_hex(ln.get_color()) for ln in lines}) == 4 and len({ln.get_linestyle() for ln in lines}) == 4
    assert legend_names(ax) == ["pivot", "arm-coupler", "coupler-rod", "rod-guide"]


@pytest.mark.slow
def test_the_cycle_names_each_hand_once_and_draws_against_s_per_hand(design):
    runs = simulate_cycle(design, "table1-smooth")
    fig = plot_runs(runs)
    audit(fig)
    assert "hand" not in title(fig).split("|")[0] and "profile table1-smooth" in title(fig)
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == ["adjusting", "positioning", "master"]
    assert [to_hex(ln.get_color()) for ln in drawn(panel(fig, "driving force"))] == [fs.color(k).lower() for k in range(3)]
    for run in runs:  # each hand's "against s" panel spans that hand's stroke
        ax = panel(fig, f"angular velocity against s, hand {run.hand.name}")
        lo, hi = ax.get_xlim()
        s0, s1 = run.s.min() * 1e3, run.s.max() * 1e3
        assert lo <= s0 and hi >= s1 and (hi - lo) <= 1.2 * (s1 - s0)
    # the ramps' spikes run off the force panel, noted; the scale serves the rest
    ax = panel(fig, "driving force")
    f = np.concatenate([ln.get_ydata() for ln in drawn(ax)])
    lo, hi = ax.get_ylim()
    if "off scale" in ax.get_title():
        assert f.max() > hi or f.min() < lo
        assert any(ln.get_label() == "_off scale" for ln in ax.get_lines())


@pytest.mark.slow
def test_two_designs_are_labelled_by_design(design):
    other = design.with_hand("master", l1=0.125).renamed("long arm")
    runs = [simulate(d.hand("master"), "table1-smooth") for d in (design, other)]
    fig = plot_runs(runs)
    audit(fig)
    assert "design" not in title(fig)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["reference", "long arm"]
    a, b = drawn(panel(fig, "piston displacement"))
    np.testing.assert_array_equal(a.get_ydata(), b.get_ydata())
    assert a.get_linewidth() > b.get_linewidth()  # the first drawn wider: the second leaves it visible


@pytest.mark.slow
def test_a_design_name_is_shown_literally(design):
    odd = design.renamed("cost $5 \\alpha_{x} ^ 2")
    fig = plot_runs([simulate(odd.hand("master"), "table1")])
    assert r"cost \$5" in title(fig)
    FigureCanvasAgg(fig).draw()  # renders: no mathematics parsed from a name


@pytest.mark.slow
def test_a_forward_run_under_600_N_on_a_pipe(design):
    run = simulate_forward(design.hand("adjusting"), 600.0, 0.3, pipe="5in")
    fig = plot_runs([run])
    audit(fig)
    assert "pipe 5in" in title(fig) and "forward under a force" in title(fig)
    ax = panel(fig, "driving force")
    lo, hi = ax.get_ylim()
    assert lo < 600 < hi and hi - lo < 200  # the constant force at its value
    assert ax.get_ylabel() == "cylinder force F (N)"
    ax = panel(fig, "clamping force")
    kN = np.max(run.clamp_force) >= 1e3  # forces in kN from 1 kN up (docs/figures.md), else in N
    assert ("(kN)" if kN else "(N)") in ax.get_ylabel()
    np.testing.assert_allclose(drawn(ax)[0].get_ydata(), run.clamp_force / (1e3 if kN else 1.0))
    assert "off scale" not in ax.get_title()  # a forward run's impacts are the physics: never clipped


@pytest.mark.slow
def test_a_minimum_time_move_names_each_limit(design):
    move = design.hand("positioning").optimize("time", force_max=20.0, force_min=-20.0, accel_max=0.5)
    fig = plot_move(move)
    audit(fig)
    assert "minimum-time move" in title(fig) and "hand positioning" in title(fig)
    names = legend_names(panel(fig, "driving force"))
    assert any(n.startswith("force_max = 20 N") for n in names) and any(n.startswith("force_min = -20 N") for n in names)
    names = legend_names(panel(fig, "piston velocity"))
    assert "speed_max binds" in names
    assert any(n.startswith("speed_min = ") and "off scale" in n for n in names)  # not squashing the trace
    names = legend_names(panel(fig, "piston acceleration"))
    assert "accel_max = 0.5 m/s^2" in names and "accel_min = -0.5 m/s^2" in names
    assert "accel_max binds" in names and "accel_min binds" in names
    assert not any("accel_max = -" in n for n in names)


@pytest.mark.slow
def test_a_jerk_limited_move_names_its_lower_limit(design):
    move = design.hand("master").optimize("jerk", duration=6.0, jerk_max=0.5)
    fig = plot_move(move)
    audit(fig)
    names = legend_names(panel(fig, "piston jerk"))
    assert any(n.startswith("jerk_max = 0.5 m/s^3") for n in names)
    assert any(n.startswith("jerk_min = -0.5 m/s^3") for n in names)
    ax = panel(fig, "driving force")
    f = drawn(ax)[0].get_ydata()
    lo, hi = ax.get_ylim()
    assert hi - lo < 3 * (f.max() - f.min())  # the force limits (about 1e5 N) are off scale
    assert any("force_max" in n and "off scale" in n for n in legend_names(ax))


@pytest.mark.slow
def test_a_hydraulic_move_draws_the_limits_that_bind(design):
    move = design.hand("master").optimize("time", model="hydraulic", intervals=40, speed_min=-0.15)
    fig = plot_move(move)
    audit(fig)
    t = title(fig)
    assert "hydraulic model" in t and "equivalent" not in t
    assert not any("force_m" in n for n in legend_names(panel(fig, "driving force")))  # no force limits
    names = legend_names(panel(fig, "valve opening (steady"))
    assert any(n.startswith("valve_max = 1") for n in names)
    names = legend_names(panel(fig, "opening rate"))
    assert any(n.startswith("spool_rate_max = ") for n in names) and any(n.startswith("spool_rate_min = ") for n in names)
    names = legend_names(panel(fig, "chamber pressures"))
    assert any(n.startswith("pressure_max = ") and "MPa" in n for n in names) and any(n.startswith("supply = ") for n in names)
    ax = panel(fig, "piston velocity")
    v = drawn(ax)[0].get_ydata()
    lo, hi = ax.get_ylim()
    assert lo > -0.5 * v.max()  # speed_min = -150 mm/s does not squash an extending move
    # the valve opening drawn is the move's steady-flow opening at its nodes
    np.testing.assert_allclose(drawn(panel(fig, "valve opening (steady"))[0].get_ydata(), move.drive["u"])


@pytest.mark.slow
def test_the_sequence_on_one_time_axis(design):
    seq = optimize.sequence(design)
    fig = plot_sequence(seq)
    audit(fig)
    assert "cycle time" in title(fig)
    ends = [ln.get_xdata()[-1] for ln in drawn(panel(fig, "piston displacement"))]
    assert ends[-1] == pytest.approx(seq.cycle_time, rel=1e-9)


@pytest.mark.slow
def test_a_valve_step_zooms_on_the_ringing(design):
    run = simulate_valve(design.hand("master"), 0.5, duration=0.3)
    fig = plot_drive(run)
    audit(fig)
    assert "hydraulic drive" in title(fig)
    assert panel(fig, "valve").get_ylabel() == "valve opening (-)"
    ax = panel(fig, "(zoom)")
    t0, t1 = ax.get_xlim()
    assert t0 == 0.0 and t1 < 0.5 * run.t[-1]
    y = drawn(ax)[0].get_ydata()
    lo, hi = ax.get_ylim()
    assert hi - lo < 2 * (y.max() - y.min()) + 1e-12  # scaled to the force in the window
    full = panel(fig, "cylinder force", exact=True)
    f = run.columns()["force"]
    assert ("kN" in full.get_ylabel()) == (np.max(np.abs(f)) >= 1e3)


@pytest.mark.slow
def test_tracking_and_a_pipe_on_the_drive(design):
    h = design.hand("master")
    run = track(h, track_profile(h, "table1-smooth"))
    fig = plot_drive(run)
    audit(fig)
    np.testing.assert_allclose(drawn(panel(fig, "tracking error"))[0].get_ydata(), run.columns()["tracking_error"] * 1e3)
    fig = plot_drive(simulate_valve(h, 1.0, duration=0.5, pipe="5in"))
    audit(fig)
    assert "pipe 5in" in title(fig)


# ---- the contact, the stroke, the sea state ----------------------------------------------------

@pytest.mark.slow
def test_the_clamp_chart(design):
    hands = [h for h in design if h.claw is not None]
    fig = clamp_chart(hands, points=9)
    axes = audit(fig)
    assert len(axes) == 2
    assert "16 MPa" in title(fig)  # the pressure it is drawn at
    (legend,) = fig.legends  # beside the data, not over the stroke-end lines
    assert any("stroke end" in t.get_text() for t in legend.get_texts())
    for ax in axes:  # the sizes named above each panel, on their own axis
        (top,) = [c for c in ax.child_axes]
        names = [t.get_text() for t in top.get_xticklabels()]
        assert "5in" in names and "2-3/8in" in names


@pytest.mark.slow
def test_one_pipe_in_the_claws(design):
    fig = clamp_pipe_plot(design.hand("master"), "5in")
    audit(fig)
    assert "pipe 5in" in title(fig) and "16 MPa" in title(fig)
    names = legend_names(panel(fig, "against the pressure"))
    assert any(n.startswith("supply 16 MPa") for n in names) and any("safety factor 2" in n for n in names)
    cl = design.hand("master").clamp("5in")
    ax = panel(fig, "mechanical advantage")
    (mark,) = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert mark.get_ydata()[0] == pytest.approx(cl.mechanical_advantage)


@pytest.mark.slow
def test_a_hand_over_its_stroke(design):
    h = design.hand("master")
    fig = stroke_plot(h, points=41, s_mark=0.22)
    axes = audit(fig)
    assert len(axes) == 4
    ax = panel(fig, "transmission angle")
    ta = drawn(ax)[0].get_ydata()
    assert np.all((ta >= 0) & (ta <= 90))  # the acute convention, as sweep reports it
    st = h.state(0.21, sdot=1.0)
    ax = panel(fig, "velocity ratios")
    s = drawn(ax)[0].get_xdata() / 1e3
    np.testing.assert_allclose(np.interp(0.21, s, drawn(ax)[0].get_ydata()), st.dphi1, rtol=1e-3)
    fig = stroke_plot(design.hand("positioning"), points=41)  # a roller claw
    audit(fig)


@pytest.mark.slow
def test_the_sea_state(design):
    h = design.hand("master")
    motion = V.VesselMotion.harmonic(5.0, 10.0)
    res = V.slip_margins(h, ["5in", "3-1/2in"], motion)
    fig = sea_state_plot(h, res, motion, V.DEFAULT_HEIGHT, 2.0)
    audit(fig)
    ax = panel(fig, "slip margin")
    lines = {ln.get_label(): ln.get_ydata() for ln in ax.get_lines()}
    for r in res:  # the least of each pipe's margin over the cycle is the one the command reports
        assert np.min(lines[r.pipe.name]) == pytest.approx(r.dynamic["min_margin"], rel=1e-9)


@pytest.mark.slow
def test_mechanism_quality(design):
    fig = quality_plot(list(design))
    audit(fig)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [h.name for h in design]


# ---- studies and the command line --------------------------------------------------------------

@pytest.fixture
def captured(monkeypatch):
    """The figures the command line writes, as figures."""
    figs = []
    save = fs.save

    def keep(fig, path, *a, **k):
        figs.append(fig)
        return save(fig, path, *a, **k)

    monkeypatch.setattr(fs, "save", keep)
    return figs


@pytest.mark.slow
def test_sweep_and_pareto_figures(tmp_path, captured, capsys):
    out, plot, front = tmp_path / "r.csv", tmp_path / "s.png", tmp_path / "f.svg"
    assert main(["sweep", "master", "--vary", "l1=0.10:0.14:3", "--vary", "l2=0.18:0.22:3", "--metric", "swing",
                 "--metric", "clamp_force", "--metric", "min_time", "--pipes", "5in,3-1/2in",
                 "--constraint", "swing >= 18", "--out", str(out), "--plot", str(plot)]) == 0
    fig = captured[-1]
    axes = audit(fig)
    labels = [_one_line(ax.get_ylabel()) for ax in axes]
    assert "swing of the arm (deg)" in labels
    assert "clamping force, least over 5in, 3-1/2in (kN)" in labels  # kN, the pipes it is the least over
    assert "minimum move time over the stroke (s)" in labels  # the requested metric is there
    assert len(axes) == 3  # no per-pipe duplicates
    assert all(_one_line(ax.get_xlabel()) == "l1 (mm)" for ax in axes)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "l2 = 180 mm" in legend and "misses the constraints or does not assemble" in legend
    assert main(["pareto", str(out), "--maximize", "clamp_force", "--maximize", "swing", "--plot", str(front)]) == 0
    fig = captured[-1]
    (ax,) = audit(fig)
    assert _one_line(ax.get_xlabel()) == "clamping force, least over 5in, 3-1/2in, maximized (kN)"
    assert {"feasible", "infeasible (constraints)"} <= set(legend_names(ax))
    assert front.read_text().lstrip().startswith("<?xml")


@pytest.mark.slow
@pytest.mark.parametrize("args, what", [
    (["clamp", "master", "--pipe", "5in"], "pipe 5in"),
    (["clamp"], "against pipe size"),
    (["sea-state", "master", "--pipes", "5in", "--roll-deg", "5", "--roll-period", "10"], "holding a stand"),
    (["eval", "master"], "over its stroke"),
])
def test_the_commands_write_their_figures(args, what, tmp_path, captured, capsys):
    f = tmp_path / "x.pdf"
    assert main([*args, "--plot", str(f)]) == 0
    io = capsys.readouterr()
    assert f"wrote {f}" in (io.out + io.err).splitlines()
    assert f.read_bytes()[:4] == b"%PDF"
    assert what in title(captured[-1])


def test_bad_figure_arguments(design, tmp_path):
    run = simulate(design.hand("master"), "table1")
    with pytest.raises(InputError, match="--dpi: must be a whole number from 50 to 600"):
        plot_runs([run], tmp_path / "a.png", dpi=1000)
    with pytest.raises(InputError, match="extension"):
        plot_runs([run], tmp_path / "a.jpg")
    with pytest.raises(InputError, match="at least one run"):
        plot_runs([])
    with pytest.raises(InputError, match="--dpi"):
        save_figure(plot_runs([run]), tmp_path / "b.png", dpi=0)
    with pytest.raises(InputError, match="--plot .*extension"):
        stroke_plot(design.hand("master"), tmp_path / "c.gif")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args", [
    ["simulate", "master", "--dpi", "300"],
    ["simulate", "master", "--plot", "x.png", "--dpi", "20"],
    ["hands", "--plot", "x.png", "--dpi", "99.5"],
    ["eval", "master", "--plot", "x.png", "--sdot", "1"],
    ["sea-state", "master", "--plot", "x.jpg"],
    ["clamp", "master", "--pipe", "5in", "--force", "1e5", "--plot", "x.png"],
    ["pareto", "r.csv", "--dpi", "200"],
])
def test_cli_figure_errors(args, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(args)
    except SystemExit as e:  # the parser's errors
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) <= 2, err
    assert not list(tmp_path.iterdir())
