"""Figures of a drive run (a matplotlib Figure, or written to a file): motion, valve, pressures, flows,
force, one quantity per panel (:func:`pipeclamp.plots.grid_figure`)."""

from __future__ import annotations

from ..plots import DPI, Panel, Trace, check_dpi, check_plot_path, grid_figure, label_text, save_figure

#: The panels of a drive run, in order; each drawn when the run has its columns.
PANELS = (
    Panel("s", "piston displacement", "piston displacement s (mm)",
          (Trace("s", "s", 1e3), Trace("s_ref", "reference", 1e3))),
    Panel("sdot", "piston velocity", "piston velocity ds/dt (mm/s)",
          (Trace("sdot", "ds/dt", 1e3), Trace("sdot_ref", "reference", 1e3))),
    Panel("valve", "valve (1 = fully open, extending)", "valve opening (1)",
          (Trace("u", "command u"), Trace("spool", "spool"))),
    Panel("pressure", "chamber pressures", "chamber pressure (MPa)",
          (Trace("p_bore", "bore", 1e-6), Trace("p_annulus", "annulus", 1e-6))),
    Panel("flow", "oil flows", "oil flow (L/min)",
          (Trace("q_bore", "into the bore", 6e4), Trace("q_annulus", "into the annulus", 6e4))),
    Panel("force", "cylinder force", "cylinder force F (N)", (Trace("force", "cylinder force"),)),
    Panel("error", "tracking error", "tracking error s_ref - s (mm)", (Trace("tracking_error", "tracking error", 1e3),)),
    Panel("clamp", "clamping force on the pipe", "clamping force, both claws (N)",
          (Trace("clamp_force", "clamping force"),)),
)


def drive_title(run) -> str:
    """Hand, command, model, load and design of a drive run."""
    hand = getattr(run.hand, "_hand", None)
    design = hand.design if hand is not None and hand.design else "design"
    load = []
    if run.contact is not None:
        load.append(f"pipe {run.contact['pipe']}")
    if run.moment:
        load.append(f"moment {run.moment:.4g} N*m")
    return label_text(" | ".join((f"hand {run.hand}", run.source, f"hydraulic drive, {run.model} model",
                                  ", ".join(load) or "no load", f"design {design}")))


def plot_drive(run, path=None, dpi: int = DPI):
    """The figure of a :class:`~pipeclamp.drive.run.DriveRun`: written to ``path`` (.png, .pdf, .svg)
    at ``dpi`` and the path returned, or, without a path, the Figure."""
    if path is not None:
        check_plot_path(path)
    dpi = check_dpi(dpi)
    fig = grid_figure(PANELS, [run.columns()], [""], drive_title(run))
    return fig if path is None else save_figure(fig, path, dpi=dpi)
