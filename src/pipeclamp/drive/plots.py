"""Figures of a drive run (a matplotlib Figure, or written to a file): motion, valve, pressures, flows, force."""

from __future__ import annotations

from ..plots import new_figure, save_figure


def plot_drive(run, path=None):
    """The figure of a :class:`~pipeclamp.drive.run.DriveRun`: written to ``path`` (.png, .pdf, .svg)
    and the path returned, or, without a path, the Figure."""
    c = run.columns()
    t = c["t"]
    fig = new_figure(figsize=(14, 7))
    ax = fig.subplots(2, 3, squeeze=False)
    a = ax[0][0]
    a.plot(t, c["s"] * 1e3, label="s")
    if "s_ref" in c:
        a.plot(t, c["s_ref"] * 1e3, "--", label="reference")
    a.set_ylabel("piston displacement s (mm)")
    a.legend()
    a = ax[0][1]
    a.plot(t, c["sdot"], label="sdot")
    if "sdot_ref" in c:
        a.plot(t, c["sdot_ref"], "--", label="reference")
    a.set_ylabel("piston speed (m/s)")
    a.legend()
    a = ax[0][2]
    a.plot(t, c["u"], label="command u")
    a.plot(t, c["spool"], label="spool")
    a.set_ylabel("valve (1)")
    a.legend()
    a = ax[1][0]
    a.plot(t, c["p_bore"] * 1e-6, label="bore")
    a.plot(t, c["p_annulus"] * 1e-6, label="annulus")
    a.set_ylabel("chamber pressure (MPa)")
    a.legend()
    a = ax[1][1]
    a.plot(t, c["q_bore"] * 6e4, label="into the bore")
    a.plot(t, c["q_annulus"] * 6e4, label="into the annulus")
    a.set_ylabel("oil flow (L/min)")
    a.legend()
    a = ax[1][2]
    a.plot(t, c["force"], label="cylinder force")
    if "tracking_error" in c:
        b = a.twinx()
        b.plot(t, c["tracking_error"] * 1e3, color="C3", label="tracking error")
        b.set_ylabel("tracking error (mm)", color="C3")
    a.set_ylabel("cylinder force (N)")
    for row in ax:
        for a in row:
            a.set_xlabel("time (s)")
            a.grid(True, alpha=0.3)
    fig.suptitle(f"{run.hand}: {run.source}, hydraulic drive")
    fig.tight_layout()
    return fig if path is None else save_figure(fig, path)
