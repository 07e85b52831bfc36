"""The figure style every pipeclamp figure shares: sizes, fonts, colours, grids, units, file output.

A figure is made for a report page read at 100 %: :data:`SINGLE` (3.5 in, one column) or
:data:`DOUBLE` (7 in, the page's width) wide, text :data:`FONT` pt, legends :data:`LEGEND_FONT` pt,
titles :data:`TITLE_FONT` pt. Colours are the Okabe-Ito palette (:data:`PALETTE`, told apart by
people with any common colour-vision deficiency), and traces that may coincide also differ in line
style and marker (:func:`trace_style`). Use::

    import pipeclamp.figstyle as fs

    fig, axes = fs.new_figure(panels=5)           # a grid of 5 panels with no empty cell
    f, unit = fs.force_scale(force_N)              # N or kN, whichever reads better
    axes[0].plot(t, force_N * f, **fs.trace_style(0))
    axes[0].set_ylabel(fs.label("cylinder force F", unit))
    fs.clip_spikes(axes[0], [(t, force_N * f)], unit)  # a ramp's spikes shown, the scale serving the rest
    fs.legend(axes[0])                             # only with two entries or more
    fs.save(fig, "force.pdf", dpi=300)             # .png, .pdf or .svg; finish()ed first

:func:`finish` (which :func:`save` calls) makes a figure obey the style whatever drew on it: no
offset or scientific notation on any axis, a trace that is flat (600 N give or take 1e-9) on an axis
around its value, every text at least its size. Nothing here uses pyplot: a figure is a
:class:`matplotlib.figure.Figure` of its own, which a notebook shows inline.
"""

from __future__ import annotations

import io
import math
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import InputError, printable, shown_path

# ---- sizes and fonts ---------------------------------------------------------------------------

#: Figure widths, inches: one column of a two-column page, and the page's text width.
SINGLE = 3.5
DOUBLE = 7.0
#: Height of one panel of a grid, inches, by the number of columns of the grid.
PANEL_HEIGHT = {1: 2.6, 2: 2.3, 3: 2.2}
#: Text sizes, points: axis labels and tick labels, legends (never smaller), titles, figure titles.
FONT = 8.0
LEGEND_FONT = 7.5
TITLE_FONT = 8.5
SUPTITLE_FONT = 9.0
#: Smallest size any text of a figure may have, points (notes and pipe-size labels included).
MIN_FONT = 7.0
#: Line widths, points: traces, limit and reference lines, grid lines.
LINE_WIDTH = 1.3
REFERENCE_WIDTH = 0.9
GRID_ALPHA = 0.35

# ---- colours, line styles, markers -------------------------------------------------------------

#: The Okabe-Ito palette, in the order traces take it (yellow last: faint on white).
PALETTE = ("#0072B2",  # blue
           "#D55E00",  # vermillion
           "#009E73",  # bluish green
           "#CC79A7",  # reddish purple
           "#E69F00",  # orange
           "#56B4E9",  # sky blue
           "#000000",  # black
           "#F0E442")  # yellow
#: Neutral colours: limit and reference lines (:data:`LIMIT`), what is left out (:data:`MUTED`),
#: grid and catalogue lines (:data:`FAINT`).
LIMIT = "#404040"
MUTED = "#A0A0A0"
FAINT = "#D9D9D9"
#: A shaded band (what lies below a required value).
SHADE = "#F0F0F0"
NEUTRALS = (LIMIT, MUTED, FAINT, SHADE, "#000000", "#FFFFFF")
#: Line styles and (hollow) markers, cycled with the colours where traces may coincide.
LINESTYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "x")
#: Markers along a trace: about this many (none on a spiky trace: see :func:`trace_style`).
MARKS_PER_TRACE = 8

#: matplotlib settings of the style (applied while a figure is made and written).
RC = {
    "font.size": FONT, "axes.labelsize": FONT, "axes.titlesize": TITLE_FONT, "xtick.labelsize": FONT,
    "ytick.labelsize": FONT, "legend.fontsize": LEGEND_FONT, "figure.titlesize": SUPTITLE_FONT,
    "axes.formatter.useoffset": False, "axes.formatter.limits": (-99, 99), "axes.grid": True,
    "grid.alpha": GRID_ALPHA, "grid.linewidth": 0.6, "lines.linewidth": LINE_WIDTH, "lines.markersize": 4.0,
    "axes.linewidth": 0.7, "legend.frameon": False, "legend.handlelength": 2.4, "legend.borderaxespad": 0.3,
    "svg.fonttype": "none", "svg.hashsalt": "pipeclamp", "pdf.fonttype": 42,
}


#: The colours traces cycle through: the palette without its yellow (too faint for a line on white).
CYCLE = PALETTE[:7]


def color(k: int) -> str:
    """The ``k``-th colour of :data:`CYCLE` (cycled)."""
    return CYCLE[k % len(CYCLE)]


def trace_style(k: int, markers: bool = False, n: int | None = None, of: int = 1) -> dict:
    """Keyword arguments of ``ax.plot`` for trace ``k`` of a panel: its own colour and line style,
    and with ``markers`` a hollow marker of its own, about :data:`MARKS_PER_TRACE` along a trace of
    ``n`` points, staggered among the ``of`` traces so that coinciding traces do not hide each
    other's marks. Give no markers on spiky data (marks there only clutter)."""
    style = dict(color=color(k), linestyle=LINESTYLES[k % len(LINESTYLES)], linewidth=LINE_WIDTH)
    if markers:
        step = max(1, (n or MARKS_PER_TRACE) // MARKS_PER_TRACE)
        style.update(marker=MARKERS[k % len(MARKERS)], markersize=4.5, markerfacecolor="white",
                     markeredgewidth=1.0, markevery=(min(max((n or 1) - 1, 0), (k * step) // max(of, 1)), step))
    return style


def limit_style(upper: bool = True) -> dict:
    """A limit's line: dark grey, dashed for an upper limit, dotted for a lower one."""
    return dict(color=LIMIT, linestyle="--" if upper else ":", linewidth=REFERENCE_WIDTH)


# ---- units and labels --------------------------------------------------------------------------

#: Factors from SI to the unit a person reads, by unit: N -> kN is x1e-3.
UNITS = {"N": 1.0, "kN": 1e-3, "MN": 1e-6, "Pa": 1.0, "kPa": 1e-3, "MPa": 1e-6, "bar": 1e-5, "m": 1.0, "mm": 1e3,
         "m/s": 1.0, "mm/s": 1e3, "m/s^2": 1.0, "m/s^3": 1.0, "rad/s": 1.0,
         "rad/s^2": 1.0, "deg/s": 180.0 / math.pi, "1/s": 1.0, "Hz": 1.0, "%": 100.0, "m^3/s": 1.0, "L/min": 6e4, "rad": 1.0, "deg": 180.0 / math.pi, "s": 1.0,
         "ms": 1e3, "N*m": 1.0, "kN*m": 1e-3, "J": 1.0, "kJ": 1e-3, "W": 1.0, "kW": 1e-3, "-": 1.0}
#: The SI unit each reading unit converts from.
SI_OF = {"kN": "N", "MN": "N", "kPa": "Pa", "MPa": "Pa", "bar": "Pa", "mm": "m", "mm/s": "m/s", "L/min": "m^3/s",
         "deg": "rad", "ms": "s", "kN*m": "N*m", "kJ": "J", "kW": "W"}
#: How a dimensionless quantity's unit is written.
DIMENSIONLESS = "-"


def unit_text(unit) -> str:
    """A unit as an axis label shows it: ``"-"`` for a dimensionless quantity (``None``, ``""``, ``"1"``)."""
    return DIMENSIONLESS if unit in (None, "", "1", "(1)", "-") else str(unit)


def label(quantity: str, unit=None) -> str:
    """An axis label: the quantity and its unit once, ``"cylinder force F (kN)"``; ``"-"`` for none."""
    return f"{label_text(quantity)} ({label_text(unit_text(unit))})"


def scale_to(unit: str) -> float:
    """The factor from SI to ``unit`` (``scale_to("kN") == 1e-3``)."""
    try:
        return UNITS[unit]
    except KeyError:
        raise ValueError(f"unknown unit {unit!r}: one of {', '.join(UNITS)}") from None


def _peak(values) -> float:
    """The largest finite magnitude of ``values`` (a number, an array, or a list of arrays)."""
    if isinstance(values, (list, tuple)):
        return max((_peak(v) for v in values), default=0.0)
    a = np.abs(np.asarray(values, dtype=float).ravel())
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else 0.0


def force_scale(values_N) -> tuple[float, str]:
    """(factor, unit) for forces in N: kN from 1 kN up, N below."""
    return (1e-3, "kN") if _peak(values_N) >= 1e3 else (1.0, "N")


def pressure_scale(values_Pa) -> tuple[float, str]:
    """(factor, unit) for pressures in Pa: MPa from 0.1 MPa up, kPa below."""
    return (1e-6, "MPa") if _peak(values_Pa) >= 1e5 else (1e-3, "kPa")


def length_scale(values_m) -> tuple[float, str]:
    """(factor, unit) for lengths in m: mm up to 10 m, m beyond."""
    return (1e3, "mm") if _peak(values_m) < 10.0 else (1.0, "m")


def si_scale(values, si_unit: str) -> tuple[float, str]:
    """(factor, unit) for ``values`` in ``si_unit``: forces, pressures and lengths as the helpers above
    choose; energies and powers in k from 10 k up; anything else as it is."""
    if si_unit == "N":
        return force_scale(values)
    if si_unit == "Pa":
        return pressure_scale(values)
    if si_unit == "m":
        return length_scale(values)
    if si_unit in ("J", "W", "N*m") and _peak(values) >= 1e4:
        return 1e-3, "k" + si_unit
    return 1.0, unit_text(si_unit)


def label_text(text) -> str:
    """``text`` (a name from a design file, ...) as matplotlib shows it literally: printable, and no
    ``$`` starting mathematics."""
    return printable(text).replace("$", r"\$")


# ---- figures -----------------------------------------------------------------------------------

@contextmanager
def style():
    """matplotlib's settings of the style (:data:`RC`) for the block (making or writing a figure)."""
    import matplotlib

    with matplotlib.rc_context(RC):
        yield


def grid_shape(panels: int, width: float = DOUBLE) -> tuple[int, int]:
    """(rows, columns) of a grid of ``panels``: one column at :data:`SINGLE` width (up to 3 columns
    from 5 in), 2 or 3 columns on a page's width; the last row's panels widen so that no cell is empty."""
    if panels < 1:
        raise ValueError("a figure has at least one panel")
    most = 1 if width < 5.0 else 3
    if panels <= most:
        cols = panels
    elif panels == 4 or most < 3:
        cols = min(2, most)
    elif panels % 3 == 0 or panels >= 10:
        cols = 3
    else:
        cols = 2
    return math.ceil(panels / cols), cols


def new_figure(rows: int | None = None, cols: int | None = None, width: float = DOUBLE, height: float | None = None,
               panels: int | None = None, legend_space: float = 0.0, title: bool = True, **kw):
    """(Figure, axes): a figure ``width`` inches wide (:data:`SINGLE`, :data:`DOUBLE`) with a grid of
    axes. Give ``panels`` (the grid follows :func:`grid_shape`: ``panels`` axes, the last row's axes
    widened to fill it) or ``rows`` and ``cols`` (``rows * cols`` axes). ``height`` defaults to
    :data:`PANEL_HEIGHT` per row plus room for a figure title and ``legend_space`` inches for a legend
    under the grid. ``axes`` is a flat list, in reading order. Layout is constrained (nothing overlaps)."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise InputError("figures need matplotlib: pip install matplotlib") from None
    if panels is None:
        rows, cols = rows or 1, cols or 1
        panels = rows * cols
    elif rows is None or cols is None:
        rows, cols = grid_shape(panels, width)
    if rows * cols < panels or (rows - 1) * cols >= panels:
        raise ValueError(f"{panels} panels do not fill a {rows} x {cols} grid")
    if height is None:
        height = rows * PANEL_HEIGHT.get(cols, 2.0) + (0.3 if title else 0.0) + legend_space
    with style():
        fig = Figure(figsize=(width, height), layout="constrained", **kw)
        last = panels - (rows - 1) * cols  # panels in the last row
        span = math.lcm(cols, last)
        gs = fig.add_gridspec(rows, span)
        axes = []
        for k in range(panels):
            r, c = divmod(k, cols)
            n = cols if r < rows - 1 else last
            w = span // n
            axes.append(fig.add_subplot(gs[r, c * w:(c + 1) * w]))
        for ax in axes:
            _style_axes(ax)
    return fig, axes


def _style_axes(ax) -> None:
    from cycler import cycler

    ax.set_prop_cycle(cycler(color=list(CYCLE)) + cycler(linestyle=[LINESTYLES[k % len(LINESTYLES)] for k in range(len(CYCLE))]))
    ax.grid(True, alpha=GRID_ALPHA, linewidth=0.6)
    ax.tick_params(labelsize=FONT)


def legend(ax, loc: str = "best", force: bool = False, outside: bool = False, **kw):
    """The axis' legend at :data:`LEGEND_FONT` pt, or none when it would have one entry (a single trace
    says what it is in the axis label; ``force`` draws it anyway). ``outside``: beside the axis, right."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles or (len(handles) < 2 and not force):
        return None
    kw.setdefault("fontsize", LEGEND_FONT)
    if not outside and _entry_width(labels) > 0.95 * _axes_width(ax):  # it would overflow the axis: under it
        return legend_below(ax, **kw)
    if outside:
        kw.setdefault("bbox_to_anchor", (1.02, 1.0))
        loc = "upper left"
    return ax.legend(handles, labels, loc=loc, **kw)


def _axes_width(ax) -> float:
    """The axis' width, pt (as laid out before drawing)."""
    return ax.get_position().width * ax.get_figure().get_size_inches()[0] * 72.0


def _entry_width(labels) -> float:
    """The width of a legend's widest entry, pt (line sample and gaps included), about."""
    longest = max((len(line) for t in labels for line in str(t).split("\n")), default=0)
    return longest * 0.55 * LEGEND_FONT + 30.0


def legend_below(ax, **kw):
    """The axis' legend under it (below its x label), at :data:`LEGEND_FONT` pt, in as many columns
    (one or two) as the axis' width takes, long entries broken into lines: never wider than the axis."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    fig = ax.get_figure()
    avail = ax.get_position().width * fig.get_size_inches()[0] * 72.0
    handle = 30.0  # the line sample and the gaps, pt
    chars = max(10, int((avail - handle) / (0.55 * LEGEND_FONT)))
    labels = [_wrap(t, (avail - handle) / 72.0, 0.55 / 0.52 * LEGEND_FONT) if len(t) > chars else t for t in labels]
    longest = max(len(line) for t in labels for line in t.split("\n"))
    ncol = 2 if len(labels) > 1 and 2 * (longest * 0.55 * LEGEND_FONT + handle) <= avail else 1
    kw.setdefault("fontsize", LEGEND_FONT)
    leg = ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=4.0, ncol=ncol,
                    handlelength=2.0, columnspacing=1.0, **kw)
    rows = math.ceil(len(labels) / ncol)
    leg._pipeclamp_lines = rows + sum(t.count("\n") for t in labels)  # its height in lines, for finish()
    return leg


def figure_legend(fig, handles, labels, ncol: int | None = None, **kw):
    """One legend for the whole figure under its panels (the traces every panel shares: the runs)."""
    if not handles:
        return None
    kw.setdefault("fontsize", LEGEND_FONT)
    ncol = ncol or max(1, min(len(labels), 4, int(60 // max(len(max(labels, key=len)), 1))))
    return fig.legend(handles, labels, loc="outside lower center", ncol=ncol, **kw)


def note(ax, text: str, where: str = "upper left") -> None:
    """A short note in a corner of the axis (what is clipped, what a value is), :data:`MIN_FONT` pt."""
    x = 0.02 if "left" in where else 0.98
    y = 0.97 if "upper" in where else 0.03
    ax.text(x, y, label_text(text), transform=ax.transAxes, fontsize=MIN_FONT, ha="left" if "left" in where else "right",
            va="top" if "upper" in where else "bottom", color=LIMIT, style="italic",
            bbox=dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none", alpha=0.8))


def robust_range(values, low: float = 1.0, high: float = 99.0, ratio: float = 1.5, include=()):
    """(lo, hi, clipped_low, clipped_high): the range an axis shows of ``values`` (arrays, as drawn),
    the bulk of spiky data: where the data reach beyond the ``low``..``high`` percentile range (widened
    to take the values ``include``: limit lines, say) by more than ``ratio`` times that range on a
    side, that side ends at the percentile (the spikes run off it), otherwise at the data's end."""
    arrays = [np.asarray(v, dtype=float).ravel() for v in values]
    allv = np.concatenate([a[np.isfinite(a)] for a in arrays]) if arrays else np.array([])
    if not allv.size:
        return math.nan, math.nan, False, False
    lo, hi = float(allv.min()), float(allv.max())
    if allv.size < 20:
        return lo, hi, False, False
    q_lo, q_hi = (float(q) for q in np.percentile(allv, [low, high]))
    for v in include:
        q_lo, q_hi = min(q_lo, v), max(q_hi, v)
    span = q_hi - q_lo
    if span <= 0:
        return lo, hi, False, False
    cut_lo, cut_hi = q_lo - lo > ratio * span, hi - q_hi > ratio * span
    return (q_lo if cut_lo else lo), (q_hi if cut_hi else hi), cut_lo, cut_hi


def mark_clipped(ax, traces, unit: str = "") -> str:
    """Mark where ``traces`` ([(x, y), ...] as drawn) leave the axis' y limits: a triangle at the edge
    where each stretch off the axis begins. Returns a note of the peaks (``"off scale: 55, -113 N"``),
    empty when no trace leaves the axis, for the caller to show (:func:`note`, or under the title)."""
    from matplotlib.transforms import blended_transform_factory

    view_lo, view_hi = ax.get_ylim()
    tr = blended_transform_factory(ax.transData, ax.transAxes)
    tops, bottoms = [], []
    for x, y in traces:
        x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
        for mask, edge, mark, peaks in ((y > view_hi, 0.985, "^", tops), (y < view_lo, 0.015, "v", bottoms)):
            if not np.any(mask):
                continue
            starts = np.flatnonzero(mask & ~np.concatenate(([False], mask[:-1])))  # one mark per stretch
            ax.plot(x[starts], np.full(starts.size, edge), linestyle="none", marker=mark, markersize=4, color=LIMIT,
                    transform=tr, clip_on=False, label="_off scale")
            peaks.append(float(np.max(y[mask])) if mark == "^" else float(np.min(y[mask])))
    parts = ([f"{max(tops):.3g}"] if tops else []) + ([f"{min(bottoms):.3g}"] if bottoms else [])
    unit = "" if unit in (DIMENSIONLESS, None) else unit
    return f"off scale: {', '.join(parts)}" + (f" {unit}" if unit else "") if parts else ""


def clip_spikes(ax, traces, unit: str = "", low: float = 1.0, high: float = 99.0, ratio: float = 1.5,
                include=()) -> bool:
    """y limits that serve the bulk of spiky ``traces`` ([(x, y), ...] as drawn, :func:`robust_range`):
    the spikes stay drawn but run off the axis, marked at its edge with their peaks noted
    (:func:`mark_clipped`). Returns whether anything was clipped (otherwise the limits are left alone)."""
    lo, hi, cut_lo, cut_hi = robust_range([y for _, y in traces], low, high, ratio, include)
    if not (cut_lo or cut_hi):
        return False
    span = hi - lo
    ax.set_ylim(lo - (0.15 if cut_lo else 0.05) * span, hi + (0.15 if cut_hi else 0.05) * span)
    text = mark_clipped(ax, traces, unit)
    if text:
        note(ax, text, "lower right")
    return bool(text)


def _flat_fix(get, set_, autoscale_on) -> None:
    """A flat range (its span below a millionth of its values) widened around its value."""
    lo, hi = get()
    mid = 0.5 * (lo + hi)
    size = max(abs(lo), abs(hi))
    if autoscale_on and size > 0 and hi - lo < 1e-6 * size:
        d = 0.1 * abs(mid)
        set_(mid - d, mid + d)
    elif autoscale_on and size == 0 and hi - lo == 0:
        set_(-1.0, 1.0)


def _wrap(text: str, inches: float, size: float) -> str:
    """``text`` broken into lines that fit ``inches`` at ``size`` pt (a character about half its size wide)."""
    import textwrap

    width = max(12, int(inches * 72 / (0.52 * size)))
    lines = [textwrap.fill(part, width, break_on_hyphens=False) if len(part) > width else part
             for part in text.split("\n")]
    return "\n".join(lines)


def _grow_for_legends(fig) -> None:
    """Make the figure taller by what the legends under its axes (:func:`legend_below`) take, row by
    row of its grid (the tallest of each row), so that the panels keep their height; once."""
    if getattr(fig, "_pipeclamp_grown", False):
        return
    fig._pipeclamp_grown = True
    rows: dict = {}
    for ax in fig.get_axes():
        leg = ax.get_legend()
        lines = getattr(leg, "_pipeclamp_lines", 0) if leg is not None else 0
        spec = ax.get_subplotspec() if hasattr(ax, "get_subplotspec") else None
        if lines and spec is not None:
            row = spec.rowspan.start
            rows[row] = max(rows.get(row, 0), lines)
    extra = sum(0.16 + 0.135 * n for n in rows.values())
    if extra:
        w, h = fig.get_size_inches()
        fig.set_size_inches(w, min(h + extra, max(h, 10.5)))


def finish(fig):
    """Make ``fig`` obey the style, whatever drew on it, and return it: no offset and no scientific
    notation on any axis, a flat trace on an axis around its value, the sizes of the style's texts
    (ticks and labels :data:`FONT`, titles :data:`TITLE_FONT`, legends at least :data:`LEGEND_FONT`,
    notes at least :data:`MIN_FONT`), titles and y labels wrapped to their axis. :func:`save` calls
    it; call it before showing a figure."""
    from matplotlib.ticker import ScalarFormatter

    _grow_for_legends(fig)
    fw, fh = fig.get_size_inches()
    for ax in fig.get_axes():
        if not ax.axison:
            continue
        _flat_fix(ax.get_ylim, ax.set_ylim, ax.get_autoscaley_on())
        _flat_fix(ax.get_xlim, ax.set_xlim, ax.get_autoscalex_on())
        for axis in (ax.xaxis, ax.yaxis):
            fmt = axis.get_major_formatter()
            if isinstance(fmt, ScalarFormatter):
                fmt.set_useOffset(False)
                fmt.set_scientific(False)
            axis.label.set_fontsize(FONT)
        ax.tick_params(labelsize=FONT)
        pos = ax.get_position()
        ax.title.set_fontsize(TITLE_FONT)
        ax.title.set_text(_wrap(ax.title.get_text(), 0.85 * pos.width * fw, TITLE_FONT))
        ax.yaxis.label.set_text(_wrap(ax.yaxis.label.get_text(), 0.9 * pos.height * fh, FONT))
        ax.xaxis.label.set_text(_wrap(ax.xaxis.label.get_text(), pos.width * fw, FONT))
        leg = ax.get_legend()
        if leg is not None:
            for t in leg.get_texts():
                t.set_fontsize(max(t.get_fontsize(), LEGEND_FONT))
        for t in ax.texts:
            t.set_fontsize(max(t.get_fontsize(), MIN_FONT))
    for leg in fig.legends:
        for t in leg.get_texts():
            t.set_fontsize(max(t.get_fontsize(), LEGEND_FONT))
    if fig._suptitle is not None:
        fig._suptitle.set_fontsize(SUPTITLE_FONT)
    return fig


def suptitle(fig, text: str) -> None:
    """The figure's title (what was run), :data:`SUPTITLE_FONT` pt, wrapped to the figure's width."""
    import textwrap

    width = int(fig.get_size_inches()[0] * 72 / (0.55 * SUPTITLE_FONT))
    fig.suptitle("\n".join(textwrap.wrap(text, width, break_on_hyphens=False)) or text, fontsize=SUPTITLE_FONT)


# ---- files -------------------------------------------------------------------------------------

#: Figure formats by file extension (.pdf and .svg are vector figures).
FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
#: Resolution of a written figure, dots per inch (``--dpi``); the range it may take.
DPI = 100
DPI_RANGE = (50, 600)
#: Metadata that would make two writes of one figure differ (dates), left out.
_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None}, "svg": {"Date": None}}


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


def render(fig, fmt: str, dpi: int = DPI) -> bytes:
    """The bytes of ``fig`` (finished) as ``fmt`` (png, pdf, svg) at ``dpi``; the same bytes each time."""
    finish(fig)
    buf = io.BytesIO()
    with style():
        fig.savefig(buf, format=fmt, dpi=check_dpi(dpi), metadata=_METADATA.get(fmt))
    return buf.getvalue()


def save(fig, path, dpi: int = DPI, option: str = "--plot") -> Path:
    """Write ``fig`` (:func:`finish`\\ ed) to exactly ``path`` (the format from its extension: .png at
    ``dpi``, or a vector .pdf or .svg) atomically, and return the path."""
    from .outdir import write_file

    p = check_plot_path(path, option)
    return write_file(p, render(fig, FORMATS[p.suffix.lower()], dpi), option)
