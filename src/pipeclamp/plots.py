"""Figures after the paper's (matplotlib figures: shown in a notebook, or written to a file).

For each hand of a run, a row of panels: piston displacement and velocity against time (the
paper's Figs. 7, 9, 11; the velocity is the piston speed of Fig. 14), the arm's angular velocity
and acceleration against time (Figs. 8a, 10a, 12a; the angular rates of Fig. 16) and against the
piston displacement (Figs. 8b, 10b, 12b), the driving force (Fig. 15; with a pipe in the claws also
the clamping force) and, for the multibody model, the joint reactions (Fig. 17). Axes carry their
units.
"""

from __future__ import annotations

import io
from pathlib import Path

from .errors import InputError, shown_path

#: Figure formats by file extension.
FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}


def check_plot_path(path, option: str = "--plot") -> Path:
    """A figure's file name, checked before any work: a supported extension (.png, .pdf, .svg) in a
    writable folder. The figure is written to exactly this path."""
    from .outdir import check_file

    p = check_file(path, option)
    if p.suffix.lower() not in FORMATS:
        raise InputError(f"{option} {shown_path(p)}: the extension must be one of {', '.join(FORMATS)}")
    return p


def new_figure(**kw):
    """A matplotlib Figure of its own (no pyplot, no global backend: a notebook shows it inline)."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise InputError("figures need matplotlib: pip install matplotlib") from None
    return Figure(**kw)


def plot_runs(runs, path=None, limits: dict | None = None):
    """The figure of ``runs`` (Simulation objects): written to ``path`` (.png, .pdf, .svg) and the path
    returned, or, without a path, the matplotlib Figure (a notebook shows it).

    ``limits``: lines to draw, {column: [(value, label), ...]} with the columns ``force`` (N),
    ``sdot`` (m/s) and ``sddot`` (m/s^2); given one for ``sddot``, a panel of the piston's
    acceleration is added.
    """
    limits = limits or {}
    multibody = any("friction_power" in r.columns() for r in runs)
    accel_panel = "sddot" in limits
    ncol = (5 if multibody else 4) + (1 if accel_panel else 0)
    fig = new_figure(figsize=(4.2 * ncol, 3.2 * len(runs)))
    axes = fig.subplots(len(runs), ncol, squeeze=False)
    for row, r in zip(axes, runs):
        c = r.columns()
        t = c["t"]
        ax = row[0]
        ax.plot(t, c["s"] * 1e3, color="C0", label="displacement s")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("piston displacement s (mm)", color="C0")
        ax2 = ax.twinx()
        ax2.plot(t, c["sdot"] * 1e3, color="C1", label="velocity")
        for value, label in limits.get("sdot", []):
            ax2.axhline(value * 1e3, color="C1", linestyle=":", linewidth=1)
            ax2.annotate(f"{label} {value * 1e3:.4g} mm/s", (t[0], value * 1e3), fontsize=6, color="C1")
        ax2.set_ylabel("piston velocity (mm/s)", color="C1")
        ax.set_title(f"{r.hand}: piston")
        ax = row[1]
        ax.plot(t, c["dphi1"], label="arm dphi1/dt (rad/s)")
        ax.plot(t, c["dphi2"], label="coupler dphi2/dt (rad/s)", linestyle="--")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("angular velocity (rad/s)")
        ax2 = ax.twinx()
        ax2.plot(t, c["ddphi1"], color="C3", alpha=0.6, label="arm d2phi1/dt2 (rad/s^2)")
        ax2.set_ylabel("arm angular acceleration (rad/s^2)", color="C3")
        ax.legend(loc="best", fontsize=7)
        ax.set_title(f"{r.hand}: angular rates")
        ax = row[2]
        ax.plot(c["s"] * 1e3, c["ddphi1"], label="arm angular acceleration")
        ax.plot(c["s"] * 1e3, c["dphi1"], label="arm angular velocity (rad/s)", linestyle="--")
        ax.set_xlabel("piston displacement s (mm)")
        ax.set_ylabel("rad/s^2 ; rad/s")
        ax.legend(loc="best", fontsize=7)
        ax.set_title(f"{r.hand}: against displacement")
        ax = row[3]
        ax.plot(t, c["force"], label=f"cylinder force ({r.model})")
        for value, label in limits.get("force", []):
            ax.axhline(value, color="C3", linestyle=":", linewidth=1, label=f"{label} {value:.4g} N")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("driving force (N)")
        ax.legend(loc="best", fontsize=7)
        if "clamp_force" in c:  # a run with a pipe: the clamping force of both claws
            ax2 = ax.twinx()
            ax2.plot(t, c["clamp_force"], color="C2", alpha=0.7)
            ax2.set_ylabel("clamping force, both claws (N)", color="C2")
        ax.set_title(f"{r.hand}: driving force")
        if multibody:
            ax = row[4]
            for k in ("pivot", "arm_coupler", "coupler_rod", "rod_guide"):
                if f"reaction_{k}" in c:
                    ax.plot(t, c[f"reaction_{k}"], label=k)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("joint reaction per claw (N)")
            ax.legend(loc="best", fontsize=7)
            ax.set_title(f"{r.hand}: joint reactions")
        if accel_panel:
            ax = row[-1]
            ax.plot(t, c["sddot"], label="piston acceleration")
            for value, label in limits["sddot"]:
                ax.axhline(value, color="C3", linestyle=":", linewidth=1)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("piston acceleration (m/s^2)")
            ax.set_title(f"{r.hand}: acceleration (limit dotted)")
        for ax in row:
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig if path is None else save_figure(fig, path)


def save_figure(fig, path, option: str = "--plot", dpi: int = 90) -> Path:
    """Write ``fig`` to exactly ``path`` (format from its extension), atomically."""
    from .outdir import write_file

    p = check_plot_path(path, option)
    buf = io.BytesIO()
    fig.savefig(buf, format=FORMATS[p.suffix.lower()], dpi=dpi)
    return write_file(p, buf.getvalue(), option)
