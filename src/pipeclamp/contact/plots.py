"""Figures of the contact: clamping force and contact stroke against pipe size; mechanism quality.

* :func:`clamp_chart` (``pipeclamp clamp --plot``): for each hand with a claw, the clamping force
  (kN, both claws, at the supply pressure) and the contact stroke (mm from the open position)
  against the pipe's outside diameter over the hand's reach, the catalogue sizes marked;
* :func:`quality_plot` (``pipeclamp hands --plot``): transmission angle, mechanical advantage and
  distance to the toggle point over each hand's stroke.
"""

from __future__ import annotations

import numpy as np

from .. import pipes as _pipes
from ..plots import DPI, check_dpi, check_plot_path, label_text, new_figure, save_figure


def _designs(hands) -> str:
    names = list(dict.fromkeys(h.design or "design" for h in hands))
    return label_text(("design " if len(names) == 1 else "designs ") + ", ".join(names))


def _start(path, option: str, dpi) -> int:
    if path is not None:
        check_plot_path(path, option)
    return check_dpi(dpi)


def _save(fig, path, option: str, dpi: int):
    return fig if path is None else save_figure(fig, path, option, dpi=dpi)


def clamp_chart(hands, path=None, pressure: float | None = None, points: int = 41, dpi: int = DPI):
    """The clamping-force and contact-stroke chart of ``hands``: written to ``path`` (.png, .pdf,
    .svg) at ``dpi`` and the path returned, or, without a path, the Figure."""
    from .statics import clamp

    dpi = _start(path, "--plot", dpi)
    hands = list(hands)
    fig = new_figure(figsize=(12, 4.8), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    for k, h in enumerate(hands):
        r = h.reach()
        lo, hi = max(r.od_min, 1e-4), r.od_max
        od = np.linspace(lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo), points)
        res = [clamp(h, float(d), pressure=pressure) for d in od]
        color = f"C{k}"
        ax1.plot(od * 1e3, [c.clamp_force / 1e3 for c in res], color=color, label=f"{h.name} ({h.claw.kind})")
        ax2.plot(od * 1e3, [(c.contact.s_contact - h.stroke[0]) * 1e3 for c in res], color=color, label=h.name)
        ax2.axhline((h.stroke[1] - h.stroke[0]) * 1e3, color=color, linestyle=":", alpha=0.6,
                    label=f"{h.name}: stroke end")
        for j, name in enumerate(r.pipes):
            c = clamp(h, name, pressure=pressure)
            mark = dict(color=color, ms=4, label=f"{h.name}: catalogue pipes" if j == 0 else None)
            ax1.plot(c.contact.pipe.od * 1e3, c.clamp_force / 1e3, "o", **mark)
            ax2.plot(c.contact.pipe.od * 1e3, (c.contact.s_contact - h.stroke[0]) * 1e3, "o", **mark)
    for j, p in enumerate(_pipes.CATALOGUE):
        for ax in (ax1, ax2):
            ax.axvline(p.od * 1e3, color="0.85", lw=0.8, zorder=0, label="catalogue sizes" if j == 0 else None)
        ax2.annotate(p.name, (p.od * 1e3, 0.98), xycoords=("data", "axes fraction"), rotation=90, fontsize=7,
                     ha="right", va="top", color="0.4")
    where = "at the design's supply pressure" if pressure is None else f"at {pressure / 1e6:g} MPa"
    ax1.set_xlabel("pipe outside diameter (mm)")
    ax1.set_ylabel("clamping force, both claws (kN)")
    ax1.set_title(f"clamping force {where}", fontsize=9)
    ax2.set_xlabel("pipe outside diameter (mm)")
    ax2.set_ylabel("contact stroke from the open position (mm)")
    ax2.set_title("contact stroke (dotted: the stroke's end)", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    fig.suptitle(f"clamping force against pipe size | {_designs(hands)}", fontsize=10)
    return _save(fig, path, "--plot", dpi)


def quality_plot(hands, path=None, dpi: int = DPI):
    """The transmission angle, mechanical advantage and toggle distance of ``hands`` over their
    strokes: written to ``path`` (.png, .pdf, .svg) at ``dpi`` and the path returned, or the Figure."""
    from .mechanism import quality

    dpi = _start(path, "--plot", dpi)
    hands = list(hands)
    fig = new_figure(figsize=(13, 4.6), layout="constrained")
    axes = fig.subplots(1, 3)
    for k, h in enumerate(hands):
        q = quality(h)
        x = (q.s - h.stroke[0]) * 1e3
        color = f"C{k}"
        axes[0].plot(x, q.transmission_angle, color=color, label=h.name)
        if np.any(np.isfinite(q.mechanical_advantage)):
            axes[1].plot(x, q.mechanical_advantage, color=color, label=h.name)
        if np.any(np.isfinite(q.toggle_distance)):
            axes[2].plot(x, q.toggle_distance * 1e3, color=color, label=h.name)
    axes[0].axhline(90, color="0.6", lw=0.8, label="90 deg")
    labels = ("transmission angle, arm to coupler (deg)", "mechanical advantage, clamp / cylinder force (1)",
              "rod travel to the toggle point (mm)")
    for ax, lab in zip(axes, labels):
        ax.set_xlabel("rod travel from the stroke start (mm)")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    axes[0].set_title("transmission angle (90 deg best)", fontsize=9)
    axes[1].set_title("mechanical advantage on the pipe touched at s", fontsize=9)
    axes[2].set_title("distance to the toggle (dead) point", fontsize=9)
    fig.suptitle(f"mechanism quality over the stroke | {_designs(hands)}", fontsize=10)
    return _save(fig, path, "--plot", dpi)
