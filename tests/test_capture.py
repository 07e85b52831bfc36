"""pipeclamp capture: the stand as a body caught by the hands (issue 21's checks)."""

import math

import numpy as np
import pytest

from pipeclamp.capture.run import capture, parse_sequence
from pipeclamp.capture.stand import make_stand
from pipeclamp.design import load_design
from pipeclamp.errors import InputError

DESIGN = load_design()


def _far_side_pads():
    """The positioning hand with pads that touch the pipe's far side (their normals toward the hand),
    placed where a 5 in pipe touches them at s = 0.22 m: the claws pull the pipe in and trap it."""
    from pipeclamp.contact.kinematics import claw_kinematics

    h = DESIGN.hand("positioning")
    c = claw_kinematics(h).at(np.array([0.22]))
    th, pv = float(c.theta[0]), c.pivot
    r, C = 0.0635, h.pipe_center
    P = (C[0] + r * math.cos(math.radians(60)), C[1] + r * math.sin(math.radians(60)))
    dx, dy = P[0] - pv[0], P[1] - pv[1]
    point = [math.cos(th) * dx + math.sin(th) * dy, -math.sin(th) * dx + math.cos(th) * dy]
    return DESIGN.with_hand("positioning", claw={"kind": "pad", "point": point, "radius": 0.0})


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
    # the adjusting hand's pads push the stand away from the hands (+X), the positioning hand's far-side
    # pads pull it back: held between the two, each hand's pads push it onto the centre line (Y = 0).
    # A plastic contact (damping near critical for the stand's mass at the hands) keeps the pads on the pipe.
    from pipeclamp.design.parse import parse_design

    design = parse_design(_far_side_pads().to_toml() + "\n[contact]\ndamping = 3.0e5\n", "far-side pads")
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
    assert [x.hand for x in s] == ["adjusting", "positioning", "master"]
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
