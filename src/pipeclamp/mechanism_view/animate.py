"""Animations of the mechanism: poses over time written as GIF or MP4 through matplotlib's writers.

:func:`animate_poses` draws one panel per hand (:func:`~.figure.draw_pose`) at frame times
t_j = t_0 + j * speed / fps, j = 0 .. floor((t_end - t_0) * fps / speed) (``speed`` 1: real time,
0.1: ten times slower), the piston coordinates and the pipe's centres interpolated linearly on the
run's time grid, with the time stamp and a line of text per frame (a force or a pressure) beside
it. GIF files are written by Pillow (:class:`matplotlib.animation.PillowWriter`), MP4 files by
ffmpeg where it is installed (else one line says so). The file is written next to its final name
and moved there when complete.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError, shown_path
from .figure import STYLE, UNITS, check_units, draw_pose, limits
from .pose import pose as make_pose

#: Animation formats by extension.
FORMATS = (".gif", ".mp4")
#: Frames per second of an animation, the default resolution (dots per inch) and the most frames one may have.
FPS = 20
DPI = 60
MAX_FRAMES = 3000
#: The fewest frames of an animation of a stroke (fewer is a still picture: ``draw --plot``).
MIN_FRAMES = 5
#: Longest stroke animated, s.
MAX_STROKE_DURATION = 600.0


def frames_guard(speed: float, fps: int, duration: float | None, longest: float, option: str = "--duration"):
    """Before a run whose animation is asked for: ``duration`` (s, when known) is checked by
    :func:`frame_times` now; when the run's end is not known (at most ``longest`` s), the callable
    returned (``progress(t, tmax)``) refuses as soon as the simulated time ``t`` exceeds what
    :data:`MAX_FRAMES` frames can show, naming the speed that shows ``longest`` s (or a shorter
    ``option``). None where nothing is left to check."""
    if duration is not None:
        frame_times(0.0, float(duration), speed, fps)
        return None
    room = (MAX_FRAMES - 1) * speed / fps  # the simulated time MAX_FRAMES frames show (frames at both ends)
    need = longest * fps / (MAX_FRAMES - 1)
    e = 10.0 ** (math.floor(math.log10(need)) - 2)
    need = math.ceil(need / e - 1e-9) * e  # rounded up to three digits: the advice is enough

    def guard(t, tmax=None):
        if t > room:
            raise InputError(f"--speed: {speed:g} shows {room:.3g} s of the run in {MAX_FRAMES} frames at {fps} frames "
                             f"per second and the run is longer (up to {longest:g} s); give --speed "
                             f"{need:.3g} or more, or a shorter {option}")
    return None if room >= longest else guard


def check_stroke_duration(duration: float, speed: float = 1.0, fps: int = FPS) -> float:
    """The time of an animated stroke, s: in (0, :data:`MAX_STROKE_DURATION`] and long enough for
    :data:`MIN_FRAMES` frames at ``fps`` frames per second and playback ``speed`` (a stroke of 1e-308 s
    would be a single frame); InputError naming ``--duration`` otherwise."""
    if not (duration > 0 and duration <= MAX_STROKE_DURATION):
        raise InputError(f"--duration: must be a number in (0, {MAX_STROKE_DURATION:g}] s, got {duration:g}")
    shortest = (MIN_FRAMES - 1) * speed / fps
    if duration < shortest * (1 - 1e-12):
        raise InputError(f"--duration: {duration:g} s gives fewer than {MIN_FRAMES} frames at {fps} frames per second "
                         f"and --speed {speed:g}; give --duration {shortest:.3g} s or more")
    return float(duration)


def check_animation_path(path, option: str = "--animate") -> Path:
    """An animation's file name, checked before any work: .gif or .mp4 (with ffmpeg) in a writable folder."""
    from ..outdir import check_file

    p = check_file(path, option)
    ext = p.suffix.lower()
    if ext not in FORMATS:
        raise InputError(f"{option} {shown_path(p)}: the extension must be .gif or .mp4")
    if ext == ".mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise InputError(f"{option} {shown_path(p)}: an MP4 file needs ffmpeg, which is not installed; "
                             "write a .gif instead (Pillow)")
    return p


def check_speed(speed, option: str = "--speed") -> float:
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not math.isfinite(speed) or not 0 < speed <= 100:
        raise InputError(f"{option}: must be a number in (0, 100] (1 real time, 0.1 ten times slower), got {speed!r}")
    return float(speed)


def frame_times(t0: float, t1: float, speed: float, fps: int) -> np.ndarray:
    """The simulated instants of the frames (module docstring)."""
    step = speed / fps
    count = (t1 - t0) * fps / speed  # not (t1 - t0) / step: a tiny speed makes the step 0
    if not count <= MAX_FRAMES:  # NaN or infinite (a speed of 1e-320) included
        raise InputError(f"--speed: {speed:g} gives {count:.4g} frames at {fps} frames per second, more than "
                         f"{MAX_FRAMES}; give --speed {(t1 - t0) * fps / MAX_FRAMES:.3g} or more")
    n = int(math.floor(count * (1 + 1e-12))) + 1
    if n > MAX_FRAMES:
        raise InputError(f"--speed: {speed:g} gives {n} frames at {fps} frames per second, more than {MAX_FRAMES}; "
                         f"give --speed {step * fps * n / MAX_FRAMES:.3g} or more")
    return t0 + step * np.arange(n)


def animate_poses(path, hands, t, strokes, pipe=None, centers=None, texts=None, speed: float = 1.0, fps: int = FPS,
                  dpi: int = DPI, units: str = "m", option: str = "--animate", title: str = "") -> dict:
    """Write an animation of ``hands`` (one panel each) to ``path``; returns {"frames", "width_px", "height_px"}.

    ``t`` (n,) s; ``strokes``: hand name -> s (n,) m; ``centers``: hand name -> pipe centre (n, 2) m,
    loop frame (default the design's); ``texts``: (n,) lines shown beside the time stamp (the one
    nearest each frame's instant).
    """
    from matplotlib import animation

    from ..plots import new_figure

    p = check_animation_path(path, option)
    speed = check_speed(speed)
    k = check_units(units)
    t = np.asarray(t, dtype=float)
    times = frame_times(float(t[0]), float(t[-1]), speed, fps)
    hands = list(hands)
    w, h = STYLE["figsize"]
    fig = new_figure(figsize=(min(w * len(hands), 16.0), h), layout="constrained")
    axes = [fig.add_subplot(1, len(hands), j + 1) for j in range(len(hands))]
    for ax, hand in zip(axes, hands):
        x0, x1, y0, y1 = limits(hand, pipe)
        if centers is not None and hand.name in centers:
            c = np.asarray(centers[hand.name], dtype=float)
            r = 0.0 if pipe is None else make_pose(hand, None, pipe).pipe_radius
            x0, x1 = min(x0, c[:, 0].min() - r), max(x1, c[:, 0].max() + r)
            y0, y1 = min(y0, c[:, 1].min() - r), max(y1, c[:, 1].max() + r)
        ax.set_xlim(x0 * k, x1 * k)
        ax.set_ylim(y0 * k, y1 * k)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(f"x ({units})")
        ax.set_ylabel(f"y ({units})")
        ax.set_title(hand.name, fontsize=10)
    stamp = fig.text(0.01, 0.99, "", va="top", ha="left", fontsize=9, family="monospace")
    if title:
        fig.suptitle(title, fontsize=10)
    drawn: list = []
    speed_text = "real time" if speed == 1 else f"x{speed:g}"

    def update(j):
        for a in drawn:
            a.remove()
        drawn.clear()
        tj = float(times[j])
        for ax, hand in zip(axes, hands):
            s = float(np.interp(tj, t, strokes[hand.name]))
            s = min(max(s, hand.stroke[0]), hand.stroke[1])
            center = None
            if centers is not None and hand.name in centers:
                c = np.asarray(centers[hand.name], dtype=float)
                center = (float(np.interp(tj, t, c[:, 0])), float(np.interp(tj, t, c[:, 1])))
            before = set(ax.get_children())
            draw_pose(ax, make_pose(hand, s, pipe, center), k)
            drawn.extend(a for a in ax.get_children() if a not in before)
        line = ""
        if texts is not None:
            line = "  " + str(texts[int(np.argmin(np.abs(t - tj)))])
        stamp.set_text(f"t = {tj:8.4f} s ({speed_text}){line}")
        return drawn

    anim = animation.FuncAnimation(fig, update, frames=len(times), blit=False, repeat=False)
    writer = animation.PillowWriter(fps=fps) if p.suffix.lower() == ".gif" else animation.FFMpegWriter(fps=fps)
    from ..outdir import atomic_path

    with atomic_path(p, option) as tmp:  # the one writer of files (outdir): mode kept, removed on an error
        anim.save(str(tmp), writer=writer, dpi=dpi)
    return {"frames": len(times), "width_px": int(fig.get_figwidth() * dpi),
            "height_px": int(fig.get_figheight() * dpi)}


def animate_stroke(hand, path, pipe=None, duration: float | None = None, **kw) -> dict:
    """``hand`` over its stroke at constant rod speed in ``duration`` s (default Table 1's extend time,
    else 1 s), the stroke position and the rod speed beside the time stamp."""
    if duration is None:
        duration = hand.table1.extend_time if hand.table1 is not None else 1.0
    duration = check_stroke_duration(duration, kw.get("speed", 1.0), kw.get("fps", FPS))
    lo, hi = hand.stroke
    t = np.linspace(0.0, duration, 201)
    s = lo + (hi - lo) * t / duration
    texts = [f"s = {x * 1e3:7.2f} mm, rod speed {(hi - lo) / duration * 1e3:.4g} mm/s" for x in s]
    return animate_poses(path, [hand], t, {hand.name: s}, pipe=pipe, texts=texts,
                         title=f"hand {hand.name} over its stroke", **kw)


__all__ = ["animate_poses", "animate_stroke", "check_animation_path", "check_speed", "frame_times", "frames_guard",
           "UNITS", "FPS"]


def animate_runs(path, hands, series, pipe=None, title: str = "", **kw) -> dict:
    """An animation of simulated runs: ``series`` a list of dicts (``hand`` name, ``t`` s, ``s`` m and
    ``text`` (n,) lines), one per hand, on one time axis (each held at its ends beyond its own span)."""
    hands = {h.name: h for h in hands}
    t = np.unique(np.concatenate([np.asarray(x["t"], dtype=float) for x in series]))
    strokes, lines = {}, []
    for x in series:
        strokes[x["hand"]] = np.interp(t, x["t"], x["s"])
    for tj in t:
        parts = []
        for x in series:
            i = int(np.clip(np.searchsorted(x["t"], tj), 0, len(x["t"]) - 1))
            parts.append(f"{x['hand']}: {x['text'][i]}" if len(series) > 1 else str(x["text"][i]))
        lines.append("; ".join(parts))
    used = [hands[x["hand"]] for x in series]
    return animate_poses(path, used, t, strokes, pipe=pipe, texts=lines, title=title, **kw)


def run_series(run) -> dict:
    """A run of :mod:`pipeclamp.simulate` (a Simulation) or of the drive (a DriveRun) as a series of
    :func:`animate_runs`: the force (kN) and, for the drive, the bore pressure (MPa) beside the time stamp."""
    cols = run.columns()
    t = np.asarray(cols["t"], dtype=float)
    s = np.asarray(cols["s"], dtype=float)
    force = np.asarray(cols["force"], dtype=float)
    if "p_bore" in cols:
        p = np.asarray(cols["p_bore"], dtype=float)
        text = [f"F {f / 1e3:8.3f} kN, p_bore {q / 1e6:7.3f} MPa" for f, q in zip(force, p)]
    else:
        text = [f"F {f / 1e3:8.3f} kN" for f in force]
    if "clamp_force" in cols:
        c = np.asarray(cols["clamp_force"], dtype=float)
        text = [f"{a}, clamp {b / 1e3:7.3f} kN" for a, b in zip(text, c)]
    return {"hand": run.hand.name, "t": t, "s": s, "text": text}
