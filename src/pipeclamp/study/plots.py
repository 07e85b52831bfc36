"""Figures of a study: the metrics of its designs, and a Pareto front."""

from __future__ import annotations

import numpy as np

from ..plots import new_figure, save_figure

#: Most points drawn (a random subset of larger studies, the same one each time).
MAX_POINTS = 200_000


def _subset(n: int) -> np.ndarray:
    if n <= MAX_POINTS:
        return np.arange(n)
    return np.sort(np.random.default_rng(0).choice(n, MAX_POINTS, replace=False))


def _label(col: str, units: dict) -> str:
    u = units.get(col, "")
    text = f"{col} ({u})" if u else col
    return text.replace("$", r"\$")  # a column's name is text, never mathtext


def sweep_plot(cols, plan, path):
    """Each metric against the first varied field (or, without one, against the row), the designs that
    do not assemble or meet the constraints in grey; written to ``path``."""
    units = plan.units
    metric_cols = [c for c in units if c not in ("assembles", "reason") and c not in plan.field_columns
                   and c in cols and np.asarray(cols[c]).dtype.kind == "f" and not c.endswith(("_at_m", "_time_s"))]
    axes_cols = [a.field.column for a in plan.study.space.axes]
    x_col = axes_cols[0] if axes_cols else "row"
    good = np.asarray(cols.get("feasible", cols["assembles"]), dtype=bool)
    sub = _subset(len(cols["row"]))
    k = max(len(metric_cols), 1)
    ncol = min(k, 3)
    nrow = -(-k // ncol)
    fig = new_figure(figsize=(4.6 * ncol, 3.4 * nrow))
    axs = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False)).ravel()
    x = np.asarray(cols[x_col], dtype=float)[sub]
    g = good[sub]
    for ax, c in zip(axs, metric_cols):
        y = np.asarray(cols[c], dtype=float)[sub]
        ax.scatter(x[~g], y[~g], s=3, color="0.75", label="infeasible" if "feasible" in cols else "")
        ax.scatter(x[g], y[g], s=3, color="C0", label="feasible" if "feasible" in cols else "")
        ax.set_xlabel(_label(x_col, units))
        ax.set_ylabel(_label(c, units))
        ax.set_title(c.replace("$", r"\$"), fontsize=9)
    for ax in axs[len(metric_cols):]:
        ax.set_visible(False)
    fig.suptitle(f"sweep of hand {plan.study.hand}: {len(cols['row']):,} designs", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def pareto_plot(cols, idx, names, signs, units, path):
    """The candidates and the front in the plane of the first two objectives (one objective: its values
    against the row); written to ``path``."""
    from .pareto import candidates

    ok = candidates(cols)
    fig = new_figure(figsize=(6.0, 4.6))
    ax = fig.subplots()
    x = np.asarray(cols[names[0]], dtype=float)
    y = np.asarray(cols[names[1]], dtype=float) if len(names) > 1 else np.asarray(cols["row"], dtype=float)
    sub = _subset(len(x))
    mask = ok[sub]
    ax.scatter(x[sub][mask], y[sub][mask], s=3, color="0.7", label="candidates")
    order = np.argsort(x[idx])
    ax.plot(x[idx][order], y[idx][order], "o-", color="C3", markersize=3, linewidth=1, label="non-dominated")
    ax.set_xlabel(_label(names[0], units) + (" (minimized)" if signs[0] > 0 else " (maximized)"))
    ax.set_ylabel(_label(names[1], units) + (" (minimized)" if signs[1] > 0 else " (maximized)") if len(names) > 1
                  else "row")
    ax.legend(fontsize=8)
    ax.set_title(f"Pareto front: {len(idx)} of {int(ok.sum()):,} designs", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
