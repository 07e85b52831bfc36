"""A hand drawn to scale at a stroke position, in the loop frame (equal aspect, m or mm).

:func:`draw_hand` draws a :class:`~.pose.Pose`: the frame pivots (hatched triangles), both claws'
arms (pivot to tip, with the body from the pivot to the claw's feature) and couplers (tip to rod
pin), the rod and the cylinder body, each claw's feature (a V's two faces, a roller, a pad), the
pipe, and the stroke's swept arcs of the arm tips and of the contact points (or the features'
points without a pipe); with ``dimensions`` the link lengths, the stroke position and the pipe's
diameter are written beside them.

Every artist that carries a joint has a ``gid`` (``claw1:arm`` holds pivot and tip, ``claw1:coupler``
tip and pin, ``claw1:joints`` pivot, tip and pin, likewise ``claw2:...``; ``pipe``, ``rod``,
``barrel``, ``claw1:sweep_tip``, ``claw1:sweep_contact``), so that the drawn positions can be read
back (:func:`joints_from_figure`), in the figure's units.
"""

from __future__ import annotations

import math

import numpy as np

from .. import figstyle as _fs
from ..plots import DPI, check_dpi, check_plot_path, label_text, new_figure, save_figure
from .pose import Pose, pose as make_pose

#: Length units of a drawing and their factor from m.
UNITS = {"m": 1.0, "mm": 1e3}
#: Colours and line widths of the drawing, from the shared figure style (:mod:`pipeclamp.figstyle`).
STYLE = {"arm": _fs.PALETTE[0], "coupler": _fs.PALETTE[2], "rod": _fs.LIMIT, "barrel": _fs.FAINT,
         "feature": _fs.PALETTE[1], "pipe": _fs.PALETTE[4], "sweep": _fs.MUTED, "frame": "#000000", "width": 2.0,
         "figsize": (_fs.DOUBLE, 6.0)}
#: Points on each swept arc.
SWEEP_POINTS = 61


def check_units(units: str) -> float:
    from ..errors import InputError

    if units not in UNITS:
        raise InputError(f"units: must be one of {', '.join(UNITS)}, got {units!r}")
    return UNITS[units]


def _xy(points, k):
    a = np.asarray(points, dtype=float) * k
    return a[:, 0], a[:, 1]


def _pivot_mark(ax, p, size, k, gid):
    x, y = p[0] * k, p[1] * k
    tri = np.array([[x, y], [x - size, y - 1.6 * size], [x + size, y - 1.6 * size]])
    ax.fill(tri[:, 0], tri[:, 1], facecolor="none", edgecolor=STYLE["frame"], hatch="///", lw=1.0, gid=gid)


def draw_pose(ax, ps: Pose, k: float, sweeps=None, dimensions: bool = False, units: str = "m") -> dict:
    """Draw ``ps`` on ``ax`` at scale ``k`` (figure units per m); returns the artists by gid."""
    from matplotlib.patches import Circle, Polygon

    art: dict = {}
    w = STYLE["width"]
    e = ps.rod_direction
    h = math.hypot(*e)
    ux, uy = e[0] / h, e[1] / h
    nx, ny = -uy, ux
    # cylinder body and rod
    half = 0.5 * ps.bore
    b, f = ps.barrel_back, ps.barrel_front
    body = [(b[0] + half * nx, b[1] + half * ny), (f[0] + half * nx, f[1] + half * ny),
            (f[0] - half * nx, f[1] - half * ny), (b[0] - half * nx, b[1] - half * ny)]
    art["barrel"] = ax.add_patch(Polygon(np.asarray(body) * k, closed=True, facecolor=STYLE["barrel"],
                                         edgecolor=STYLE["frame"], lw=1.0, gid="barrel", zorder=1))
    pin = ps.claws[0].pin
    art["rod"], = ax.plot(*_xy([ps.piston, pin], k), color=STYLE["rod"], lw=w * 1.6, solid_capstyle="butt",
                          gid="rod", zorder=2)
    pw = 0.9 * half
    piston = [(ps.piston[0] + pw * nx, ps.piston[1] + pw * ny), (ps.piston[0] - pw * nx, ps.piston[1] - pw * ny)]
    art["piston"], = ax.plot(*_xy(piston, k), color=STYLE["rod"], lw=w * 2.5, solid_capstyle="butt", gid="piston",
                             zorder=2)
    scale = max(ps.bore, 0.02)
    for j, c in enumerate(ps.claws, start=1):
        name = f"claw{j}"
        body_pts = np.asarray([c.pivot, c.tip, c.point]) * k
        art[f"{name}:body"] = ax.add_patch(Polygon(body_pts, closed=True, facecolor=STYLE["arm"], alpha=0.15,
                                                   edgecolor="none", gid=f"{name}:body", zorder=2))
        art[f"{name}:claw"], = ax.plot(*_xy([c.pivot, c.point, c.tip], k), color=STYLE["arm"], lw=w * 0.6,
                                       gid=f"{name}:claw", zorder=3)
        art[f"{name}:arm"], = ax.plot(*_xy([c.pivot, c.tip], k), color=STYLE["arm"], lw=w, gid=f"{name}:arm", zorder=4)
        art[f"{name}:coupler"], = ax.plot(*_xy([c.tip, c.pin], k), color=STYLE["coupler"], lw=w,
                                          gid=f"{name}:coupler", zorder=4)
        art[f"{name}:joints"], = ax.plot(*_xy([c.pivot, c.tip, c.pin], k), ls="none", marker="o", ms=5, mfc="white",
                                         mec=STYLE["frame"], gid=f"{name}:joints", zorder=6)
        _pivot_mark(ax, c.pivot, 0.15 * scale * k, k, f"{name}:ground")
        if c.kind == "v_block":
            art[f"{name}:feature"], = ax.plot(*_xy([c.faces[0], c.point, c.faces[1]], k), color=STYLE["feature"],
                                              lw=w * 1.3, gid=f"{name}:feature", zorder=5)
        elif c.kind == "roller":
            art[f"{name}:feature"] = ax.add_patch(Circle((c.point[0] * k, c.point[1] * k), c.radius * k,
                                                         facecolor="white", edgecolor=STYLE["feature"], lw=w,
                                                         gid=f"{name}:feature", zorder=5))
        else:
            r = max(c.radius, 0.004)
            art[f"{name}:feature"] = ax.add_patch(Circle((c.point[0] * k, c.point[1] * k), r * k,
                                                         facecolor=STYLE["feature"], edgecolor=STYLE["feature"],
                                                         gid=f"{name}:feature", zorder=5))
        if c.contact_point is not None:
            art[f"{name}:contact"], = ax.plot(c.contact_point[0] * k, c.contact_point[1] * k, ls="none", marker="x",
                                              ms=7, color=STYLE["feature"], gid=f"{name}:contact", zorder=7)
    if ps.pipe_center is not None:
        art["pipe"] = ax.add_patch(Circle((ps.pipe_center[0] * k, ps.pipe_center[1] * k), ps.pipe_radius * k,
                                          facecolor=STYLE["pipe"], alpha=0.45, edgecolor=STYLE["pipe"], lw=w,
                                          gid="pipe", zorder=3))
    if sweeps is not None:
        for j, (tips, contacts) in enumerate(sweeps, start=1):
            art[f"claw{j}:sweep_tip"], = ax.plot(*_xy(tips, k), color=STYLE["sweep"], ls="--", lw=1.0,
                                                 gid=f"claw{j}:sweep_tip", zorder=1,
                                                 label="arm tip over the stroke" if j == 1 else None)
            art[f"claw{j}:sweep_contact"], = ax.plot(*_xy(contacts, k), color=STYLE["sweep"], ls=":", lw=1.2,
                                                     gid=f"claw{j}:sweep_contact", zorder=1,
                                                     label=("contact point over the stroke" if ps.pipe_center is not None
                                                            else "feature point over the stroke") if j == 1 else None)
    if dimensions:
        _dimensions(ax, ps, k, units)
    return art


def _dimensions(ax, ps: Pose, k: float, units: str) -> None:
    fmt = (lambda v: f"{v:.4g} m") if units == "m" else (lambda v: f"{v * 1e3:.4g} mm")
    c = ps.claws[0]

    def label(a, b, text):
        mx, my = 0.5 * (a[0] + b[0]) * k, 0.5 * (a[1] + b[1]) * k
        ang = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))
        if ang > 90 or ang < -90:
            ang += 180
        ax.annotate(text, (mx, my), rotation=ang, ha="center", va="bottom", fontsize=8, rotation_mode="anchor",
                    gid="dimension")

    label(c.pivot, c.tip, "arm " + fmt(math.dist(c.pivot, c.tip)))
    label(c.tip, c.pin, "coupler " + fmt(math.dist(c.tip, c.pin)))
    label(c.pivot, c.point, "claw " + fmt(math.dist(c.pivot, c.point)))
    label(ps.claws[1].pivot, c.pivot, "pivots " + fmt(math.dist(c.pivot, ps.claws[1].pivot)))
    label(ps.piston, c.pin, f"s = {fmt(ps.s)}")
    if ps.pipe_center is not None:
        p = ps.pipe_center
        a = (p[0] - ps.pipe_radius, p[1])
        b = (p[0] + ps.pipe_radius, p[1])
        ax.annotate("", xy=(b[0] * k, b[1] * k), xytext=(a[0] * k, a[1] * k),
                    arrowprops={"arrowstyle": "<->", "lw": 0.8}, gid="dimension")
        label(a, b, "OD " + fmt(2 * ps.pipe_radius))


def sweeps(hand, pipe=None, points: int = SWEEP_POINTS):
    """Per claw, (arm tip points, contact points) over the stroke (m)."""
    out = ([], []), ([], [])
    for s in np.linspace(hand.stroke[0], hand.stroke[1], points):
        ps = make_pose(hand, float(s), pipe)
        for j, c in enumerate(ps.claws):
            out[j][0].append(c.tip)
            out[j][1].append(c.contact_point if c.contact_point is not None else c.point)
    return out


def limits(hand, pipe=None, points: int = 9):
    """(xmin, xmax, ymin, ymax), m: everything drawn over the stroke, with a margin."""
    xs, ys = [], []
    for s in np.linspace(hand.stroke[0], hand.stroke[1], points):
        ps = make_pose(hand, float(s), pipe)
        pts = [ps.barrel_back, ps.barrel_front, ps.piston]
        for c in ps.claws:
            pts += [c.pivot, c.tip, c.pin, c.point, *c.faces]
            if c.kind != "v_block":
                pts += [(c.point[0] + c.radius, c.point[1] + c.radius), (c.point[0] - c.radius, c.point[1] - c.radius)]
        if ps.pipe_center is not None:
            r = ps.pipe_radius
            pts += [(ps.pipe_center[0] - r, ps.pipe_center[1] - r), (ps.pipe_center[0] + r, ps.pipe_center[1] + r)]
        a = np.asarray(pts)
        xs += list(a[:, 0])
        ys += list(a[:, 1])
    m = 0.06 * max(max(xs) - min(xs), max(ys) - min(ys))
    return min(xs) - m, max(xs) + m, min(ys) - m - 0.02, max(ys) + m


def new_axes(hand, pipe, k: float, units: str, title: str):
    fig = new_figure(figsize=STYLE["figsize"], layout="constrained")
    ax = fig.add_subplot()
    x0, x1, y0, y1 = limits(hand, pipe)
    ax.set_xlim(x0 * k, x1 * k)
    ax.set_ylim(y0 * k, y1 * k)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"x ({units}, loop frame)")
    ax.set_ylabel(f"y ({units}, loop frame)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title(label_text(title), fontsize=10)
    return fig, ax


def draw_hand(hand, s=None, pipe=None, path=None, dimensions: bool = False, units: str = "m", dpi: int = DPI,
              option: str = "--plot"):
    """(Figure, Pose): ``hand`` at ``s`` (m, default the stroke start) with ``pipe`` (or none), in ``units``
    (m or mm); written to ``path`` (.png, .pdf, .svg) at ``dpi`` where given."""
    k = check_units(units)
    if path is not None:
        check_plot_path(path, option)
    dpi = check_dpi(dpi)
    ps = make_pose(hand, s, pipe)
    title = f"hand {hand.name} at s = {ps.s:.6g} m" + ("" if pipe is None else f", pipe OD {2 * ps.pipe_radius:.4g} m")
    fig, ax = new_axes(hand, pipe, k, units, title)
    draw_pose(ax, ps, k, sweeps(hand, pipe), dimensions, units)
    ax.legend(loc="lower right", fontsize=8)
    if path is not None:
        save_figure(fig, path, option, dpi=dpi)
    return fig, ps


def joints_from_figure(fig, units: str = "m") -> dict:
    """The joint positions (m) read back from the figure's artists (by their gids)."""
    k = UNITS[units]
    found: dict = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            gid = line.get_gid() or ""
            if gid.endswith(":joints"):
                xy = np.asarray(line.get_xydata(), dtype=float) / k
                found[gid.split(":")[0]] = {"pivot": tuple(xy[0]), "tip": tuple(xy[1]), "pin": tuple(xy[2])}
            elif gid.endswith(":arm") or gid.endswith(":coupler"):
                found.setdefault("_links", {})[gid] = np.asarray(line.get_xydata(), dtype=float) / k
    return found
