"""Gaps an audit of issues 19 and 25 found in the commands added since (capture, draw's and every
command's --animate): each bad value is refused in one line (status 2) before the work, never an
integrator's failure or an internal error after it."""

from __future__ import annotations

import math

import pytest

from hostile import cli_inline
from pipeclamp.errors import InputError
from pipeclamp.mechanism_view.animate import MAX_FRAMES, frame_times


@pytest.mark.parametrize("argv,names", [
    (["capture", "--velocity", "1e10,0"], "--velocity"),
    (["capture", "--velocity", "0,-11"], "--velocity"),
    (["capture", "--sequence", "master@1e308"], "--sequence"),
    (["capture", "--sequence", "master@30.5"], "--sequence"),
])
def test_capture_refuses_starting_states_and_start_times_it_cannot_carry(argv, names):
    code, out, err = cli_inline(argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and names in err and "report it" not in err, err


@pytest.mark.parametrize("speed", [5e-324, 1e-300, 1e-3])
def test_an_animation_of_too_many_frames_is_one_line_with_a_readable_count(speed):
    with pytest.raises(InputError) as e:
        frame_times(0.0, 3.0, speed, 20)
    text = str(e.value)
    assert "\n" not in text and len(text) < 200 and str(MAX_FRAMES) in text
    assert "--speed 0.02 or more" in text


def test_frame_times_at_the_limit():
    t = frame_times(0.0, 3.0, 3.0 * 20 / (MAX_FRAMES - 1), 20)
    assert len(t) == MAX_FRAMES and math.isclose(t[-1], 3.0)


@pytest.mark.parametrize("argv", [
    ["linearize", "master", "--s", "0.22", "--sdot", "1e308"],
    ["linearize", "master", "--s", "0.22", "--moment", "1e308"],
    ["linearize", "master", "--s", "0.22", "--moment", "-1e308", "--command", "0.5"],
])
def test_linearize_beyond_the_numbers_is_no_steady_point_not_a_lapack_error(argv, capfd):
    code, out, err = cli_inline(argv)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "no steady operating point" in err, err
    assert "DLASCL" not in capfd.readouterr().out  # LAPACK's own text is never reached


def test_linearize_refuses_a_valve_command_with_the_force_drive():
    code, out, err = cli_inline(["linearize", "master", "--s", "0.22", "--drive", "force", "--command", "0.3"])
    assert code == 2 and out == "" and err.count("\n") == 1 and "command" in err and "valve" in err
