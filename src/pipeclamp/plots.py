"""Figures after the paper's (matplotlib figures: shown in a notebook, or written to a file).

:func:`plot_runs` draws runs (:class:`~pipeclamp.simulate.Simulation`) on a grid of panels, one
quantity per axis: the piston's displacement, velocity and acceleration against time (the paper's
Figs. 7, 9, 11 and 14), the angular velocity and acceleration of arm and coupler against time
(Figs. 8a, 10a, 12a, 16) and against the piston displacement (Figs. 8b, 10b, 12b), the driving
force (Fig. 15); with a pipe in the claws the clamping force, for the multibody model the joint
reactions (Fig. 17), and the jerk where a run has it. Several runs share the panels (the paper's
cycle figures draw the three hands on one time axis), each in a colour of its own and named in
every legend; what all runs share (hand, profile, model, load, design) is the figure's title.

Limits (a move's force, speed, acceleration and jerk limits) are drawn as lines, and the points
where a limit binds as markers; a limit far outside the data is named in the legend (above or
below, off scale) rather than squashing the traces. Axes carry their units. :func:`save_figure`
writes any figure at ``dpi`` dots per inch (:data:`DPI`; 300 for a report).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, printable, shown_path

#: Figure formats by file extension.
FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: Resolution of a written figure, dots per inch (``--dpi``); the range it may take.
DPI = 100
DPI_RANGE = (50, 600)
#: Panels per row of a grid, and the size of one panel, inches.
COLUMNS = 3
PANEL_SIZE = (4.3, 3.2)
#: Line styles and markers that tell apart the traces of one panel (markers every tenth of a run).
STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "x", "D", "v")
#: At most about this many markers show where one limit binds.
BINDING_MARKS = 24
#: A panel's legend is inside its axis up to this many entries, under it beyond.
LEGEND_INSIDE = 3


def check_plot_path(path, option: str = "--plot") -> Path:
    """A figure's file name, checked before any work: a supported extension (.png, .pdf, .svg) in a
    writable folder. The figure is written to exactly this path."""
    from .outdir import check_file

    p = check_file(path, option)
    if p.suffix.lower() not in FORMATS:
        raise InputError(f"{option} {shown_path(p)}: the extension must be one of {', '.join(FORMATS)}")
    return p


def check_dpi(dpi, option: str = "--dpi") -> int:
    """A figure's resolution, dots per inch: a whole number in :data:`DPI_RANGE`."""
    lo, hi = DPI_RANGE
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not (isinstance(dpi, int) or float(dpi).is_integer()) \
            or not lo <= dpi <= hi:
        raise InputError(f"{option}: must be a whole number from {lo} to {hi} dots per inch, got {dpi!r}")
    return int(dpi)


def new_figure(**kw):
    """A matplotlib Figure of its own (no pyplot, no global backend: a notebook shows it inline)."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise InputError("figures need matplotlib: pip install matplotlib") from None
    return Figure(**kw)


def save_figure(fig, path, option: str = "--plot", dpi: int = DPI) -> Path:
    """Write ``fig`` to exactly ``path`` (format from its extension) at ``dpi``, atomically."""
    from .outdir import write_file

    p = check_plot_path(path, option)
    buf = io.BytesIO()
    fig.savefig(buf, format=FORMATS[p.suffix.lower()], dpi=check_dpi(dpi))
    return write_file(p, buf.getvalue(), option)


def label_text(text) -> str:
    """``text`` (a name from a design file, ...) as matplotlib shows it literally: printable, and no
    ``$`` starting mathematics."""
    return printable(text).replace("$", r"\$")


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
    hand = getattr(run.hand, "_hand", None)
    design = hand.design if hand is not None and hand.design else "design"
    return {"hand": f"hand {run.hand}", "profile": source, "model": model, "load": _load(run), "design": f"design {design}"}


def describe(runs) -> tuple[str, list[str]]:
    """(title, labels): the facts all ``runs`` share as a title, and for each run those that differ."""
    facts = [run_facts(r) for r in runs]
    # two designs of one name (designs from text, say): tell them apart by the hand's digest
    def digest(run):
        return getattr(getattr(run.hand, "_hand", None), "digest", None)

    clash = [any(facts[j]["design"] == facts[k]["design"] and str(o.hand) == str(r.hand) and digest(o) != digest(r)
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
    """One quantity of a panel: column (SI), its label, and the factor to the axis' unit."""

    column: str
    label: str
    scale: float = 1.0


@dataclass(frozen=True)
class Panel:
    """One axis: a title, the y label with its unit, the traces, and the x column (``t`` or ``s``)."""

    key: str
    title: str
    ylabel: str
    traces: tuple[Trace, ...]
    x: str = "t"


_ARM = (Trace("dphi1", "arm dphi1/dt"), Trace("dphi2", "coupler dphi2/dt"))
_ARM_ACC = (Trace("ddphi1", "arm d2phi1/dt2"), Trace("ddphi2", "coupler d2phi2/dt2"))
_REACTIONS = tuple(Trace(f"reaction_{j}", j.replace("_", "-")) for j in ("pivot", "arm_coupler", "coupler_rod", "rod_guide"))

#: Every panel :func:`plot_runs` can draw, in order; a panel is drawn when a run has its columns.
PANELS = (
    Panel("s", "piston displacement (Figs. 7, 9, 11)", "piston displacement s (mm)", (Trace("s", "s", 1e3),)),
    Panel("sdot", "piston velocity (Fig. 14)", "piston velocity ds/dt (mm/s)", (Trace("sdot", "ds/dt", 1e3),)),
    Panel("sddot", "piston acceleration", "piston acceleration d2s/dt2 (m/s^2)", (Trace("sddot", "d2s/dt2"),)),
    Panel("jerk", "piston jerk", "piston jerk d3s/dt3 (m/s^3)", (Trace("jerk", "d3s/dt3"),)),
    Panel("omega", "angular velocity (Figs. 8a, 10a, 12a, 16)", "angular velocity (rad/s)", _ARM),
    Panel("alpha", "angular acceleration (Figs. 8a, 10a, 12a)", "angular acceleration (rad/s^2)", _ARM_ACC),
    Panel("omega_s", "angular velocity against s (Figs. 8b, 10b, 12b)", "angular velocity (rad/s)",
          _ARM, x="s"),
    Panel("alpha_s", "angular acceleration against s (Figs. 8b, 10b, 12b)",
          "angular acceleration (rad/s^2)", _ARM_ACC, x="s"),
    Panel("force", "driving force (Fig. 15)", "cylinder force F (N)", (Trace("force", "cylinder force"),)),
    Panel("clamp", "clamping force on the pipe", "clamping force, both claws (N)",
          (Trace("clamp_force", "clamping force"),)),
    Panel("reactions", "joint reactions (Fig. 17)", "joint reaction per claw (N)", _REACTIONS),
)
#: The x axes.
XLABELS = {"t": "time t (s)", "s": "piston displacement s (mm)"}
XSCALE = {"t": 1.0, "s": 1e3}
#: The unit of each column a limit may bound, for the legend.
LIMIT_UNITS = {"force": "N", "sdot": "m/s", "sddot": "m/s^2", "jerk": "m/s^3", "clamp_force": "N"}


def _legend_columns(entries: int, longest: int) -> int:
    """Columns of a legend under a panel: as many as its longest entry (characters) leaves room for."""
    return max(1, min(3, 70 // max(longest, 1), entries))


def _legend_rows(entries: int, longest: int) -> int:
    """Rows of a panel's legend under its axis (0: the legend is inside)."""
    return 0 if entries <= LEGEND_INSIDE else math.ceil(entries / _legend_columns(entries, longest))


def _markevery(n: int, k: int, of: int):
    """Markers every tenth of a trace of ``n`` points, trace ``k`` of ``of`` offset from the others'."""
    step = max(1, n // 10)
    return (min(n - 1, (k * step) // max(of, 1)), step)


def _draw_limits(ax, panel: Panel, limits: dict, binding: dict, lo: float, hi: float) -> None:
    """The limit lines of the panel's columns (in view, or noted at the edge) and where each binds."""
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    view_lo, view_hi = lo - 0.08 * span, hi + 0.08 * span
    xs = XSCALE[panel.x]
    for tr in panel.traces:
        unit = LIMIT_UNITS.get(tr.column, "")
        for value, name in limits.get(tr.column, []):
            y = value * tr.scale
            text = label_text(f"{name} = {value:.4g} {unit}")
            dashes = "--" if value > 0 else ":"  # an upper limit, a lower one
            if lo - span <= y <= hi + span:
                ax.axhline(y, color="0.25", linestyle=dashes, linewidth=1.0, label=text)
                view_lo, view_hi = min(view_lo, y - 0.05 * span), max(view_hi, y + 0.05 * span)
            else:  # far off: in the legend only, with the side it lies on (the traces keep their scale)
                side = "above" if y > hi else "below"
                ax.plot([], [], color="0.25", linestyle=dashes, linewidth=1.0, label=f"{text} ({side}, off scale)")
        named: list[str] = []  # each limit once in the legend (accel_max binds both ways)
        for name, x, y in binding.get(tr.column, []):
            x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
            if not len(x):
                continue
            label = None if name in named else label_text(f"{name} binds")
            if name not in named:
                named.append(name)
            every = max(1, len(x) // BINDING_MARKS)  # a few markers, not a band
            ax.plot(x[::every] * xs, y[::every] * tr.scale, linestyle="none", marker=MARKERS[named.index(name) % len(MARKERS)],
                    markersize=5, markerfacecolor="none", color="C3", label=label)
    ax.set_ylim(view_lo, view_hi)


def plot_runs(runs, path=None, limits: dict | None = None, binding: dict | None = None, dpi: int = DPI,
              title: str | None = None):
    """The figure of ``runs`` (Simulation objects): written to ``path`` (.png, .pdf, .svg) at ``dpi``
    and the path returned, or, without a path, the matplotlib Figure (a notebook shows it).

    ``limits``: lines to draw, {column: [(value, name), ...]} in SI units, for the columns ``force``
    (N), ``sdot`` (m/s), ``sddot`` (m/s^2) and ``jerk`` (m/s^3); ``binding``: where each binds,
    {column: [(name, t, value), ...]} (s and SI); ``title``: said before the runs' common facts.
    """
    if path is not None:
        check_plot_path(path)
    dpi = check_dpi(dpi)
    runs = list(runs)
    if not runs:
        raise InputError("plot: give at least one run")
    common, labels = describe(runs)
    heading = common if title is None else f"{label_text(title)}: {common}" if common else label_text(title)
    fig = grid_figure(PANELS, [r.columns() for r in runs], labels, heading, limits, binding)
    return fig if path is None else save_figure(fig, path, dpi=dpi)


def grid_figure(panels, series: list[dict], labels: list[str], heading: str, limits: dict | None = None,
                binding: dict | None = None):
    """A grid of :data:`COLUMNS` panels a row: each of ``panels`` that some column set of ``series``
    (one dict of SI arrays per run, labelled by ``labels``) can draw; ``heading`` is the title."""
    limits, binding = limits or {}, binding or {}
    have = set().union(*(set(c) for c in series))
    panels = [p for p in panels if any(t.column in have for t in p.traces)]
    ncol = min(COLUMNS, len(panels))
    nrow = math.ceil(len(panels) / ncol)
    longest = max((len(x) for x in labels), default=0) + 24
    below = max((_legend_rows(sum(t.column in c for c in series for t in p.traces), longest) for p in panels), default=0)
    height = PANEL_SIZE[1] + (0.2 * below + 0.4 if below else 0.0)
    fig = new_figure(figsize=(PANEL_SIZE[0] * ncol, height * nrow + 0.5), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False).ravel()
    for ax, panel in zip(axes, panels):
        lo, hi = math.inf, -math.inf
        drawn = [(i, tr) for i in range(len(series)) for tr in panel.traces if tr.column in series[i]]
        per_run = len(panel.traces)
        for i, tr in drawn:
            c = series[i]
            x = c[panel.x] * XSCALE[panel.x]
            y = c[tr.column] * tr.scale
            k = panel.traces.index(tr)
            name = tr.label if per_run > 1 or not labels[i] else ""
            label = ", ".join(part for part in (labels[i], name) if part) or tr.label
            # runs drawn first are wider: a later run on top of an earlier one leaves it visible as a rim
            wide = 1.0 * (len(series) - 1 - i) / max(1, len(series) - 1)
            style = dict(color=f"C{i % 10}", linestyle=STYLES[k % len(STYLES)], linewidth=1.3 + wide)
            if len(series) == 1 and per_run <= 2:  # one run: a colour per quantity
                style["color"] = f"C{k}"
            if per_run > 2:  # traces that may coincide (the joint reactions): markers, staggered
                style.update(marker=MARKERS[k % len(MARKERS)], markevery=_markevery(len(x), k, per_run),
                             markersize=4, markerfacecolor="none")
            ax.plot(x, y, label=label, **style)
            finite = y[np.isfinite(y)]
            if finite.size:
                lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
        if panel.x == "t" and any(limits.get(tr.column) or binding.get(tr.column) for tr in panel.traces) \
                and math.isfinite(lo):
            _draw_limits(ax, panel, limits, binding, lo, hi)
        ax.set_title(panel.title, fontsize=9)
        ax.set_xlabel(XLABELS[panel.x])
        ax.set_ylabel(panel.ylabel)
        ax.grid(True, alpha=0.3)
        names = ax.get_legend_handles_labels()[1]
        if len(names) <= LEGEND_INSIDE:
            ax.legend(loc="best", fontsize=7)
        else:  # many traces: the legend under the axis, not over the data
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=6.5, frameon=False,
                      ncol=_legend_columns(len(names), max(len(x) for x in names)))
    for ax in axes[len(panels):]:
        fig.delaxes(ax)
    fig.suptitle(heading, fontsize=10)
    return fig
