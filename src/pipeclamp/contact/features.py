"""Where a claw's contact feature meets a pipe: the gap, normal and contact point of each face.

For an arm at direction angle theta (rad) about its pivot O (m, loop frame), a pipe of radius r
centred at C, and the claw's feature (:class:`~pipeclamp.contact.claw.Claw`, in the arm frame),
each contact face gives

* ``gap`` (m): the clearance between the face and the pipe, negative where they overlap;
* ``normal`` (nx, ny): the unit direction in which the face pushes the pipe (toward its centre);
* ``point`` (tx, ty): the contact point on the claw (the point of the face nearest to C).

A pad or roller (point P, radius rho) touches when |C - P| = r + rho; a V-block face (a ray from
the apex Q) when its distance from C equals r (where C projects behind the apex, onto the apex
itself; where C lies behind a face's line, inside the claw, the overlap with that face). The gap's rate with the piston coordinate follows from the Jacobian of the contact point,
the claw's material point at ``point`` turning with the arm, dT/ds = theta' * perp(T - O):

    d(gap)/ds = -normal . dT/ds = -theta' * ((T - O) x normal)          (2-D cross product)

which holds for every kind (the offset from the contact point to the pipe's centre lies along the
normal). All functions take numpy arrays or CasADi expressions (``ops``).
"""

from __future__ import annotations

import numpy as np

from .linkage import NumpyOps


def _rot(theta, x, y, ops):
    c, s = ops.cos(theta), ops.sin(theta)
    return c * x - s * y, s * x + c * y


def faces(claw, pivot, theta, center, r, ops=NumpyOps) -> list[dict]:
    """The contact faces of one claw (see the module docstring); ``r`` the pipe's radius, m."""
    ox, oy = pivot
    cx, cy = center
    dx0, dy0 = _rot(theta, claw.point[0], claw.point[1], ops)
    px, py = ox + dx0, oy + dy0  # the feature's point in the loop frame
    dx, dy = cx - px, cy - py
    dist = ops.sqrt(dx * dx + dy * dy)
    if claw.kind in ("pad", "roller"):
        nx, ny = dx / dist, dy / dist
        rho = claw.radius
        return [{"gap": dist - rho - r, "normal": (nx, ny), "point": (px + rho * nx, py + rho * ny), "depth": dist - rho}]
    out = []
    b = np.radians(claw.bisector_deg)  # numpy: a claw's angles may be arrays (a design study's rows)
    a = np.radians(claw.half_angle_deg)
    for side in (1.0, -1.0):  # face 1 at bisector + half_angle, face 2 at bisector - half_angle
        phi = theta + b + side * a
        ux, uy = ops.cos(phi), ops.sin(phi)
        # inward normal: the face direction turned toward the bisector
        nx, ny = side * uy, -side * ux
        t = dx * ux + dy * uy  # projection of C - Q on the face
        h = dx * nx + dy * ny  # signed distance of C from the face's line (> 0 inside the V)
        # on the face where C projects onto it, or behind the face's line (C inside the claw: an overlap)
        on_face = ops.either(t >= 0, h < 0)
        gap = ops.where(on_face, h - r, dist - r)
        nxe = ops.where(on_face, nx, dx / dist)
        nye = ops.where(on_face, ny, dy / dist)
        txe = ops.where(on_face, px + t * ux, px)
        tye = ops.where(on_face, py + t * uy, py)
        out.append({"gap": gap, "normal": (nxe, nye), "point": (txe, tye), "depth": ops.where(on_face, h, dist),
                    "inside": h})
    return out


def clearance(claw, pivot, theta, center, ops=NumpyOps):
    """The largest pipe radius that fits (m): the smallest distance from C to the claw's faces.

    For a V-block this is meaningful where C lies inside the V's opening (:func:`inside_v`)."""
    fs = faces(claw, pivot, theta, center, 0.0, ops)
    c = fs[0]["gap"]
    for f in fs[1:]:
        c = ops.fmin(c, f["gap"])
    return c


def inside_v(claw, pivot, theta, center, ops=NumpyOps):
    """For a V-block: the smaller signed distance of C from the two faces' lines (> 0: inside the V)."""
    fs = faces(claw, pivot, theta, center, 0.0, ops)
    return ops.fmin(fs[0]["inside"], fs[1]["inside"])


def gap_rate(face: dict, pivot, dtheta_ds):
    """d(gap)/ds (m/m) of a face, from the contact point's Jacobian (module docstring)."""
    tx, ty = face["point"]
    nx, ny = face["normal"]
    rx, ry = tx - pivot[0], ty - pivot[1]
    return -dtheta_ds * (rx * ny - ry * nx)
