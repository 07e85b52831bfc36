"""Figures after the paper's (matplotlib figures: shown in a notebook, or written to a file).

:func:`plot_runs` draws runs (:class:`~pipeclamp.simulate.Simulation`) on a grid of panels, one
quantity per axis: the piston's displacement, velocity and acceleration against time (the paper's
Figs. 7, 9, 11 and 14), the angular velocity and acceleration of arm and coupler against time
(Figs. 8a, 10a, 12a, 16) and against the piston displacement (Figs. 8b, 10b, 12b), the driving
force (Fig. 15); with a pipe in the claws the clamping force, for the multibody model the joint
reactions (Fig. 17), and the jerk where a run has it. Several runs share the panels (the paper's
cycle figures draw the three hands on one time axis), each in a colour of its own, named once in a
legend under the grid; the quantities of one panel (arm and coupler, the four joints) differ in line
style (and marker). What all runs share (hand, profile, model, load, design) is the figure's title.
Runs of several hands draw the panels against ``s`` once per hand, each over that hand's stroke.

Limits (a move's force, speed, acceleration and jerk limits) are drawn as lines, and the points
where a limit binds as markers; a limit far outside the data is named in the legend (above or
below, off scale) rather than squashing the traces, and a few spikes (the acceleration steps of
Table 1's ramp) run off an axis whose scale serves the rest (:func:`pipeclamp.figstyle.clip_spikes`).
Axes carry their units (forces in kN from 1 kN up). The style is :mod:`pipeclamp.figstyle`'s;
:func:`save_figure` writes any figure at ``dpi`` dots per inch (:data:`DPI`; 300 for a report) or as
a vector .pdf or .svg.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from . import figstyle as fs
from .errors import InputError
from .figstyle import DPI, DPI_RANGE, FORMATS, check_dpi, check_plot_path, label_text  # noqa: F401 (the API)

#: At most about this many markers show where one limit binds.
BINDING_MARKS = 12
#: A limit within this fraction of the data's range beyond the data is drawn; farther, it is named only.
LIMIT_REACH = 0.3


def new_figure(**kw):
    """A matplotlib Figure of its own (no pyplot, no global backend), in the figure style; use
    :func:`pipeclamp.figstyle.new_figure` for a grid of axes."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise InputError("figures need matplotlib: pip install matplotlib") from None
    with fs.style():
        return Figure(**{"layout": "constrained", **kw})


def save_figure(fig, path, option: str = "--plot", dpi: int = DPI):
    """Write ``fig`` to exactly ``path`` (format from its extension) at ``dpi``, atomically
    (:func:`pipeclamp.figstyle.save`)."""
    return fs.save(fig, path, dpi=dpi, option=option)


# ---- what a run is -----------------------------------------------------------------------------

def _load(run) -> str:
    parts = []
    if run.contact:
        parts.append(f"pipe {run.contact['pipe']}")
    m = np.asarray(run.state.moment, dtype=float)
    if np.any(m != 0):
        lo, hi = float(np.min(m)), float(np.max(m))
        parts.append(f"moment {lo:.4g} N*m" if lo == hi else f"moment {lo:.4g} to {hi:.4g} N*m")
    return ", ".join(parts) or "no load"


def run_facts(run) -> dict[str, str]:
    """What tells a run apart, as text: hand, profile (or the force of a forward run), model, load
    (the moment on each arm, the pipe) and design."""
    model = f"{run.model} model"
    if run.model == "multibody":
        model += ", joint friction" if run.friction else ", no friction"
    source = "forward under a force" if run.source == "force" else f"profile {run.source}"
    design = run.hand.design or "design"
    return {"hand": f"hand {run.hand.name}", "profile": source, "model": model, "load": _load(run), "design": f"design {design}"}


def describe(runs, facts: dict | None = None) -> tuple[str, list[str]]:
    """(title, labels): the facts all ``runs`` share as a title, and for each run those that differ;
    ``facts`` replaces some of every run's (:func:`run_facts`: ``{"model": "hydraulic model"}``)."""
    facts = [{**run_facts(r), **(facts or {})} for r in runs]
    # two designs of one name (designs from text, say): tell them apart by the hand's digest
    def digest(run):
        return run.hand.digest

    clash = [any(facts[j]["design"] == facts[k]["design"] and o.hand.name == r.hand.name and digest(o) != digest(r)
                 for j, o in enumerate(runs)) for k, r in enumerate(runs)]
    for k, r in enumerate(runs):
        if clash[k] and digest(r):
            facts[k]["design"] += f" ({digest(r)[:8]})"
    keys = list(facts[0]) if facts else []
    common = [k for k in keys if all(f[k] == facts[0][k] for f in facts)]
    title = " | ".join(facts[0][k] for k in common) if facts else ""
    labels = []
    for k, f in enumerate(facts):
        own = [f[key].removeprefix("hand ").removeprefix("design ") for key in keys if key not in common]
        labels.append(", ".join(own) if own else (f"run {k + 1}" if len(facts) > 1 else ""))
    return label_text(title), [label_text(x) for x in labels]




# ---- the panels --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Trace:
    """One quantity of a panel: its column (SI) and its name in a legend."""

    column: str
    label: str


@dataclass(frozen=True)
class Panel:
    """One axis: a title, the quantity and the unit of its y axis, the traces, the x column (``t`` or
    ``s``). ``unit`` is one of :data:`pipeclamp.figstyle.UNITS`; ``"N"`` means N or kN, whichever
    reads better for the data (:func:`pipeclamp.figstyle.force_scale`), ``"Pa"`` kPa or MPa.
    ``window`` (t0, t1), s: a zoom on that time span, its y axis scaled to the data there."""

    key: str
    title: str
    quantity: str
    unit: str
    traces: tuple[Trace, ...]
    x: str = "t"
    window: tuple[float, float] | None = None

    @property
    def ylabel(self) -> str:
        return fs.label(self.quantity, self.unit)


_ARM = (Trace("dphi1", "arm dphi1/dt"), Trace("dphi2", "coupler dphi2/dt"))
_ARM_ACC = (Trace("ddphi1", "arm d2phi1/dt2"), Trace("ddphi2", "coupler d2phi2/dt2"))
_REACTIONS = tuple(Trace(f"reaction_{j}", j.replace("_", "-")) for j in ("pivot", "arm_coupler", "coupler_rod", "rod_guide"))

#: Every panel :func:`plot_runs` can draw, in order; a panel is drawn when a run has its columns.
PANELS = (
    Panel("s", "piston displacement (Figs. 7, 9, 11)", "displacement s", "mm", (Trace("s", "s"),)),
    Panel("sdot", "piston velocity (Fig. 14)", "velocity ds/dt", "mm/s", (Trace("sdot", "ds/dt"),)),
    Panel("sddot", "piston acceleration", "acceleration d2s/dt2", "m/s^2", (Trace("sddot", "d2s/dt2"),)),
    Panel("jerk", "piston jerk", "jerk d3s/dt3", "m/s^3", (Trace("jerk", "d3s/dt3"),)),
    Panel("omega", "angular velocity (Figs. 8a, 10a, 12a, 16)", "angular velocity", "rad/s", _ARM),
    Panel("alpha", "angular acceleration (Figs. 8a, 10a, 12a)", "angular acceleration", "rad/s^2", _ARM_ACC),
    Panel("omega_s", "angular velocity against s (Figs. 8b, 10b, 12b)", "angular velocity", "rad/s", _ARM, x="s"),
    Panel("alpha_s", "angular acceleration against s (Figs. 8b, 10b, 12b)", "angular acceleration", "rad/s^2", _ARM_ACC,
          x="s"),
    Panel("force", "driving force (Fig. 15)", "cylinder force F", "N", (Trace("force", "cylinder force"),)),
    Panel("clamp", "clamping force on the pipe", "clamping force, both claws", "N", (Trace("clamp_force", "clamping force"),)),
    Panel("reactions", "joint reactions (Fig. 17)", "reaction per claw", "N", _REACTIONS),
)
#: The x axes: label and factor from SI.
XLABELS = {"t": fs.label("time t", "s"), "s": fs.label("displacement s", "mm")}
XSCALE = {"t": 1.0, "s": 1e3}
#: The SI unit of each column a limit may bound.
LIMIT_UNITS = {"force": "N", "sdot": "m/s", "sddot": "m/s^2", "jerk": "m/s^3", "clamp_force": "N"}


def _unit_of(panel: Panel, arrays) -> tuple[float, str]:
    """(factor from SI, unit) of a panel's y axis for the data ``arrays`` (SI)."""
    if panel.unit == "N":
        return fs.force_scale(arrays)
    if panel.unit == "Pa":
        return fs.pressure_scale(arrays)
    return fs.scale_to(panel.unit), panel.unit


def _value_text(value: float, unit: str) -> str:
    text = f"{value:.4g}" if unit == fs.DIMENSIONLESS else f"{value:.4g} {unit}"
    return text.replace("e+0", "e").replace("e-0", "e-")


def _draw_limits(ax, panel: Panel, scale: float, unit: str, limits: dict, binding: dict, lo: float, hi: float):
    """The limit lines of the panel's columns (in view, or noted as off scale) and where each binds;
    returns the y range the axis must show (the data's ``lo``..``hi`` and the limits drawn)."""
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    view_lo, view_hi = lo, hi
    xs = XSCALE[panel.x]
    marks = 0
    for tr in panel.traces:
        for value, name in limits.get(tr.column, []):
            y = value * scale
            text = label_text(f"{name} = {_value_text(y, unit)}")
            style = fs.limit_style(upper=not name.endswith("_min"))
            if not name.endswith(("_max", "_min")):  # a reference (the supply pressure), not a bound
                style["linestyle"] = "-."
            if lo - LIMIT_REACH * span <= y <= hi + LIMIT_REACH * span:
                ax.axhline(y, label=text, **style)
                view_lo, view_hi = min(view_lo, y), max(view_hi, y)
            else:  # far off: in the legend only, with the side it lies on (the traces keep their scale)
                side = "\u2191" if y > hi else "\u2193"  # an arrow: above, below
                si = LIMIT_UNITS.get(tr.column)
                if si in ("N", "Pa"):  # in the unit that reads best for the limit itself (125.7 kN, not 1.257e5 N)
                    f, u = fs.si_scale([value], si)
                    text = label_text(f"{name} = {_value_text(value * f, u)}")
                ax.plot([], [], label=f"{text}, off scale {side}", **style)
        named: list[str] = []  # each limit once in the legend
        for name, x, y in binding.get(tr.column, []):
            x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
            if not len(x):
                continue
            label = None if name in named else label_text(f"{name} binds")
            if name not in named:
                named.append(name)
                marks += 1
            every = max(1, len(x) // BINDING_MARKS)  # a few markers, not a band
            ax.plot(x[::every] * xs, y[::every] * scale, linestyle="none", marker=fs.MARKERS[(marks - 1) % len(fs.MARKERS)],
                    markersize=5, markerfacecolor="none", markeredgewidth=1.0, color="#000000", label=label)
    return view_lo, view_hi


def _legend(ax, entries: int, limits: bool = False) -> None:
    """A panel's legend: inside with one or two entries, else under the axis (below its x label); one
    entry only when it names a limit (a trace alone is named by the axis label)."""
    if entries <= 2:
        fs.legend(ax, loc="best", force=limits)
    else:
        fs.legend_below(ax)


def _groups(panels, groups: list[str]):
    """The panels to draw: a panel against ``s`` once per group (hand) when the series' groups differ,
    as (panel, the indices of the series it draws)."""
    names = list(dict.fromkeys(groups))
    out = []
    for p in panels:
        if p.x == "s" and len(names) > 1:
            for g in names:
                short = p.title.split(" (Figs.")[0]
                out.append((dataclasses.replace(p, title=f"{short}, hand {label_text(g)}"),
                            [i for i, x in enumerate(groups) if x == g]))
        else:
            out.append((p, list(range(len(groups)))))
    return out


def plot_runs(runs, path=None, limits: dict | None = None, binding: dict | None = None, dpi: int = DPI,
              title: str | None = None, facts: dict | None = None, extra=None, clip: bool = True):
    """The figure of ``runs`` (Simulation objects): written to ``path`` (.png, .pdf, .svg) at ``dpi``
    and the path returned, or, without a path, the matplotlib Figure (a notebook shows it).

    ``limits``: lines to draw, {column: [(value, name), ...]} in SI units, for the columns ``force``
    (N), ``sdot`` (m/s), ``sddot`` (m/s^2) and ``jerk`` (m/s^3); ``binding``: where each binds,
    {column: [(name, t, value), ...]} (s and SI); ``title``: said before the runs' common facts;
    ``facts``: some facts of every run replaced (:func:`describe`); ``extra``: (panels, columns) drawn
    after the runs' panels from columns of their own (the first run's colour); ``clip``: a few spikes
    (a profile's ramps) may run off an axis whose scale serves the rest
    (:func:`pipeclamp.figstyle.robust_range`); never for a forward run (its spikes are impacts).
    """
    if path is not None:
        check_plot_path(path)
    dpi = check_dpi(dpi)
    runs = list(runs)
    if not runs:
        raise InputError("plot: give at least one run")
    common, labels = describe(runs, facts)
    heading = common if title is None else f"{label_text(title)}: {common}" if common else label_text(title)
    fig = grid_figure(PANELS, [r.columns() for r in runs], labels, heading, limits, binding,
                      groups=[r.hand.name for r in runs], extra=extra,
                      clip=clip and all(r.source != "force" for r in runs))  # a forward run's impacts are the physics
    return fig if path is None else save_figure(fig, path, dpi=dpi)


def grid_figure(panels, series: list[dict], labels: list[str], heading: str, limits: dict | None = None,
                binding: dict | None = None, groups: list[str] | None = None, extra=None, clip: bool = True):
    """A grid of each of ``panels`` that some column set of ``series`` (one dict of SI arrays per run,
    labelled by ``labels``) can draw, without an empty cell; ``heading`` is the title. ``groups``
    (the hand of each series): panels against ``s`` once per group where they differ. ``extra``:
    (panels, columns) drawn after, from one dict of SI arrays. Limits and ``clip`` as :func:`plot_runs`
    takes them."""
    limits, binding = limits or {}, binding or {}
    have = set().union(*(set(c) for c in series))
    todo = _groups([p for p in panels if any(t.column in have for t in p.traces)], groups or [""] * len(series))
    if extra is not None:
        more, cols = extra
        todo += [(p, [len(series)]) for p in more if any(t.column in cols for t in p.traces)]
        series = [*series, cols]
        labels = [*labels, labels[0] if labels else ""]
    several = len(series) - (extra is not None) > 1
    fig, axes = fs.new_figure(panels=len(todo), legend_space=0.3 if several else 0.0)
    for ax, (panel, which) in zip(axes, todo):
        _draw_panel(ax, panel, [(i, series[i]) for i in which], several, len(series), limits, binding, clip)
    if several:  # the runs, once for the figure
        from matplotlib.lines import Line2D

        n = len(series) - (extra is not None)
        handles = [Line2D([], [], color=fs.color(i), linewidth=fs.LINE_WIDTH) for i in range(n)]
        fs.figure_legend(fig, handles, labels[:n])
    fs.suptitle(fig, heading)
    return fs.finish(fig)


def _draw_panel(ax, panel: Panel, series, several: bool, total: int, limits: dict, binding: dict,
                clip: bool = True) -> None:
    drawn = [(i, c, tr) for i, c in series for tr in panel.traces if tr.column in c]
    per_run = len(panel.traces)
    scale, unit = _unit_of(panel, [c[tr.column] for _, c, tr in drawn])
    xs = XSCALE[panel.x]
    pieces, ys = [], []
    for i, c, tr in drawn:
        x, y = c[panel.x] * xs, c[tr.column] * scale
        if panel.window is not None:
            keep = (c["t"] >= panel.window[0]) & (c["t"] <= panel.window[1])
            x, y = x[keep], y[keep]
        pieces.append((i, tr, x, y))
        ys.append(y)
    lo, hi, cut_lo, cut_hi = fs.robust_range(ys, ratio=1.5 if clip else np.inf)
    spiky = cut_lo or cut_hi
    for i, tr, x, y in pieces:
        k = panel.traces.index(tr)
        style = fs.trace_style(k, markers=per_run > 2 and not spiky, n=len(x), of=per_run)
        if several:  # a colour per run, a line style per quantity
            style["color"] = fs.color(i)
            # runs drawn first are wider: a later run on top of an earlier one leaves it visible as a rim
            style["linewidth"] = fs.LINE_WIDTH + 0.9 * (total - 1 - i) / max(1, total - 1)
        ax.plot(x, y, label=label_text(tr.label) if not several and per_run > 1 else "_" + tr.label, **style)
    if several and per_run > 1:  # what each line style is, in the panel
        from matplotlib.lines import Line2D

        for k, tr in enumerate(panel.traces):
            if any(t is tr for _, _, t in drawn):
                st = fs.trace_style(k, markers=per_run > 2 and not spiky)
                st.pop("markevery", None)
                ax.add_line(Line2D([], [], **{**st, "color": fs.LIMIT}, label=label_text(tr.label)))
    view = (lo, hi)
    view_limits = any(t.column in limits or t.column in binding for t in panel.traces) and panel.window is None
    if view_limits and np.isfinite(lo):
        view = _draw_limits(ax, panel, scale, unit, limits, binding, lo, hi)
    if np.isfinite(view[0]) and (spiky or view != (lo, hi)):
        span = view[1] - view[0] or max(abs(view[1]), 1.0)
        ax.set_ylim(view[0] - (0.15 if cut_lo else 0.06) * span, view[1] + (0.15 if cut_hi else 0.06) * span)
    clipped = fs.mark_clipped(ax, [(x, y) for _, _, x, y in pieces], unit) if spiky else ""
    if panel.window is not None:
        ax.set_xlim(*(w * xs for w in panel.window) if panel.x == "s" else panel.window)
    ax.set_title(f"{panel.title}\n({clipped})" if clipped else panel.title)
    ax.set_xlabel(XLABELS[panel.x])
    ax.set_ylabel(fs.label(panel.quantity, unit))
    _legend(ax, len(ax.get_legend_handles_labels()[1]), limits=view_limits)
