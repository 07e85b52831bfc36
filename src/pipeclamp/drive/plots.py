"""Figures of a drive run (a matplotlib Figure, or written to a file): motion, valve, pressures, flows,
force, one quantity per panel (:func:`pipeclamp.plots.grid_figure`, the style of
:mod:`pipeclamp.figstyle`). After a valve step (a run under a valve command) a further panel zooms
on the force where the drive rings: the first :data:`ZOOM_PERIODS` periods of its lowest hydraulic
natural frequency after the step, the y axis scaled to the force there."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..plots import DPI, Panel, Trace, check_dpi, check_plot_path, grid_figure, label_text, save_figure

#: The panels of a drive run, in order; each drawn when the run has its columns.
PANELS = (
    Panel("s", "piston displacement", "displacement s", "mm", (Trace("s", "s"), Trace("s_ref", "reference"))),
    Panel("sdot", "piston velocity", "velocity ds/dt", "mm/s",
          (Trace("sdot", "ds/dt"), Trace("sdot_ref", "reference"))),
    Panel("valve", "valve (1 = fully open, extending)", "valve opening", "-",
          (Trace("u", "command u"), Trace("spool", "spool"))),
    Panel("pressure", "chamber pressures", "chamber pressure", "MPa",
          (Trace("p_bore", "bore"), Trace("p_annulus", "annulus"))),
    Panel("flow", "oil flows", "oil flow", "L/min", (Trace("q_bore", "into the bore"), Trace("q_annulus", "into the annulus"))),
    Panel("force", "cylinder force", "cylinder force F", "N", (Trace("force", "cylinder force"),)),
    Panel("error", "tracking error", "tracking error s_ref - s", "mm", (Trace("tracking_error", "tracking error"),)),
    Panel("clamp", "clamping force on the pipe", "clamping force, both claws", "N",
          (Trace("clamp_force", "clamping force"),)),
)
#: The zoom after a valve step spans this many periods of the lowest hydraulic natural frequency.
ZOOM_PERIODS = 8


def drive_title(run) -> str:
    """Hand, command, model, load and design of a drive run."""
    design = run.hand.design or "design"
    load = []
    if run.contact is not None:
        load.append(f"pipe {run.contact['pipe']}")
    if run.moment:
        load.append(f"moment {run.moment:.4g} N*m")
    return label_text(" | ".join((f"hand {run.hand.name}", run.source, f"hydraulic drive, {run.model} model",
                                  ", ".join(load) or "no load", f"design {design}")))


def zoom_window(run) -> tuple[float, float] | None:
    """The time span (s) of the zoom on the force after a valve step: from the start, :data:`ZOOM_PERIODS`
    periods of the run's lowest hydraulic natural frequency (``omega_h_min``), or None (not a valve
    step, or a span that is most of the run anyway)."""
    if not str(run.source).startswith("valve") or run.reference is not None:
        return None
    w = float(getattr(run, "omega_h_min", math.nan))
    t = np.asarray(run.t, dtype=float)
    if not (math.isfinite(w) and w > 0) or len(t) < 2:
        return None
    t1 = t[0] + ZOOM_PERIODS * 2 * math.pi / w
    if t1 >= t[0] + 0.5 * (t[-1] - t[0]) or np.count_nonzero(t <= t1) < 10:
        return None
    return float(t[0]), float(t1)


def plot_drive(run, path=None, dpi: int = DPI):
    """The figure of a :class:`~pipeclamp.drive.run.DriveRun`: written to ``path`` (.png, .pdf, .svg)
    at ``dpi`` and the path returned, or, without a path, the Figure."""
    if path is not None:
        check_plot_path(path)
    dpi = check_dpi(dpi)
    panels = list(PANELS)
    window = zoom_window(run)
    if window is not None:
        force = next(p for p in PANELS if p.key == "force")
        zoom = dataclasses.replace(force, key="force_zoom", window=window,
                                   title=f"cylinder force, the first {1e3 * (window[1] - window[0]):.3g} ms (zoom)")
        panels.insert(panels.index(force) + 1, zoom)
    fig = grid_figure(panels, [run.columns()], [""], drive_title(run), clip=False)  # its spikes are the physics
    return fig if path is None else save_figure(fig, path, dpi=dpi)
