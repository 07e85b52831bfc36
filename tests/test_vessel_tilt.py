"""sea-state's static heel: the in-plane weight on the claws' faces (contact.vessel.carry_in_plane)."""

import math

import numpy as np
import pytest

import pipeclamp
from pipeclamp.contact.vessel import carry_in_plane, slip_margins

HALF = math.radians(50.0)  # V block: faces' normals at +-50 deg from +x
NORMALS = [(math.cos(HALF), math.sin(HALF)), (math.cos(HALF), -math.sin(HALF))]


def test_v_block_load_into_the_v_is_split_by_its_faces():
    # the load pushes the pipe into the V (along -x): each face takes F / (2 cos(half))
    F = 800.0
    forces, rem = carry_in_plane(NORMALS, [1000.0, 1000.0], (-F, 0.0))
    assert forces == pytest.approx([1000.0 + F / (2 * math.cos(HALF))] * 2, rel=1e-12)
    assert np.all(rem == 0.0)


def test_v_block_sideways_load_by_hand():
    # a load along +y: the faces change by -+F / (2 sin(half)) (equal stiffness along the normals)
    F = 300.0
    forces, rem = carry_in_plane(NORMALS, [1000.0, 1000.0], (0.0, F))
    d = F / (2 * math.sin(HALF))
    assert abs(forces[0] - (1000.0 - d)) <= 1e-9 * 1000 and abs(forces[1] - (1000.0 + d)) <= 1e-9 * 1000
    assert np.all(rem == 0.0)


def test_v_block_face_lifts_off_and_the_rest_goes_to_friction():
    # beyond 2 sin(half) N0 the first face would pull: it lifts off, its preload's push joins the
    # load (the preloads' resultant is held as the clamp holds it), and the second face alone takes
    # the component along its normal on top of its preload
    F = 2000.0
    forces, rem = carry_in_plane(NORMALS, [1000.0, 1000.0], (0.0, F))
    ext = np.array([0.0, F]) + 1000.0 * np.array(NORMALS[0])
    n2 = np.array(NORMALS[1])
    assert forces[0] == 0.0
    assert abs(forces[1] - (1000.0 - n2 @ ext)) <= 1e-9 * F
    np.testing.assert_allclose(rem, ext - n2 * (n2 @ ext), atol=1e-9 * F)


def test_level_heel_gives_todays_margin_and_a_heel_changes_it():
    h = pipeclamp.load_design().hand("master")
    r0 = slip_margins(h, ["5in"], static_tilt_deg=0.0)[0]
    assert r0.static["margin"] == r0.capacity / (r0.mass * 9.80665)
    r1, r2 = (slip_margins(h, ["5in"], static_tilt_deg=t)[0] for t in (15.0, -15.0))
    assert r1.static["margin"] != pytest.approx(r0.static["margin"], rel=1e-3)
    assert r1.static["margin"] != pytest.approx(r2.static["margin"], rel=1e-3)


def test_the_static_force_for_the_margin_gives_the_margin_at_that_clamp():
    # the bisection scales the clamp's normal forces; the clamp recomputed at the force found (the
    # statics, not the scaling) gives the required static margin
    from pipeclamp.contact import vessel as V
    from pipeclamp.contact.statics import clamp

    h = pipeclamp.load_design().hand("master")
    cl = clamp(h, "5in")
    w = cl.contact.pipe.mass(28.0) * 9.80665
    for tilt in (30.0, -30.0):
        axial, lateral = w * math.cos(math.radians(tilt)), (-w * math.sin(math.radians(tilt)), 0.0)
        normals, pre = V._claw_normals(h, cl)
        F = V._static_force(cl, normals, pre, lateral, axial, 3.0)
        cl2 = clamp(h, "5in", force=F)
        forces, rem = V.carry_in_plane(*V._claw_normals(h, cl2), lateral)
        assert cl2.grip_friction * np.sum(forces) / math.hypot(axial, np.hypot(*rem)) == pytest.approx(3.0, rel=1e-9)
