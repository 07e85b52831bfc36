"""The grip under the vessel's motion, against hand calculations."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from pipeclamp import pipes
from pipeclamp.contact import vessel as V
from pipeclamp.errors import InputError

G = pipes.GRAVITY


def test_constant_tilt_by_hand(design, tmp_path):
    """A vessel heeled by a constant 12 deg (a time series): the claws carry m*g, of which m*g*cos
    along the pipe and m*g*sin in their plane; the margin is mu * clamp force / (m*g)."""
    f = tmp_path / "heel.csv"
    f.write_text("t,roll_deg\n" + "".join(f"{t},12.0\n" for t in np.linspace(0, 5, 11)))
    h = design.hand("master")
    (res,) = V.slip_margins(h, ["5in"], V.VesselMotion.from_csv(f), height=25.0, static_tilt_deg=12.0)
    m = 29.02 * 28.0
    clamp = h.clamp("5in").clamp_force
    d = res.dynamic
    assert d["demand"] == pytest.approx(m * G, rel=1e-12)
    assert d["axial"] == pytest.approx(m * G * math.cos(math.radians(12)), rel=1e-12)
    assert d["in_plane"] == pytest.approx(m * G * math.sin(math.radians(12)), rel=1e-12)
    assert res.min_margin == pytest.approx(0.2 * clamp / (m * G), rel=1e-12)
    assert res.static["in_plane"] == pytest.approx(d["in_plane"], rel=1e-12)


def test_harmonic_roll_by_hand(design):
    """At the end of a roll of amplitude A and period T the vessel is heeled by A and turns back
    with angular acceleration w^2*A: a pipe h above the axis needs m*g*cos(A) along it and
    m*(g*sin(A) + w^2*A*h) across it; that is the worst instant of the cycle."""
    h = design.hand("master")
    A, T, height = 22.5, 10.0, 30.0
    (res,) = V.slip_margins(h, ["6-5/8in"], V.VesselMotion.harmonic(roll_deg=A, roll_period=T), height=height)
    m, a, w = 37.5 * 28.0, math.radians(A), 2 * math.pi / T
    axial, across = m * G * math.cos(a), m * (G * math.sin(a) + w * w * a * height)
    d = res.dynamic
    assert d["axial"] == pytest.approx(axial, rel=1e-9) and d["in_plane"] == pytest.approx(across, rel=1e-9)
    assert d["demand"] == pytest.approx(math.hypot(axial, across), rel=1e-9)
    assert d["time"] == pytest.approx(T / 4) and d["roll_deg"] == pytest.approx(A)
    cap = 0.2 * h.clamp("6-5/8in").clamp_force
    assert res.min_margin == pytest.approx(cap / math.hypot(axial, across), rel=1e-9)
    # the pressure reported gives the required margin at that worst instant
    (again,) = V.slip_margins(h, ["6-5/8in"], V.VesselMotion.harmonic(roll_deg=A, roll_period=T), height=height,
                              pressure=res.required_pressure)
    assert again.min_margin == pytest.approx(V.DEFAULT_MARGIN, rel=1e-9)
    # above the design's supply; at that pressure it asks for itself again (within_supply there compares two
    # pressures equal to rounding, so it is not asserted)
    assert res.within_supply is False and res.required_pressure > h.hydraulics.supply_pressure
    assert again.required_pressure == pytest.approx(res.required_pressure, rel=1e-12)


def test_heave_and_pitch_by_hand(design):
    h = design.hand("master")
    mo = V.VesselMotion.harmonic(heave_m=2.0, heave_period=8.0)
    (res,) = V.slip_margins(h, ["4in"], mo, height=30.0)
    m = 20.83 * 28.0
    assert res.dynamic["demand"] == pytest.approx(m * (G + 2.0 * (2 * math.pi / 8.0) ** 2), rel=1e-9)
    # pitch alone about the transverse axis is roll turned by 90 deg: the same loads
    r1 = V.slip_margins(h, ["4in"], V.VesselMotion.harmonic(pitch_deg=5.0, pitch_period=7.0))[0].dynamic
    r2 = V.slip_margins(h, ["4in"], V.VesselMotion.harmonic(roll_deg=5.0, roll_period=7.0))[0].dynamic
    assert r1["demand"] == pytest.approx(r2["demand"], rel=1e-12) and r1["axial"] == pytest.approx(r2["axial"], rel=1e-12)


def test_defaults_and_input_errors(design):
    mo = V.VesselMotion.harmonic()
    assert mo.roll.amplitude == pytest.approx(math.radians(22.5)) and mo.pitch is None
    with pytest.raises(InputError, match="roll: give both its amplitude"):
        V.VesselMotion.harmonic(roll_deg=5.0)
    with pytest.raises(InputError, match="heave period: must be > 0 s"):
        V.VesselMotion.harmonic(heave_m=1.0, heave_period=0.0)
    with pytest.raises(InputError, match="not in the catalogue"):
        V.slip_margins(design.hand("master"), [0.1])
    res = V.slip_margins(design.hand("master"), ["5in"])[0]
    assert res.static["tilt_deg"] == 15.0 and res.min_margin == min(res.static["margin"], res.dynamic["min_margin"])


def run(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_sea_state():
    p = run("sea-state", "--all-pipes", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert [r["pipe"] for r in out["pipes"]] == pipes.names()
    assert all(r["min_slip_margin"] > 0 and r["required_pressure_Pa"] > 0 for r in out["pipes"])
    p = run("sea-state", "--pipe", "5in", "--roll-deg", "10", "--roll-period", "12", "--heave-m", "1",
            "--heave-period", "9")
    assert p.returncode == 0 and "5in" in p.stdout and "heave 1 m, period 9 s" in p.stdout
    p = run("sea-state", "--roll-deg", "10")
    assert p.returncode == 2 and p.stderr.count("\n") == 1
