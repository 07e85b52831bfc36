"""Figures of the contact and of a hand over its stroke (the style of :mod:`pipeclamp.figstyle`).

* :func:`clamp_chart` (``pipeclamp clamp --plot``, several hands): for each hand with a claw, the
  clamping force (kN, both claws, at the supply pressure) and the contact stroke (mm from the open
  position) against the pipe's outside diameter over the hand's reach, the catalogue sizes marked
  and named above the panels, each hand's stroke end dotted;
* :func:`clamp_pipe_plot` (``pipeclamp clamp HAND --pipe SIZE --plot``): one pipe in one hand: the
  clamping force against the supply pressure (the design's supply, the relief and the pressure the
  holding safety factor needs marked), and the mechanical advantage over the stroke with the
  contact of this pipe marked;
* :func:`stroke_plot` (``pipeclamp eval HAND --plot``): the hand over its stroke against s: arm and
  coupler angles, their velocity ratios dphi/ds, the transmission angle (the acute angle between
  arm and coupler, 0 to 90 deg, 90 best: the convention of every command) and the mechanical
  advantage on the pipe touched at s;
* :func:`sea_state_plot` (``pipeclamp sea-state --plot``): the slip margin of each pipe over the
  vessel's motion (a roll cycle by default), with the required margin;
* :func:`quality_plot` (``pipeclamp hands --plot``): transmission angle, mechanical advantage and
  distance to the toggle point over each hand's stroke.
"""

from __future__ import annotations

import math

import numpy as np

from .. import figstyle as fs
from .. import pipes as _pipes
from ..figstyle import DPI, check_dpi, check_plot_path, label_text


def _designs(hands) -> str:
    names = list(dict.fromkeys(h.design or "design" for h in hands))
    return label_text(("design " if len(names) == 1 else "designs ") + ", ".join(names))


def _start(path, option: str, dpi) -> int:
    if path is not None:
        check_plot_path(path, option)
    return check_dpi(dpi)


def _save(fig, path, option: str, dpi: int):
    fs.finish(fig)
    return fig if path is None else fs.save(fig, path, dpi=dpi, option=option)


def _supply(hand, pressure):
    """The supply pressure a clamp of ``hand`` is at, Pa (None: no hydraulics)."""
    if pressure is not None:
        return float(pressure)
    return hand.hydraulics.supply_pressure if hand.hydraulics is not None else None


def _pressure_words(hands, pressure) -> str:
    ps = list(dict.fromkeys(_supply(h, pressure) for h in hands))
    if len(ps) == 1 and ps[0] is not None:
        return f"at {ps[0] / 1e6:.4g} MPa supply" + (" (the design's)" if pressure is None else "")
    return "at each hand's supply pressure (" + ", ".join(
        f"{h.name} {_supply(h, pressure) / 1e6:.4g} MPa" for h in hands if _supply(h, pressure) is not None) + ")"


def _size_axis(ax, lo: float, hi: float) -> None:
    """The catalogue sizes within ``lo``..``hi`` (mm) as faint vertical lines, named on a secondary
    axis above the panel (names never cross a line or a trace)."""
    sizes = [p for p in _pipes.CATALOGUE if lo <= p.od * 1e3 <= hi]
    for p in sizes:
        ax.axvline(p.od * 1e3, color=fs.FAINT, linewidth=0.8, zorder=0)
    top = ax.secondary_xaxis("top")
    top.set_xticks([p.od * 1e3 for p in sizes], [p.name for p in sizes], rotation=90, fontsize=fs.MIN_FONT)
    top.tick_params(length=2, pad=1)


def clamp_chart(hands, path=None, pressure: float | None = None, points: int = 41, dpi: int = DPI):
    """The clamping-force and contact-stroke chart of ``hands``: written to ``path`` (.png, .pdf,
    .svg) at ``dpi`` and the path returned, or, without a path, the Figure."""
    from matplotlib.lines import Line2D

    from .statics import clamp

    dpi = _start(path, "--plot", dpi)
    hands = list(hands)
    fig, (ax1, ax2) = fs.new_figure(1, 2, height=3.6)
    handles, labels = [], []
    lo_all, hi_all = math.inf, -math.inf
    for k, h in enumerate(hands):
        r = h.reach()
        lo, hi = max(r.od_min, 1e-4), r.od_max
        lo_all, hi_all = min(lo_all, lo * 1e3), max(hi_all, hi * 1e3)
        od = np.linspace(lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo), points)
        res = [clamp(h, float(d), pressure=pressure) for d in od]
        style = fs.trace_style(k)
        mark = dict(linestyle="none", marker=fs.MARKERS[k % len(fs.MARKERS)], markersize=4.5, color=style["color"],
                    markerfacecolor="white", markeredgewidth=1.0)
        ax1.plot(od * 1e3, [c.clamp_force / 1e3 for c in res], label="_" + h.name, **style)
        ax2.plot(od * 1e3, [(c.contact.s_contact - h.stroke[0]) * 1e3 for c in res], label="_" + h.name, **style)
        ax2.axhline((h.stroke[1] - h.stroke[0]) * 1e3, color=style["color"], linestyle=":", linewidth=fs.REFERENCE_WIDTH,
                    label="_stroke end")
        cat = [clamp(h, name, pressure=pressure) for name in r.pipes]
        if cat:
            x = [c.contact.pipe.od * 1e3 for c in cat]
            ax1.plot(x, [c.clamp_force / 1e3 for c in cat], label="_sizes", **mark)
            ax2.plot(x, [(c.contact.s_contact - h.stroke[0]) * 1e3 for c in cat], label="_sizes", **mark)
        handles.append(Line2D([], [], **style, marker=mark["marker"], markersize=4.5, markerfacecolor="white"))
        labels.append(label_text(f"{h.name} ({h.claw.kind.replace('_', '-')} claw)"))
    handles.append(Line2D([], [], color=fs.LIMIT, linestyle=":", linewidth=fs.REFERENCE_WIDTH))
    labels.append("stroke end (dotted, the hand's colour)")
    handles.append(Line2D([], [], linestyle="none", marker="o", markersize=4.5, color=fs.LIMIT, markerfacecolor="white"))
    labels.append("a catalogue pipe size (named above)")
    for ax in (ax1, ax2):
        ax.set_xlabel(fs.label("pipe outside diameter", "mm"))
        pad = 0.03 * (hi_all - lo_all)
        ax.set_xlim(lo_all - pad, hi_all + pad)
        _size_axis(ax, lo_all - pad, hi_all + pad)
    ax1.set_ylabel(fs.label("clamping force, both claws", "kN"))
    ax1.set_title("clamping force")
    ax2.set_ylabel(fs.label("contact stroke from open", "mm"))
    ax2.set_title("where the claws touch the pipe")
    fs.figure_legend(fig, handles, labels, ncol=min(3, len(labels)))
    fs.suptitle(fig, f"clamping force and contact stroke against pipe size, {_pressure_words(hands, pressure)} | "
                     f"{_designs(hands)}")
    return _save(fig, path, "--plot", dpi)


def clamp_pipe_plot(hand, pipe, path=None, pressure: float | None = None, stand_length: float = _pipes.STAND_LENGTH,
                    safety_factor: float = 2.0, friction: bool = False, dpi: int = DPI, option: str = "--plot"):
    """One ``pipe`` in ``hand``'s claws: the clamping force against the supply pressure (0 to the
    relief pressure; the supply at ``pressure`` or the design's, the relief, and the pressure that
    holds a stand of ``stand_length`` m with ``safety_factor`` marked), and the mechanical advantage
    over the stroke with this pipe's contact marked. Written to ``path`` or the Figure returned."""
    from .mechanism import quality
    from .statics import clamp

    dpi = _start(path, option, dpi)
    cl = clamp(hand, pipe, pressure=pressure, friction=friction)
    hold = cl.holding(stand_length, safety_factor)
    supply = _supply(hand, pressure)
    relief = hand.hydraulics.relief_pressure if hand.hydraulics is not None else None
    need = hold.get("pressure_for_safety_factor")
    top = max(p for p in (supply, relief, need, 1e6) if p is not None) * 1.08
    ps = np.linspace(0.0, top, 41)[1:]
    forces = np.array([clamp(hand, pipe, pressure=float(p), friction=friction).clamp_force for p in ps])
    fig, (ax1, ax2) = fs.new_figure(1, 2, height=3.0)
    ax1.plot(ps / 1e6, forces / 1e3, label="clamping force", **fs.trace_style(0))
    marks = [("supply", supply, "-"), ("relief", relief, "--"),
             (f"safety factor {safety_factor:g} needs", need, ":")]
    for k, (name, p, ls) in enumerate(marks):
        if p is None:
            continue
        f = clamp(hand, pipe, pressure=float(p), friction=friction).clamp_force if p <= top else math.nan
        ax1.axvline(p / 1e6, color=fs.LIMIT, linestyle=ls, linewidth=fs.REFERENCE_WIDTH,
                    label=label_text(f"{name} {p / 1e6:.4g} MPa" + (f": {f / 1e3:.4g} kN" if math.isfinite(f) else "")))
    if hold.get("pipe_weight") is not None:
        ax1.axhline(safety_factor * hold["pipe_weight"] / cl.grip_friction / 1e3, color=fs.color(1), linestyle="-.",
                    linewidth=fs.REFERENCE_WIDTH,
                    label=label_text(f"holds {stand_length:g} m of pipe x {safety_factor:g}"))
    ax1.set_xlabel(fs.label("supply pressure", "MPa"))
    ax1.set_ylabel(fs.label("clamping force, both claws", "kN"))
    ax1.set_title("clamping force against the pressure")
    ax1.set_xlim(0.0, top / 1e6)
    ax1.set_ylim(bottom=0.0)
    fs.legend_below(ax1)
    q = quality(hand)
    x = q.s * 1e3
    ax2.plot(x, q.mechanical_advantage, label="_mechanical advantage", **fs.trace_style(0))
    sc = cl.contact.s_contact * 1e3
    ax2.axvline(sc, color=fs.color(1), linestyle="--", linewidth=fs.REFERENCE_WIDTH,
                label=label_text(f"contact with {cl.contact.pipe.name}: s = {sc:.4g} mm"))
    ax2.plot([sc], [cl.mechanical_advantage], linestyle="none", marker="o", markersize=5, color=fs.color(1),
             markerfacecolor="white", label=label_text(f"mechanical advantage {cl.mechanical_advantage:.3g}"))
    ax2.axvline(hand.stroke[1] * 1e3, color=fs.LIMIT, linestyle=":", linewidth=fs.REFERENCE_WIDTH,
                label=f"stroke end s = {hand.stroke[1] * 1e3:.4g} mm")
    ax2.set_xlabel(fs.label("piston displacement s", "mm"))
    ax2.set_ylabel(fs.label("mechanical advantage, clamp / cylinder force", "-"))
    ax2.set_title("mechanical advantage over the stroke")
    fs.legend_below(ax2)
    where = f"{supply / 1e6:.4g} MPa supply" if supply is not None else f"cylinder force {cl.force / 1e3:.4g} kN"
    fs.suptitle(fig, f"hand {label_text(hand.name)} ({hand.claw.kind.replace('_', '-')} claw) on pipe "
                     f"{label_text(cl.contact.pipe.name)}: {cl.clamp_force / 1e3:.4g} kN at {where}"
                     + (", joint friction" if friction else "") + f" | {_designs([hand])}")
    return _save(fig, path, option, dpi)


def stroke_plot(hand, path=None, points: int = 201, s_mark: float | None = None, dpi: int = DPI, option: str = "--plot"):
    """``hand`` over its stroke against s: arm and coupler angles (deg), velocity ratios dphi/ds
    (rad/m), transmission angle (deg, acute: 0 to 90, 90 best) and, with a claw, the mechanical
    advantage on the pipe touched at s (-); ``s_mark`` (m): a state marked on every panel. Written
    to ``path`` or the Figure returned."""
    from .mechanism import quality

    dpi = _start(path, option, dpi)
    q = quality(hand, points)
    s = q.s
    st = hand.state(s, sdot=1.0)  # at 1 m/s the angular rates are the velocity ratios dphi/ds
    x = s * 1e3
    have_ma = bool(np.any(np.isfinite(q.mechanical_advantage)))
    fig, axes = fs.new_figure(panels=4 if have_ma else 3)
    panels = [
        ("arm and coupler angles", fs.label("angle", "deg"),
         [("arm phi1", np.degrees(st.phi1)), ("coupler phi2", np.degrees(st.phi2))]),
        ("velocity ratios", fs.label("velocity ratio dphi/ds", "rad/m"),
         [("arm dphi1/ds", np.asarray(st.dphi1, dtype=float)), ("coupler dphi2/ds", np.asarray(st.dphi2, dtype=float))]),
        ("transmission angle (acute; 90 deg best)", fs.label("transmission angle", "deg"),
         [("transmission angle", q.transmission_angle)]),
    ]
    if have_ma:
        panels.append(("mechanical advantage on the pipe touched at s", fs.label("clamp / cylinder force", "-"),
                       [("mechanical advantage", q.mechanical_advantage)]))
    for ax, (title, ylabel, traces) in zip(axes, panels):
        for k, (name, y) in enumerate(traces):
            ax.plot(x, y, label=label_text(name) if len(traces) > 1 else "_" + name, **fs.trace_style(k))
        ax.set_title(title)
        ax.set_xlabel(fs.label("piston displacement s", "mm"))
        ax.set_ylabel(ylabel)
        if s_mark is not None:
            ax.axvline(s_mark * 1e3, color=fs.LIMIT, linestyle=":", linewidth=fs.REFERENCE_WIDTH,
                       label=f"s = {s_mark * 1e3:.4g} mm")
        fs.legend(ax)
    ax = axes[2]
    ax.set_ylim(max(0.0, float(np.nanmin(q.transmission_angle)) - 10.0), 92.0)
    if q.toggle is not None and hand.stroke[0] <= q.toggle[0] <= hand.stroke[1]:
        for a in axes:
            a.axvline(q.toggle[0] * 1e3, color=fs.color(1), linestyle="--", linewidth=fs.REFERENCE_WIDTH,
                      label=label_text(f"toggle point ({q.toggle[1]})"))
            fs.legend(a)
    mark = "" if s_mark is None else f" (dotted: s = {s_mark * 1e3:.4g} mm)"
    fs.suptitle(fig, f"hand {label_text(hand.name)} over its stroke, {hand.stroke[0] * 1e3:.4g} to "
                     f"{hand.stroke[1] * 1e3:.4g} mm{mark} | {_designs([hand])}")
    return _save(fig, path, option, dpi)


def sea_state_plot(hand, results, motion, height: float, margin: float, path=None, duration: float | None = None,
                   dt: float | None = None, dpi: int = DPI, option: str = "--plot"):
    """The slip margin of each reachable pipe of ``results`` (:func:`~pipeclamp.contact.vessel.slip_margins`
    of ``hand`` under ``motion``, the pipe's centre of mass ``height`` m above the vessel's axes)
    over the motion's time grid (one period of the longest motion by default), the required
    ``margin`` and 1 (slip) drawn; the vessel's roll (and pitch) in a panel under it. Written to
    ``path`` or the Figure returned."""
    dpi = _start(path, option, dpi)
    samples = motion.sample(duration, dt)
    t = samples["t"]
    ok = [r for r in results if r.reachable]
    fig, (ax1, ax2) = fs.new_figure(2, 1, height=4.6)
    lows = []
    for k, r in enumerate(ok):
        m = r.margins(samples, height)  # the faces' normal forces carry the in-plane load, friction the rest
        lows.append(float(np.min(m)))
        ax1.plot(t, m, label=label_text(r.pipe.name), **fs.trace_style(k, markers=len(ok) > 4, n=len(t), of=len(ok)))
    ax1.axhspan(0.0, margin, facecolor=fs.SHADE, edgecolor="none", zorder=0, label=f"below the required {margin:g}")
    ax1.axhline(margin, color=fs.LIMIT, linestyle="--", linewidth=fs.REFERENCE_WIDTH, label=f"required margin {margin:g}")
    ax1.axhline(1.0, color=fs.LIMIT, linestyle=":", linewidth=1.2, label="1: the pipe slips")
    ax1.set_ylabel(fs.label("slip margin, grip / load", "-"))
    ax1.set_title("slip margin of each pipe under the motion")
    ax1.set_ylim(bottom=0.0)
    fs.legend(ax1, outside=True)
    for k, (name, key) in enumerate((("roll", "roll"), ("pitch", "pitch"))):
        y = np.degrees(samples[key])
        if np.any(y != 0) or k == 0:
            ax2.plot(t, y, label=name, **fs.trace_style(k))
    ax2.set_ylabel(fs.label("vessel angle", "deg"))
    ax2.set_title("the vessel's motion")
    fs.legend(ax2, outside=True)
    for ax in (ax1, ax2):
        ax.set_xlabel(fs.label("time t", "s"))
        ax.set_xlim(float(t[0]), float(t[-1]))
    skipped = [r.pipe.name for r in results if not r.reachable]
    fs.suptitle(fig, f"hand {label_text(hand.name)} holding a stand: {label_text(motion.describe())}"
                     + (f" (out of reach: {', '.join(skipped)})" if skipped else "") + f" | {_designs([hand])}")
    return _save(fig, path, option, dpi)


def quality_plot(hands, path=None, dpi: int = DPI):
    """The transmission angle, mechanical advantage and toggle distance of ``hands`` over their
    strokes: written to ``path`` (.png, .pdf, .svg) at ``dpi`` and the path returned, or the Figure."""
    from matplotlib.lines import Line2D

    from .mechanism import quality

    dpi = _start(path, "--plot", dpi)
    hands = list(hands)
    fig, axes = fs.new_figure(1, 3, height=2.9, legend_space=0.3)
    for k, h in enumerate(hands):
        q = quality(h)
        x = (q.s - h.stroke[0]) * 1e3
        style = fs.trace_style(k)
        axes[0].plot(x, q.transmission_angle, label="_" + h.name, **style)
        if np.any(np.isfinite(q.mechanical_advantage)):
            axes[1].plot(x, q.mechanical_advantage, label="_" + h.name, **style)
        if np.any(np.isfinite(q.toggle_distance)):
            axes[2].plot(x, q.toggle_distance * 1e3, label="_" + h.name, **style)
    labels = (fs.label("transmission angle", "deg"), fs.label("clamp / cylinder force", "-"),
              fs.label("rod travel to the toggle point", "mm"))
    titles = ("transmission angle (acute; 90 deg best)", "mechanical advantage at the contact",
              "distance to the toggle (dead) point")
    for ax, lab, title in zip(axes, labels, titles):
        ax.set_xlabel(fs.label("rod travel from the stroke start", "mm"))
        ax.set_ylabel(lab)
        ax.set_title(title)
    axes[0].set_ylim(top=92.0)
    fs.figure_legend(fig, [Line2D([], [], **fs.trace_style(k)) for k in range(len(hands))],
                     [label_text(h.name) for h in hands])
    fs.suptitle(fig, f"mechanism quality over the stroke | {_designs(hands)}")
    return _save(fig, path, "--plot", dpi)
