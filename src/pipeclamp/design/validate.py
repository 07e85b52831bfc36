"""Checks of a hand against its linkage: assembly over the stroke, the assembly branch, the claw.

* :func:`check_assembly`: every loop vector's length positive, the loop closing and free of dead
  points over the stroke (the Jacobian singular, or dphi1/ds zero), and the assembly branch: the
  one the start angles ``p1_start``/``p2_start`` match at ``s = stroke[0]`` within
  :data:`~.schema.BRANCH_TOLERANCE_DEG`, or the declared ``branch``, on which the start angles
  are then solved (where both are given they must agree);
* :func:`branch_signs`: which of the loop's two solutions (+1/-1) is the ``open`` and which the
  ``crossed`` assembly of a hand (see there);
* :func:`check_claw`: the pipe's centre on the hand's symmetry line (given as ``pipe_center`` or
  as ``pipe_distance`` along that line), inside a V's opening, clear of the open claws and closed
  on as the rod extends.

Where a :class:`Repairs` is passed, the stale derived fields it names are mended instead of refused
(the start angles solved on the declared or the nearest branch; the pipe's centre placed by
``pipe_distance`` or moved onto the symmetry line), and each mend is recorded: what
``pipeclamp design fix`` writes, and how :meth:`~.schema.Design.with_hand` follows an edit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import DesignError
from ..loop import LoopSpec
from .schema import BRANCH_TOLERANCE_DEG, LINE_TOLERANCE, RANGES, SINGULAR_TOLERANCE, STROKE_CHECK_POINTS

#: Derived fields a :class:`Repairs` may mend: the start angles (both) and the pipe's centre.
REPAIRABLE = ("p1_start", "pipe_center")
#: Decimals (m) to which a pipe centre placed by pipe_distance is rounded (far below LINE_TOLERANCE):
#: the reference hands' [x, y] come out exactly as written, without floating-point dust.
CENTER_DECIMALS = 12


@dataclass(frozen=True)
class Change:
    """One mended field: ``where`` (``hands.NAME``), ``key``, the ``old`` and ``new`` values (new: as
    solved), their ``unit`` and a ``note`` on how the new value was found."""

    where: str
    key: str
    old: object
    new: object
    unit: str
    note: str = ""


class Repairs:
    """Which stale derived fields loading may mend (a subset of :data:`REPAIRABLE`) and, after it,
    the :class:`Change` of each it mended."""

    def __init__(self, fields=REPAIRABLE):
        self.fields = set(fields)
        self.changes: list[Change] = []

    def mends(self, key: str) -> bool:
        return key in self.fields

    def add(self, *args, **kw) -> None:
        self.changes.append(Change(*args, **kw))


def fix_command(hint: str) -> str:
    return f"run `pipeclamp design fix {hint}`"


# --------------------------------------------------------------------------------------
# The assembly branch
# --------------------------------------------------------------------------------------
def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def branch_signs(loop: LoopSpec, geometry, stroke) -> tuple[dict | None, str]:
    """({"open": sign, "crossed": -sign}, "") for a hand whose loop closes over ``stroke``, or (None,
    why the words do not apply to it).

    The two solutions of the loop are mirror images of the arm tip about the straight line through
    the arm's pivot and the rod pin. The rod pin's line (the hand's symmetry line) crosses that line
    at the pin: ahead of the pin (the direction in which the pin moves as the rod extends, toward
    the pipe) it lies on one side, behind the pin (toward the cylinder) on the other. ``open``: the
    arm tip lies on the pipe's side; ``crossed``: on the cylinder's side. Neither changes along the
    stroke: the tip crosses the pivot-pin line only at a dead point, and the symmetry line ahead of
    the pin stays on its side as long as the pivot stays on its side of the symmetry line. All three reference hands are
    ``crossed``: at the stroke start the loop's quadrilateral (pivot, arm tip, rod pin, foot of the
    pivot on the symmetry line) crosses itself; the master's and positioning hand's arms reach
    across the symmetry line, like the blades of tongs.

    The words need an arm pivoted on the frame, a coupler and a rod pin sliding along a line
    (:func:`pipeclamp.contact.linkage.mounting`), and the pivot off that line.
    """
    from ..contact import linkage

    try:
        mount = linkage.mounting(loop)

        def solve(s):
            sol = loop.solve(s, geometry, 1)
            return sol.p1, sol.p2

        fr = linkage.frame(loop, mount, geometry, stroke, solve)
    except linkage.LinkageError as exc:
        return None, str(exc)
    s0 = np.array([float(stroke[0])])
    p1, p2 = solve(s0)
    pts = linkage.points(loop, mount, geometry, s0, p1, p2)
    tip = tuple(float(np.ravel(np.asarray(c, dtype=float) + 0.0 * s0)[0]) for c in pts["tip"])
    o, b, e = fr.pivot, fr.pin0, fr.rod_direction
    u = (b[0] - o[0], b[1] - o[1])
    front = _cross(u, e)
    side = _cross(u, (tip[0] - o[0], tip[1] - o[1]))
    scale = math.hypot(*u) * math.hypot(*e)
    if not (abs(front) > 1e-9 * scale) or not math.isfinite(side) or side == 0.0:
        return None, "the arm's pivot lies on the rod pin's line, so that the two assemblies are mirror images"
    sign = 1 if (side > 0) == (front > 0) else -1
    return {"open": sign, "crossed": -sign}, ""


def branch_label(b: int, words: dict | None) -> str:
    """``"crossed" (+1)``, or ``+1`` where the words do not apply."""
    if words:
        name = next(k for k, v in words.items() if v == b)
        return f'"{name}" ({b:+d})'
    return f"{b:+d}"


def _branch_value(b: int, words: dict | None) -> str:
    """The branch as a design file writes it: ``"crossed"``, or ``1``/``-1``."""
    if words:
        return '"' + next(k for k, v in words.items() if v == b) + '"'
    return str(b)


def check_assembly(w: str, loop: LoopSpec, geometry, stroke, start_deg, declared=None, repairs: Repairs | None = None,
                   hint: str = "FILE") -> tuple[int, tuple[float, float]]:
    """Check closure, dead points and the assembly branch over the stroke.

    ``start_deg``: the file's (p1_start, p2_start) in deg, or None; ``declared``: its ``branch``
    (``"open"``, ``"crossed"``, 1, -1) or None; at least one is given. Returns (branch, start
    angles in deg): the file's where it gives them, else solved at ``s = stroke[0]`` on the
    declared branch.
    """
    s0, s1 = stroke
    grid = np.linspace(s0, s1, STROKE_CHECK_POINTS)
    vals = {**geometry, "s": grid}
    for v in loop.vectors:
        length = np.broadcast_to(v.length.evaluate(vals), grid.shape)
        if np.any(length <= 0.0):
            j = int(np.argmax(length <= 0.0))
            raise DesignError(
                f"{w}: the length of loop vector '{v.name}' ({v.length_text}) must be positive over the stroke, "
                f"it is {length[j]:g} m at s = {grid[j]:.6g} m"
            )
    ref = tuple(math.radians(a) for a in start_deg) if start_deg is not None else (0.0, 0.0)
    sols = {b: loop.solve(grid, geometry, b, ref) for b in (1, -1)}
    closes = sols[1].closes
    if not np.all(closes):
        j = int(np.argmin(closes))
        raise DesignError(
            f"{w}: the loop does not close at s = {grid[j]:.6g} m; it must close over the whole stroke "
            f"[{s0:g}, {s1:g}] m"
        )
    cross = np.abs(sols[1].cross)
    if np.min(cross) < SINGULAR_TOLERANCE:
        j = int(np.argmin(cross))
        raise DesignError(
            f"{w}: dead point at s = {grid[j]:.6g} m inside the stroke [{s0:g}, {s1:g}] m "
            f"(the loop's Jacobian is singular: dphi1/ds unbounded)"
        )
    words = None
    sign = None
    if declared is not None:
        if isinstance(declared, str):
            words, why = branch_signs(loop, geometry, stroke)
            if words is None:
                raise DesignError(
                    f'{w}.branch: "{declared}" needs an arm pivoted on the frame, off the line of the rod pin that '
                    f"drives it through a coupler ({why}); give branch = 1 or -1, the sign of loop '{loop.name}''s "
                    "closed-form solution"
                )
            sign = words[declared]
        else:
            sign = int(declared)

    def solved(b, near) -> tuple[float, float]:
        sol = loop.solve(np.array([s0]), geometry, b, tuple(math.radians(a) for a in near))
        return math.degrees(float(sol.p1[0])), math.degrees(float(sol.p2[0]))

    if start_deg is None:
        branch = sign
        start = solved(branch, (0.0, 0.0))
    else:
        tol = math.radians(BRANCH_TOLERANCE_DEG)
        err = {}
        for b, sol in sols.items():
            e1 = abs(math.remainder(float(sol.p1[0]) - ref[0], 2 * math.pi))
            e2 = abs(math.remainder(float(sol.p2[0]) - ref[1], 2 * math.pi))
            err[b] = max(e1, e2)
        nearest = min((1, -1), key=lambda b: (err[b], -b))
        matched = [b for b in (nearest, -nearest) if err[b] <= tol]
        given = f"({start_deg[0]:g}, {start_deg[1]:g}) deg"
        if sign is None and matched:
            branch, start = matched[0], tuple(start_deg)
        elif sign is not None and sign in matched:
            branch, start = sign, tuple(start_deg)
        else:
            branch = nearest if sign is None else sign
            start = solved(branch, start_deg)
            if repairs is None or not repairs.mends("p1_start"):
                if words is None:
                    words = branch_signs(loop, geometry, stroke)[0]
                if sign is None:
                    alts = "; ".join(f"({a:.3f}, {b:.3f})" for a, b in (solved(x, start_deg) for x in (nearest, -nearest)))
                    raise DesignError(
                        f"{w}.p1_start/p2_start: {given} matches no assembly branch at s = {s0:g} m within "
                        f"{BRANCH_TOLERANCE_DEG} deg (the branches there: {alts} deg); {fix_command(hint)} to update "
                        f"them, or give branch = {_branch_value(nearest, words)} (the nearest) in their place"
                    )
                if matched:
                    raise DesignError(
                        f"{w}.branch: {branch_label(sign, words)} disagrees with p1_start/p2_start = {given}, which are "
                        f"on the branch {branch_label(-sign, words)} at s = {s0:g} m; give one of them, or "
                        f"{fix_command(hint)} to solve the start angles on branch {branch_label(sign, words)}"
                    )
                raise DesignError(
                    f"{w}.p1_start/p2_start: {given} are not on the branch {branch_label(sign, words)} at s = {s0:g} m "
                    f"within {BRANCH_TOLERANCE_DEG} deg (it has ({start[0]:.3f}, {start[1]:.3f}) deg there); "
                    f"{fix_command(hint)} to update them, or leave them out (branch gives them)"
                )
            if words is None:
                words = branch_signs(loop, geometry, stroke)[0]
            note = (f"on the declared branch {branch_label(branch, words)}" if sign is not None else
                    f"on the branch {branch_label(branch, words)}, the nearest to the old angles")
            for k, old, new in zip(("p1_start", "p2_start"), start_deg, start):
                repairs.add(w, k, old, new, "deg", note)
    ratio = sols[branch].dp1_ds
    scale = float(np.max(np.abs(ratio)))
    small = np.abs(ratio) <= 1e-9 * max(scale, 1.0)
    flips = np.nonzero(np.sign(ratio[1:]) != np.sign(ratio[:-1]))[0]
    if np.any(small) or flips.size:
        j = int(np.argmax(small)) if np.any(small) else int(flips[0])
        raise DesignError(
            f"{w}: dead point at s = {grid[j]:.6g} m inside the stroke [{s0:g}, {s1:g}] m "
            f"(the velocity ratio dphi1/ds is zero there: the cylinder cannot drive the arm)"
        )
    return branch, (float(start[0]), float(start[1]))


# --------------------------------------------------------------------------------------
# The pipe's centre on the symmetry line
# --------------------------------------------------------------------------------------
def _unit(e) -> tuple[float, float]:
    h = math.hypot(e[0], e[1])
    return e[0] / h, e[1] / h


def line_distance(fr, point) -> float:
    """The distance (m) of ``point``'s foot on the symmetry line from the arm pivot's foot there,
    positive in the direction in which the rod pin moves as the rod extends: the ``pipe_distance``
    of a pipe centre there."""
    ex, ey = _unit(fr.rod_direction)
    return (point[0] - fr.pivot[0]) * ex + (point[1] - fr.pivot[1]) * ey


def _clean(x: float) -> float:
    return round(x, CENTER_DECIMALS) + 0.0  # + 0.0: no -0.0


def center_at(fr, distance: float) -> tuple[float, float]:
    """The point of the symmetry line ``distance`` (m) from the arm pivot's foot on it (see
    :func:`line_distance`), rounded to :data:`CENTER_DECIMALS` decimals."""
    ex, ey = _unit(fr.rod_direction)
    px, py = fr.pin0
    t = (fr.pivot[0] - px) * ex + (fr.pivot[1] - py) * ey  # the foot: pin0 + t * e
    return _clean(px + (t + distance) * ex), _clean(py + (t + distance) * ey)


def onto_line(fr, point) -> tuple[float, float]:
    """The nearest point of the symmetry line to ``point`` (rounded as :func:`center_at`)."""
    return center_at(fr, line_distance(fr, point))


def _pair_text(p) -> str:
    return f"[{p[0]:.6g}, {p[1]:.6g}]"


def check_claw(w: str, claw, center, distance, loop: LoopSpec, geometry, stroke, branch: int, start_deg,
               repairs: Repairs | None = None, hint: str = "FILE") -> tuple[float, float]:
    """The pipe's centre of a hand with ``claw``, checked against its linkage: ``center`` (the file's
    pipe_center, or None) and ``distance`` (its pipe_distance, or None), one at least. Returns the
    centre (m, loop frame)."""
    from ..contact import features, linkage

    wc = f"{w}.claw"
    try:
        mount = linkage.mounting(loop)
        ref = tuple(math.radians(a) for a in start_deg)

        def solve(s):
            sol = loop.solve(s, geometry, branch, ref)
            return sol.p1, sol.p2

        fr = linkage.frame(loop, mount, geometry, stroke, solve)
    except linkage.LinkageError as exc:
        raise DesignError(f"{wc}: {exc}") from None
    line = f"the rod pin's line ({fr.describe_line()})"
    mend = repairs is not None and repairs.mends("pipe_center")
    if distance is not None:
        placed = center_at(fr, distance)
        low, high, _ = RANGES["position"]
        if not all(low <= x <= high for x in placed):
            raise DesignError(f"{w}.pipe_distance: {distance:g} m puts the pipe at {_pair_text(placed)} m, outside "
                              f"[{low:g}, {high:g}] m")
        if center is None:
            center = placed
        else:
            off = fr.offset(center)
            along = line_distance(fr, center)
            if abs(off) > LINE_TOLERANCE or abs(along - distance) > LINE_TOLERANCE:
                if not mend:
                    raise DesignError(
                        f"{w}.pipe_center: {_pair_text(center)} m disagrees with pipe_distance = {distance:g} m, which "
                        f"puts the pipe at {_pair_text(placed)} m on {line}; give one of them, or {fix_command(hint)} "
                        "to update pipe_center"
                    )
                repairs.add(w, "pipe_center", list(center), list(placed), "m",
                            f"pipe_distance = {distance:g} m along the symmetry line, {fr.describe_line()}")
                center = placed
    else:
        off = fr.offset(center)
        if abs(off) > LINE_TOLERANCE:
            moved = onto_line(fr, center)
            if not mend:
                raise DesignError(
                    f"{w}.pipe_center: must lie on the hand's symmetry line, {line}; "
                    f"[{center[0]:g}, {center[1]:g}] m is {abs(off):.6g} m off it; {fix_command(hint)} to move it onto "
                    f"the line, or give pipe_distance = {line_distance(fr, moved):.6g} (m along the line) in its place"
                )
            repairs.add(w, "pipe_center", list(center), list(moved), "m",
                        f"moved onto the symmetry line, {fr.describe_line()}")
            center = moved
    what = "pipe_center" if distance is None else "the pipe's centre (pipe_distance)"
    ends = np.array(stroke)
    p1, _ = solve(ends)
    theta = linkage.arm_angle(loop, mount, geometry, p1)
    gap = features.clearance(claw, fr.pivot, theta, center)
    if claw.kind == "v_block":
        inside = features.inside_v(claw, fr.pivot, theta, center)
        if inside[0] <= 0.0:
            raise DesignError(f"{wc}: {what} must lie inside the V's opening at the stroke start (the open claws); "
                              f"it is {-inside[0]:.6g} m behind a face")
    if not gap[0] > 0.0:
        raise DesignError(f"{wc}: at the stroke start (the open claws) the claw reaches past {what} "
                          f"(clearance {gap[0]:.6g} m); it must be clear of it")
    if not gap[1] < gap[0]:
        raise DesignError(f"{wc}: the claw must close on {what} as the rod extends: its clearance is "
                          f"{gap[0]:.6g} m at the stroke start and {gap[1]:.6g} m at the end")
    return (float(center[0]), float(center[1]))
