"""Figures of a study: the metrics of its designs (:func:`sweep_plot`), and a Pareto front
(:func:`pareto_plot`), in the style of :mod:`pipeclamp.figstyle`.

Axes are labelled from the columns' metadata (:func:`column_label`): the quantity in words and its
unit once (``clamping force, least over the pipes (kN)``, not ``clamp_force_N (N)``), forces in kN
and lengths in mm where they read better. A sweep draws each metric (not its by-products: where a
least value is, a force per pipe, the time of a peak) against the first varied field, the second
varied field as the points' colour; designs that do not assemble or miss the constraints are grey
crosses, named in the legend.
"""

from __future__ import annotations

import re

import numpy as np

from .. import figstyle as fs
from ..figstyle import DPI, label_text

#: Most points drawn (a random subset of larger studies, the same one each time).
MAX_POINTS = 200_000
#: A metric's name in words, for its axis.
WORDS = {
    "swing": "swing of the arm",
    "min_transmission_angle": "least transmission angle",
    "peak_force": "peak cylinder force",
    "min_time": "minimum move time over the stroke",
    "clamp_force": "clamping force, least over the pipes",
    "clamp_force_seated": "clamping force seated, least over the pipes",
    "reach_od_min": "smallest pipe reached (outside diameter)",
    "reach_od_max": "largest pipe reached (outside diameter)",
    "natural_frequency": "lowest hydraulic natural frequency",
}
#: Unit tokens of column names, longest first (``clamp_force_N`` -> ``clamp_force`` and N).
_TOKENS = {"m3_s_Pa": "m^3/(s*Pa)", "kg_m2": "kg*m^2", "kg_m3": "kg/m^3", "m3_s": "m^3/s", "N_s_m": "N*s/m",
           "m_s": "m/s", "rad_m": "rad/m", "rad_s": "rad/s", "N_m": "N/m", "m3": "m^3", "rad": "rad", "deg": "deg",
           "kg": "kg", "Hz": "Hz", "Pa": "Pa", "N": "N", "m": "m", "s": "s"}
#: Columns that are a metric's by-products, not metrics of their own.
BY_PRODUCT = re.compile(r"(_at_m|^peak_force_time_s|\[.*\])$")


def _subset(n: int) -> np.ndarray:
    if n <= MAX_POINTS:
        return np.arange(n)
    return np.sort(np.random.default_rng(0).choice(n, MAX_POINTS, replace=False))


def split_column(col: str, unit: str | None = None) -> tuple[str, str, str]:
    """(name, SI unit, pipe) of a results column: ``clamp_force_N[5in]`` -> (clamp_force, N, 5in)."""
    pipe = ""
    m = re.fullmatch(r"(.*)\[(.+)\]", col)
    if m:
        col, pipe = m.group(1), m.group(2)
    for token, u in sorted(_TOKENS.items(), key=lambda kv: -len(kv[0])):
        if col.endswith("_" + token) and (unit is None or unit in ("", u)):
            return col[: -len(token) - 1], u, pipe
    return col, unit or "", pipe


def column_label(col: str, unit: str | None = None, values=None, pipes=()) -> tuple[str, float]:
    """(axis label, factor from SI) of a results column: the quantity in words (:data:`WORDS`; a
    field by its name), its unit once, N as kN and m as mm where ``values`` read better so, ``-`` for
    a dimensionless one; the clamping force says which ``pipes`` it is the least over."""
    name, si, pipe = split_column(col, unit)
    words = WORDS.get(name, name)
    if name in ("clamp_force", "clamp_force_seated") and pipes and not pipe:
        words = f"{WORDS[name].split(',')[0]}, least over {', '.join(pipes)}"
    if pipe:
        words = f"{WORDS.get(name, name).split(',')[0]}, pipe {pipe}"
    v = np.asarray(values, dtype=float) if values is not None else np.array([])
    v = v[np.isfinite(v)] if v.size else v
    if si in ("N", "Pa", "m", "J", "W"):
        f, u = fs.si_scale(v if v.size else np.array([1.0]), si)
    else:
        f, u = 1.0, fs.unit_text(si)
    return fs.label(words, u), f


def _pipes_of(cols) -> list[str]:
    names = [m.group(1) for c in cols for m in [re.fullmatch(r"clamp_force(?:_seated)?_N\[(.+)\]", c)] if m]
    return list(dict.fromkeys(names))


def _metric_columns(cols, units: dict, field_columns=()) -> list[str]:
    return [c for c in units if c not in ("assembles", "reason", "feasible", "row", "notes") and c not in field_columns
            and c in cols and np.asarray(cols[c]).dtype.kind == "f" and not BY_PRODUCT.search(c)]


def _second_field(ax, x, y, z, zlabel: str, scale: float, good: np.ndarray):
    """The feasible points coloured by the second varied field ``z``: a palette colour per value
    (up to seven values, in the legend) or a sequential colour map with a colour bar."""
    values = np.unique(z[good & np.isfinite(z)])
    if values.size <= len(fs.CYCLE):
        for k, v in enumerate(values):
            sel = good & (z == v)
            ax.scatter(x[sel], y[sel], s=9, color=fs.color(k), marker=fs.MARKERS[k % len(fs.MARKERS)],
                       label=label_text(f"{zlabel.rsplit(' (', 1)[0]} = {v * scale:.4g}"
                                        f" {zlabel.rsplit(' (', 1)[1].rstrip(')')}"), linewidths=0.8)
        return None
    return ax.scatter(x[good], y[good], s=6, c=z[good] * scale, cmap="viridis", label="feasible")


def sweep_plot(cols, plan, path, dpi: int = DPI):
    """Each metric against the first varied field (or, without one, against the row), the second
    varied field as colour, the designs that do not assemble or meet the constraints as grey crosses;
    written to ``path`` (.png at ``dpi``, .pdf, .svg)."""
    from matplotlib.lines import Line2D

    units = plan.units
    metric_cols = _metric_columns(cols, units, plan.field_columns)
    axes_cols = [a.field.column for a in plan.study.space.axes]
    x_col = axes_cols[0] if axes_cols else "row"
    z_col = axes_cols[1] if len(axes_cols) > 1 else None
    feasible = "feasible" in cols
    good = np.asarray(cols.get("feasible", cols["assembles"]), dtype=bool)
    sub = _subset(len(cols["row"]))
    g = good[sub]
    x_si = np.asarray(cols[x_col], dtype=float)[sub]
    xlabel, xf = column_label(x_col, units.get(x_col), x_si) if x_col != "row" else (fs.label("row", "-"), 1.0)
    x = x_si * xf
    z = zlabel = zf = None
    if z_col is not None:
        z_si = np.asarray(cols[z_col], dtype=float)[sub]
        zlabel, zf = column_label(z_col, units.get(z_col), z_si)
        z = z_si
    pipes = _pipes_of(cols)
    fig, axs = fs.new_figure(panels=max(len(metric_cols), 1), legend_space=0.35)
    mappable = None
    for ax, c in zip(axs, metric_cols):
        y_si = np.asarray(cols[c], dtype=float)[sub]
        ylabel, yf = column_label(c, units.get(c), y_si, pipes)
        y = y_si * yf
        ax.scatter(x[~g], y[~g], s=9, marker="x", color=fs.MUTED, linewidths=0.7, label="_out")
        if z is None:
            ax.scatter(x[g], y[g], s=9, color=fs.color(0), label="_in")
        else:
            mappable = _second_field(ax, x, y, z, zlabel, zf, g) or mappable
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(ylabel.rsplit(" (", 1)[0].split(",")[0])
    if not metric_cols:
        axs[0].text(0.5, 0.5, "no metric to draw", transform=axs[0].transAxes, ha="center")
        axs[0].set_xlabel(xlabel)
        axs[0].set_ylabel(fs.label("metric", "-"))
        axs[0].set_title("no metric")
    handles, labels = (axs[0].get_legend_handles_labels() if z is not None and mappable is None else ([], []))
    if z is None:
        handles, labels = [Line2D([], [], linestyle="none", marker="o", markersize=4, color=fs.color(0))], \
            ["feasible" if feasible else "assembles"]
    handles.append(Line2D([], [], linestyle="none", marker="x", markersize=4, color=fs.MUTED))
    labels.append("misses the constraints or does not assemble" if feasible else "does not assemble")
    fs.figure_legend(fig, handles, labels, ncol=min(4, len(labels)))
    if mappable is not None:
        cb = fig.colorbar(mappable, ax=axs, location="right", shrink=0.8, aspect=30)
        cb.set_label(zlabel, fontsize=fs.FONT)
        cb.ax.tick_params(labelsize=fs.FONT)
    others = axes_cols[2:]
    cons = "; ".join(c.text for c in plan.constraints) if plan.constraints else ""
    fs.suptitle(fig, f"sweep of hand {label_text(plan.study.hand)}: {len(cols['row']):,} designs, "
                     f"{int(good.sum()):,} {'feasible' if feasible else 'assembled'}"
                     + (f" ({label_text(cons)})" if cons else "")
                     + (f"; also varied, not shown: {', '.join(split_column(o)[0] for o in others)}" if others else ""))
    return fs.save(fig, path, dpi=dpi)


def pareto_plot(cols, idx, names, signs, units, path, dpi: int = DPI):
    """The candidates and the front in the plane of the first two objectives (one objective: its values
    against the row), the designs that are not candidates as grey crosses; written to ``path``."""
    from .pareto import candidates

    ok = candidates(cols)
    fig, (ax,) = fs.new_figure(panels=1, width=fs.SINGLE * 1.4, height=3.6)
    sub = _subset(len(cols["row"]))
    mask = ok[sub]
    pipes = _pipes_of(cols)
    x_si = np.asarray(cols[names[0]], dtype=float)
    xl, xf = column_label(names[0], units.get(names[0]), x_si[ok], pipes)
    if len(names) > 1:
        y_si = np.asarray(cols[names[1]], dtype=float)
        yl, yf = column_label(names[1], units.get(names[1]), y_si[ok], pipes)
    else:
        y_si, yl, yf = np.asarray(cols["row"], dtype=float), fs.label("row", "-"), 1.0
    x, y = x_si * xf, y_si * yf

    def sense(label, sign):
        head, unit = label.rsplit(" (", 1)
        return f"{head}, {'minimized' if sign > 0 else 'maximized'} ({unit}"

    out = ~mask & np.isfinite(x[sub]) & np.isfinite(y[sub])
    feasible = "feasible" in cols
    ax.scatter(x[sub][out], y[sub][out], s=9, marker="x", linewidths=0.7, color=fs.MUTED,
               label="infeasible (constraints)" if feasible else "does not assemble")
    ax.scatter(x[sub][mask], y[sub][mask], s=8, color=fs.color(0), label="feasible" if feasible else "candidates")
    order = np.argsort(x[idx])
    ax.plot(x[idx][order], y[idx][order], marker="o", markersize=4.5, markerfacecolor="white", color=fs.color(1),
            linewidth=1.2, label=f"non-dominated ({len(idx)})")
    ax.set_xlabel(sense(xl, signs[0]))
    ax.set_ylabel(sense(yl, signs[1]) if len(names) > 1 else yl)
    ax.set_title(f"Pareto front: {len(idx)} of {int(ok.sum()):,} {'feasible' if feasible else 'assembled'} designs")
    fs.legend_below(ax)
    fs.suptitle(fig, "the non-dominated designs of a sweep")
    return fs.save(fig, path, dpi=dpi)


def sensitivity_plot(summary: dict, path, dpi: int = DPI):
    """Bars of each metric's indices per field (Sobol: S1 and ST with their 95 % confidence intervals;
    Morris: mu* with its interval, and sigma), one panel per metric; written to ``path``."""
    metrics = summary["metrics"]
    fig, axes = fs.new_figure(panels=len(metrics))
    sobol = summary["method"] == "sobol"
    for ax, m in zip(axes, metrics):
        names = [label_text(i["field"]) for i in m["indices"]]
        x = np.arange(len(names))
        pairs = (("S1", "first order S1"), ("ST", "total ST")) if sobol else (("mu_star", "mu*"), ("sigma", "sigma"))
        for k, (key, text) in enumerate(pairs):
            vals = [i[key] for i in m["indices"]]
            err = [i.get(f"{key}_conf", 0.0) for i in m["indices"]]
            ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, yerr=err, capsize=2, color=fs.color(k), label=text)
        ax.set_xticks(x, names)
        ax.set_ylabel("index" if sobol else fs.label("effect", m["unit"] or None))
        ax.set_title(label_text(m["column"]))
        fs.legend(ax)
    fs.suptitle(fig, f"{summary['method']} sensitivity of hand {label_text(summary['hand'])}: "
                     f"{summary['designs']:,} designs")
    return fs.save(fig, path, dpi=dpi)


def tolerance_plot(summary: dict, values: dict, path, dpi: int = DPI):
    """A histogram of each metric over the Monte Carlo samples, its 1, 50 and 99 % quantiles marked;
    ``values``: column -> the samples' values; written to ``path``."""
    metrics = summary["metrics"]
    fig, axes = fs.new_figure(panels=len(metrics))
    for ax, m in zip(axes, metrics):
        v = np.asarray(values[m["column"]], dtype=float)
        v = v[np.isfinite(v)]
        ax.hist(v, bins=min(60, max(10, int(np.sqrt(v.size)))), color=fs.color(0))
        for q, style in ((m["q01"], ":"), (m["q50"], "-"), (m["q99"], ":")):
            ax.axvline(q, color=fs.color(1), linestyle=style, linewidth=1.0)
        ax.set_xlabel(fs.label(label_text(m["column"]), m["unit"] or None))
        ax.set_ylabel("samples")
    fs.suptitle(fig, f"tolerances of hand {label_text(summary['hand'])}: {summary['count']:,} samples "
                     f"({summary['distribution']})")
    return fs.save(fig, path, dpi=dpi)
