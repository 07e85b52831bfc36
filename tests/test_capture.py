"""pipeclamp capture: the stand as a body caught by the hands (issue 21's checks)."""

import math
import re

import numpy as np
import pytest

from pipeclamp.capture.run import capture, parse_sequence
from pipeclamp.capture.stand import make_stand
from pipeclamp.design import PAPER_ORDER, load_design, parse_design, reference_design_text
from pipeclamp.errors import InputError

DESIGN = load_design()
TEXT = reference_design_text()


def _with_claw(text, name, claw, center):
    """The design ``text`` with hand ``name``'s claw table replaced by the lines ``claw`` and its pipe_center by
    ``center`` (a TOML array): a claw of another kind than the reference's, which Design.with_hand would merge."""
    text = re.sub(rf"^\[hands\.{name}\.claw\].*\n(?:(?!\[).*(?:\n|$))*", f"[hands.{name}.claw]\n{claw}\n\n", text,
                  flags=re.M)
    head, rest = text.split(f"[hands.{name}]\n", 1)
    rest = re.sub(r"^pipe_center = \[[^\]]*\]", f"pipe_center = {center}", rest, count=1, flags=re.M)
    return head + f"[hands.{name}]\n" + rest


#: The adjusting hand's pad of the reference design before issue 21's claws: it touches every pipe between the
#: frame and the pipe's centre (its normal 45 deg from the symmetry line), so it pushes a free stand out of the hand.
NEAR_SIDE_PAD = ('kind = "pad"\npoint = [0.053, 0.179]\nradius = 0.0', "[0.163, 0.0]")


def _far_side_pads(text=TEXT):
    """The positioning hand with pads that touch the pipe's far side (their normals toward the hand),
    placed where a 5 in pipe touches them at s = 0.22 m: the claws pull the pipe in and trap it."""
    from pipeclamp.contact.kinematics import claw_kinematics

    design = parse_design(text)
    h = design.hand("positioning")
    c = claw_kinematics(h).at(np.array([0.22]))
    th, pv = float(c.theta[0]), c.pivot
    r, C = 0.0635, h.pipe_center
    P = (C[0] + r * math.cos(math.radians(60)), C[1] + r * math.sin(math.radians(60)))
    dx, dy = P[0] - pv[0], P[1] - pv[1]
    point = [math.cos(th) * dx + math.sin(th) * dy, -math.sin(th) * dx + math.cos(th) * dy]
    return design.with_hand("positioning", claw={"kind": "pad", "point": point, "radius": 0.0})


@pytest.mark.slow
def test_heavy_centred_pipe_clamped_by_the_master_hand_is_the_static_clamp():
    # a stand a billion times heavier barely moves under the claws' resultant: the fixed-pipe limit
    r = capture(DESIGN, sequence="master", drive="force", duration=0.25, mass_scale=1e9)
    force = float(np.sum(r.series["master:claw_normal"][-1]))
    static = DESIGN.hand("master").clamp("5in").clamp_force
    assert abs(force / static - 1) <= 2e-3
    assert abs(r.series["master:sdot"][-1]) < 1e-6  # at rest
    assert abs(r.energy["residual_J"]) <= 1e-6 * r.energy["cylinder_work_J"]


def test_centred_pipe_at_rest_between_open_claws_does_not_move():
    r = capture(DESIGN, sequence="none", duration=0.2, dt=0.01)
    for h in r.hands:
        assert np.max(np.abs(r.series[f"{h}:X"])) <= 1e-15
        assert np.max(r.series[f"{h}:claw_normal"]) == 0.0
    assert r.energy["kinetic_energy_J"] <= 1e-30  # at rest to rounding (a 1e-17 m/s drift of a 400 kg stand)


def test_the_pipe_s_position_in_each_loop_frame():
    """pipe_position_loop_m: the stand's axis in each hand's loop frame, pipe_center + X u + Y n; the
    reference hands' rods move along the loop frame's x (B = (s, l3), P = (s, 0)), so there it is
    pipe_center + (X, Y), its distance from pipe_center the centring error."""
    r = capture(DESIGN, sequence="none", duration=0.2, dt=0.02, offset=(0.004, -0.003), velocity=(0.01, 0.02))
    d = r.as_dict()["hands"]
    for h in r.hands:
        loop, X = np.array(d[h]["pipe_position_loop_m"]), r.series[f"{h}:X"]
        c = np.array(DESIGN.hand(h).pipe_center)
        assert np.max(np.abs(X[-1])) > 1e-3  # off centre
        assert np.max(np.abs(loop - (c + X))) <= 1e-15
        assert np.max(np.abs(np.hypot(*(loop - c).T) - np.array(d[h]["centring_error_m"]))) <= 1e-15


@pytest.mark.slow
def test_symmetric_start_gives_symmetric_claw_forces():
    r = capture(DESIGN, sequence="master", drive="force", duration=0.06, offset=(0.002, 0.0), velocity=(-0.05, 0.0))
    cn = r.series["master:claw_normal"]
    assert np.max(cn) > 1e4  # the claws struck the pipe
    assert np.max(np.abs(cn[:, 0] - cn[:, 1])) <= 1e-9 * np.max(cn)
    assert np.max(np.abs(r.series["master:X"][:, 1])) <= 1e-12  # and the stand stays on the line


@pytest.mark.slow
def test_small_swing_without_contact_is_the_physical_pendulum():
    st = make_stand("5in")
    w0 = st.pendulum_frequency
    period = 2 * math.pi / w0
    r = capture(DESIGN, sequence="none", hands=["adjusting"], offset=(0.0, 1e-3), duration=0.8 * period, dt=5e-3)
    y = r.series["adjusting:X"][:, 1]
    t = r.t
    k = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    assert len(k) == 2  # at a quarter and at three quarters of the period
    cross = [t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]) for i in k]
    # linear interpolation between samples 5 ms apart near a zero crossing: error ~ (w dt)^2 y'' terms, far below 1e-3
    assert abs(2 * (cross[1] - cross[0]) / period - 1) <= 1e-3
    # and the frequency itself against the textbook expression for a tube hanging from one end
    I = st.mass * (st.length ** 2 / 3 + (st.ro ** 2 + st.ri ** 2) / 4)
    assert w0 == pytest.approx(math.sqrt(st.mass * 9.80665 * st.length / 2 / I), rel=1e-15)


@pytest.mark.slow
def test_offset_pipe_pushed_by_the_pads_ends_on_the_centre_line():
    # pads on both hands: the adjusting hand's near-side pads push the stand away from the hands (+X), the
    # positioning hand's far-side pads pull it back: held between the two, each hand's pads push it onto the centre
    # line (Y = 0). A plastic contact (damping near critical for the stand's mass at the hands) keeps the pads on
    # the pipe.
    text = _with_claw(TEXT, "adjusting", *NEAR_SIDE_PAD)
    design = parse_design(_far_side_pads(text).to_toml() + "\n[contact]\ndamping = 3.0e5\n", "pads")
    assert design.hand("adjusting").claw.kind == design.hand("positioning").claw.kind == "pad"
    tol = 2e-3
    r = capture(design, sequence="adjusting@0,positioning@0.3", hands=["adjusting", "positioning"],
                offset=(0.0, 0.015), duration=0.8, dt=5e-3, centre_tolerance=tol)
    for h in ("adjusting", "positioning"):
        y = r.series[f"{h}:X"][:, 1]
        assert abs(y[0]) > 5 * tol  # it started off the line
        assert abs(y[-1]) <= tol
        cn = r.series[f"{h}:claw_normal"]
        assert np.any(np.max(cn, axis=0) > 0)  # a pad pushed it onto the line (it may let go once it is centred)
    e = r.energy
    assert abs(e["residual_J"]) <= 1e-6 * e["cylinder_work_J"]
    assert e["friction_loss_J"] > 0 and e["contact_loss_J"] > 0


def test_a_centred_5in_pipe_feels_no_resultant_along_the_line():
    """The reference claws are laid out to catch a free 5 in stand: with its centre on the hand's centre, the
    claws' normal forces (shared between a V's faces in proportion to their closing rates) have no resultant along
    the symmetry line. Checked from the gaps alone, by finite differences: a face's closing rate r = -dg/ds and
    its normal's part along the line a = dg/dX (the gap's growth as the pipe moves along the line), the resultant
    of forces N = lambda r being lambda * sum(r a)."""
    from pipeclamp.contact.kinematics import claw_kinematics

    for name in ("adjusting", "positioning", "master"):
        h = DESIGN.hand(name)
        cl = h.clamp("5in")
        assert abs(cl.line_force) <= 1e-4 * cl.clamp_force
        kin = claw_kinematics(h)
        u = np.array(kin.frame.rod_direction) / math.hypot(*kin.frame.rod_direction)
        C, rad, s = np.array(h.pipe_center), 0.127 / 2, cl.contact.s_contact
        ds = dx = 1e-7

        def gaps(s, x):
            return np.array([float(f["gap"][0]) for f in kin.at(np.array([s])).faces(h.claw, tuple(C + x * u), rad)])

        g = gaps(s, 0.0)
        touching = np.abs(g) <= 1e-8
        assert np.all(touching)  # the roller, and both faces of each V, touch at once
        r = -(gaps(s + ds, 0.0) - gaps(s - ds, 0.0)) / (2 * ds)
        a = (gaps(s, dx) - gaps(s, -dx)) / (2 * dx)
        assert np.all(r > 0)
        # zero to the design file's rounding (the roller's centre to 1e-6 m: 1e-5 of the clamp along the line)
        assert abs(np.dot(r, a)) <= 1e-4 * np.dot(r, r)
        if h.claw.kind == "v_block":  # a V's seat: its faces push along the line in opposite directions
            assert a[0] * a[1] < 0


@pytest.mark.slow
def test_the_reference_design_captures_a_swinging_stand_in_the_papers_order():
    tol = 2e-3
    r = capture(DESIGN, pipe="5in", offset=(0.0, 0.02), velocity=(0.0, -0.05), dt=1e-2, centre_tolerance=tol)
    sm = r.summary()
    assert [s.hand for s in r.sequence] == ["adjusting", "positioning", "master"]
    ev, st = r.events, r.starts
    assert st["adjusting"] == 0.0 and st["positioning"] == ev["adjusting"]["stopped"]
    assert st["master"] == ev["positioning"]["stopped"]
    assert sm["captured"] and sm["reason"] is None and sm["time_to_clamp_s"] > st["master"]
    for h in r.hands:  # centred in every hand, from the series itself
        assert r.centring_error(h)[-1] <= tol
        assert abs(r.series[f"{h}:X"][0, 1]) > 5 * tol  # it started off the line
    static = DESIGN.hand("master").clamp("5in").clamp_force  # the fixed-pipe clamp, recomputed
    assert abs(np.sum(r.series["master:claw_normal"][-1]) / static - 1) <= 0.02
    e = r.energy
    assert abs(e["residual_J"]) <= 1e-6 * e["cylinder_work_J"]


@pytest.mark.slow
def test_claws_that_push_the_stand_away_do_not_catch_it():
    # the adjusting hand alone: its V catches the stand; the pad of the earlier reference design, touching the
    # pipe between the frame and its centre, pushes it out of the hand, which then closes on nothing
    kw = dict(pipe="5in", sequence="adjusting", offset=(0.0, 0.02), velocity=(0.0, -0.05), dt=1e-2)
    good = capture(DESIGN, **kw).summary()
    assert good["captured"] and good["reason"] is None
    near = parse_design(_with_claw(TEXT, "adjusting", *NEAR_SIDE_PAD), "near-side pad")
    assert near.hand("adjusting").clamp("5in").line_force > 0.5 * near.hand("adjusting").clamp("5in").clamp_force
    r = capture(near, **kw)
    bad = r.summary()
    assert not bad["captured"] and bad["time_to_clamp_s"] is None
    assert bad["reason"].startswith("not centred in hand 'adjusting': ") and "\n" not in bad["reason"]
    X = r.series["adjusting:X"]
    assert X[-1, 0] > 0.05  # pushed out along +X, away from the hands
    assert np.max(r.series["adjusting:claw_normal"][-1]) == 0.0  # and let go


@pytest.mark.parametrize("text, msg", [
    ("adjusting,bogus", "no hand 'bogus'"),
    ("adjusting@contact", "has no hand before it"),
    ("adjusting,master@soon", "neither an event"),
    ("adjusting,adjusting", "named twice"),
])
def test_bad_sequences(text, msg):
    with pytest.raises(InputError, match=msg):
        parse_sequence(text, ["adjusting", "positioning", "master"])


def test_sequence_forms():
    s = parse_sequence(None, ["master", "positioning", "adjusting"])
    assert [x.hand for x in s] == ["adjusting", "positioning", "master"] == list(PAPER_ORDER)
    assert s[0].time == 0.0 and s[1].event == "stopped"
    s = parse_sequence("master@0.5,adjusting@contact", ["master", "adjusting"])
    assert s[0].time == 0.5 and s[1].event == "contact"
    assert parse_sequence("none", ["master"]) == []


@pytest.mark.slow
def test_the_envelope_on_dask_equals_a_plain_loop_and_its_parquet_file(tmp_path):
    import pyarrow.parquet as pq

    from pipeclamp.capture import envelope as E

    kw = dict(sequence="master@0", drive="force", duration=0.04, dt=0.005)
    offs, vels = E.parse_range("-0.01:0.01:2,0.005", "o"), E.parse_range("0,0", "v")
    on_dask = E.envelope(DESIGN, offs, vels, workers=2, **kw)
    plain = E.envelope(DESIGN, offs, vels, plain=True, **kw)
    assert list(on_dask["offset_x_m"]) == [-0.01, 0.01] and list(on_dask["offset_y_m"]) == [0.005, 0.005]
    for k in E.COLUMNS:
        np.testing.assert_array_equal(on_dask[k], plain[k])
    assert np.all(on_dask["peak_contact_force_N"] > 0)
    f = E.write_parquet(on_dask, tmp_path / "env.parquet")
    table = pq.read_table(f)
    for k in E.COLUMNS:
        np.testing.assert_array_equal(table.column(k).to_numpy(), on_dask[k])
    assert table.schema.metadata[b"unit:peak_contact_force_N"] == b"N"
    E.envelope_figure(on_dask, tmp_path / "env.png")
    assert (tmp_path / "env.png").stat().st_size > 1000


@pytest.mark.parametrize("text", ["0:1", "1:0:3,0", "0:1:1,0", "a,b"])
def test_bad_envelope_ranges(text):
    from pipeclamp.capture.envelope import parse_range

    with pytest.raises(InputError, match="--offset-range"):
        parse_range(text, "--offset-range")


@pytest.mark.parametrize("argv, text", [
    (["--out", "e.parquet"], "--out: only with --envelope"),
    (["--envelope"], "--envelope: give --offset-range"),
    (["--envelope", "--offset-range", "0:0.01:2,0", "--json"], "--json: not with --envelope"),
    (["--offset", "1,2,3"], "--offset: give two numbers"),
    (["--sequence", "none"], "duration: give it with sequence none"),
    (["--sequence", "master@later"], "neither an event"),
    pytest.param(["--offset", "0.1,0.05", "--sequence", "none", "--duration", "0.01"], "overlaps the open claws",
                 marks=pytest.mark.slow),
])
def test_capture_bad_input_is_one_line(argv, text, capsys):
    from pipeclamp.cli import main

    assert main(["capture", *argv]) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_the_capture_animates(tmp_path):
    from PIL import Image

    from pipeclamp.capture.plots import animate_capture, capture_figure

    r = capture(DESIGN, sequence="master@0", hands=["master"], drive="force", duration=0.04, dt=0.005,
                offset=(0.003, 0.002))
    f = tmp_path / "c.gif"
    info = animate_capture(r, DESIGN, f, speed=0.02, fps=10, dpi=20)
    assert info["frames"] == 21  # 0.04 s at 1/50 of real time is 2 s of video at 10 frames per second
    with Image.open(f) as im:
        assert im.n_frames == 21 and im.size == (info["width_px"], info["height_px"])
    capture_figure(r, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 1000


@pytest.mark.slow
def test_a_low_compensator_clamps_at_its_dead_headed_pressure():
    """The master hand on a pump whose compensator is set to 15 MPa (the design's supply_pressure 16 MPa):
    the valve held open, its bore settles at the dead-headed supply, and the clamp it reaches is the static
    clamp at that pressure (it was judged against 16 MPa's, 6.25 % away, and reported not captured)."""
    text = TEXT.replace("pump_flow = 1.021e-4", 'supply = "low"', 1).replace(
        "[friction]", "[hydraulics.supplies.low]\nmax_flow = 1.021e-4\ncompensator_pressure = 15e6\n\n[friction]", 1)
    d = parse_design(text)
    r = capture(d, sequence="master", dt=1e-2)
    sm = r.summary()
    assert sm["captured"] and sm["reason"] is None
    p_end = float(r.series["master:p_bore"][-1])  # the bore's pressure at the end of the run, from the run itself
    assert 0.99 * 15e6 < sm["static_clamp_pressure_Pa"] < 15e6  # the compensator's setting less its droop
    assert sm["static_clamp_pressure_Pa"] == pytest.approx(p_end, rel=1e-4)
    assert sm["static_clamp_force_N"] == pytest.approx(d.hand("master").clamp("5in", pressure=p_end).clamp_force,
                                                       rel=1e-4)
    assert sm["final_clamp_force_N"] == pytest.approx(sm["static_clamp_force_N"], rel=0.02)


@pytest.mark.slow
def test_a_free_pipe_is_judged_against_the_seated_clamp():
    """4-1/2 in in the master hand's V (one face touches it at pipe_center): the free stand settles
    on both faces, 12 % above the fixed-centre clamp; capture judges it against the seated clamp
    (hand.clamp(pipe, seated=True)), and a fixed pipe against the fixed-centre one."""
    design = load_design()
    h = design.hand("master")
    seated, held = h.clamp("4-1/2in", seated=True).clamp_force, h.clamp("4-1/2in").clamp_force
    free = capture(design, "4-1/2in", sequence="master", drive="force", friction=False, centre_tolerance=3e-3)
    sm = free.summary()
    assert sm["static_clamp_force_N"] == pytest.approx(seated, rel=1e-12)
    assert abs(sm["final_clamp_force_N"] / seated - 1) < 0.02 < abs(sm["final_clamp_force_N"] / held - 1)
    assert sm["captured"], sm["reason"]
    pinned = capture(design, "4-1/2in", sequence="master", drive="force", friction=False, fixed=True).summary()
    assert pinned["static_clamp_force_N"] == pytest.approx(held, rel=1e-12) and pinned["captured"]
