"""The capture's figure: centring error, claw contact forces, chamber and supply pressures (a shared supply's
overlaps shaded) and the energy account against time."""

from __future__ import annotations

import numpy as np

from .. import figstyle as fs
from ..plots import DPI, check_dpi, check_plot_path, save_figure


def capture_figure(result, path=None, dpi: int = DPI):
    """Four panels of a :class:`~.run.CaptureResult`; written to ``path`` where given, else the Figure."""
    from ..plots import new_figure

    if path is not None:
        check_plot_path(path)
    dpi = check_dpi(dpi)
    fig = new_figure(figsize=(fs.DOUBLE, 0.8 * fs.DOUBLE), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    t = result.t
    for k, h in enumerate(result.hands):
        axes[0].plot(t, result.centring_error(h) * 1e3, color=fs.color(k), label=h)
        cn = result.series[f"{h}:claw_normal"]
        for j in range(cn.shape[1]):
            axes[1].plot(t, cn[:, j] / 1e3, color=fs.color(k), ls=fs.LINESTYLES[j], label=f"{h} claw {j + 1}")
        if f"{h}:p_bore" in result.series:
            axes[2].plot(t, result.series[f"{h}:p_bore"] / 1e6, color=fs.color(k), label=f"{h} bore")
            axes[2].plot(t, result.series[f"{h}:p_annulus"] / 1e6, color=fs.color(k), ls="--", label=f"{h} annulus")
    for k, sup in enumerate(getattr(result, "supplies", [])):  # each pump supply's pressure, its overlaps shaded
        if sup["kind"] != "pump":
            continue
        label = f"supply {sup['name']}" if sup["name"] else f"{sup['hands'][0]} supply"
        axes[2].plot(t, np.asarray(sup["pressure_Pa"]) / 1e6, color=fs.LIMIT if sup["shared"] else fs.color(
            result.hands.index(sup["hands"][0])), ls=":", lw=1.5 if sup["shared"] else 1.0, label=label)
        for o in sup["overlaps"]:
            axes[2].axvspan(o["start_s"], o["end_s"], color=fs.LIMIT, alpha=0.08, lw=0)
    axes[0].axhline(result.centre_tolerance * 1e3, color=fs.LIMIT, ls=":", label="tolerance")
    axes[0].set_ylabel("centring error (mm)")
    axes[1].set_ylabel("contact force per claw (kN)")
    axes[2].set_ylabel("chamber and supply pressure (MPa)")
    e = result.energy_series
    for k, (name, vals) in enumerate(e.items()):
        axes[3].plot(t, vals, color=fs.color(k), label=name)
    axes[3].set_ylabel("energy (J)")
    for ax in axes:
        ax.set_xlabel("time t (s)")
        ax.grid(True, alpha=fs.GRID_ALPHA)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
    fig.suptitle(f"capture of a {result.pipe} stand ({result.drive} drive)", fontsize=fs.SUPTITLE_FONT)
    if path is not None:
        return save_figure(fig, path, dpi=dpi)
    return fig


def animate_capture(result, design, path, **kw) -> dict:
    """The hands and the stand moving through the capture (one panel per hand), the clamping force beside the time."""
    from ..mechanism_view.animate import animate_poses
    from .claws import HandPlane

    hands = [design.hand(h) for h in result.hands]
    strokes = {h.name: result.series[f"{h.name}:s"] for h in hands}
    centers = {}
    for h in hands:
        X = result.series[f"{h.name}:X"]
        cx, cy = HandPlane(h, result.heights[h.name]).to_loop(X[:, 0], X[:, 1])
        centers[h.name] = np.column_stack([cx, cy])
    total = sum(np.sum(result.series[f"{h}:claw_normal"], axis=1) for h in result.hands)
    texts = [f"contact forces {x / 1e3:8.3f} kN" for x in total]
    return animate_poses(path, hands, result.t, strokes, pipe=result.pipe, centers=centers, texts=texts,
                         title=f"capture of a {result.pipe} stand", **kw)
