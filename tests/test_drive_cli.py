"""The drive's command line and design fields: JSON, CSV, plots, one-line errors, validation."""

import json
import subprocess
import sys

import pytest

from pipeclamp.design import parse_design
from pipeclamp.errors import DesignError

from conftest import slow_after
from drive_designs import replace_in_reference

KEYS = ["t", "s", "sdot", "sddot", "phi1", "dphi1", "u", "spool", "p_bore", "p_annulus", "q_bore", "q_annulus", "force"]


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_valve_json_csv_and_plot(tmp_path):
    p = _cli("simulate", "adjusting", "--drive", "valve", "--valve", "0.5", "--json", "--csv", str(tmp_path / "a.csv"),
             "--plot", str(tmp_path / "a.png"))
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert list(out) == KEYS + ["summary"]
    assert len({len(out[k]) for k in KEYS}) == 1
    sm = out["summary"]
    for k in ("stroke_reached_m", "time_to_reach_s", "peak_pressure_bore_Pa", "peak_pressure_annulus_Pa",
              "supply_energy_J", "throttling_loss_J", "mechanical_work_J", "compression_energy_J"):
        assert isinstance(sm[k], float), k
    assert sm["reached_end"] and 0 < sm["time_to_reach_s"] < sm["duration_s"]
    head = (tmp_path / "a.csv").read_text().splitlines()[0]
    assert head.startswith("t (s),s (m),sdot (m/s)") and "p_bore (Pa)" in head and "q_bore (m^3/s)" in head
    assert (tmp_path / "a.png").stat().st_size > 10_000


@pytest.mark.slow
def test_valve_csv_and_track(tmp_path):
    f = tmp_path / "u.csv"
    f.write_text("t,u\n0,0\n0.05,0.6\n0.3,0.6\n0.35,-0.4\n0.6,-0.4\n")
    p = _cli("simulate", "positioning", "--drive", "valve", "--valve-csv", str(f), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["t"][-1] == pytest.approx(0.6) and out["summary"]["source"] == "csv:u.csv"
    p = _cli("simulate", "positioning", "--drive", "valve", "--track", "table1-smooth", "--ramp", "0.08")
    assert p.returncode == 0, p.stderr
    assert "tracking error: max" in p.stdout and "mm" in p.stdout
    p = _cli("simulate", "positioning", "--drive", "valve", "--track", "table1", "--json")
    sm = json.loads(p.stdout)["summary"]
    # (the reference's pump gives just Table 1's speed: the rod cannot catch up the lag of Table 1's
    # instant start while the move lasts, a few milliseconds of it at 80 mm/s)
    assert sm["tracking_error_max_m"] < 4e-3 and "tracking_error_rms_m" in sm


@pytest.mark.slow
def test_track_json_carries_the_position_loop_s_margins():
    """simulate --track: the closed loop's margins and bandwidth as numbers (position_loop), the ones the
    note prints; the gains' rule (60 deg of phase margin, at least 10 dB of gain margin) met as
    python-control's margin measures it on the loop's frequency response."""
    import re

    pytest.importorskip("control")
    p = _cli("simulate", "master", "--drive", "valve", "--track", "table1-smooth", "--json")
    assert p.returncode == 0, p.stderr
    sm = json.loads(p.stdout)["summary"]
    lp = sm["position_loop"]
    assert lp["computed_by"] == "python-control"
    assert lp["phase_margin_deg"] == pytest.approx(60.0, abs=0.5)
    assert lp["gain_margin_dB"] >= 10.0 - 1e-6
    assert lp["crossover_Hz"] < lp["gain_margin_frequency_Hz"] and lp["bandwidth_Hz"] > lp["crossover_Hz"]
    note = next(n for n in sm["notes"] if n.startswith("position loop"))
    got = [float(x) for x in re.findall(r"([-0-9.e+]+) (?:dB|Hz|deg)", note)]
    want = [lp[k] for k in ("gain_margin_dB", "gain_margin_frequency_Hz", "phase_margin_deg", "crossover_Hz",
                            "bandwidth_Hz")]
    assert got == pytest.approx(want, rel=5e-3)


@pytest.mark.slow
def test_hands_reports_the_lowest_natural_frequency(design):
    p = _cli("hands", "--json")
    rows = json.loads(p.stdout)["hands"]
    for r in rows:
        w, s = design.hand(r["hand"]).lowest_natural_frequency()
        assert r["natural_frequency_min_rad_per_s"] == pytest.approx(w, rel=1e-12)
        assert r["natural_frequency_min_Hz"] == pytest.approx(w / (2 * 3.141592653589793), rel=1e-12)
    assert "omega_h min (Hz)" in _cli("hands").stdout


@pytest.mark.parametrize(
    "args, pattern",
    slow_after(5, [
        (("master", "--valve", "0.3"), "--valve: only with --drive valve"),
        (("master", "--track", "table1"), "--track: only with --drive valve"),
        (("master", "--drive", "force", "--force", "10", "--duration", "1", "--valve", "0.2"), "--valve: only with --drive valve"),
        (("master", "--drive", "valve"), "give one of --valve U, --valve-csv FILE or --track PROFILE"),
        (("master", "--drive", "valve", "--valve", "0.3", "--track", "table1"), "give one of --valve U"),
        (("master", "--drive", "valve", "--valve", "1.5"), "--valve: the valve command must be a number in [-1, 1]"),
        (("master", "--drive", "valve", "--valve", "0.3", "--force", "5"), "--force: only with --drive force"),
        (("master", "--drive", "valve", "--valve", "0.3", "--profile", "table1"), "--profile: only with --drive profile"),
        (("master", "--drive", "valve", "--track", "table1", "--duration", "2"), "with --track the run lasts"),
        (("master", "--drive", "valve", "--track", "table1", "--ramp", "0.1"), "--ramp: only with a table1-smooth"),
        (("master", "--drive", "valve", "--valve", "0.3", "--no-friction"), "--no-friction: only with --model multibody"),
        (("master", "--drive", "valve", "--track", "table1", "--model", "multibody"), "--track: the position controller"),
        (("--all", "--drive", "valve", "--valve", "0.3"), "give one HAND, not --all"),
        (("master", "--drive", "valve", "--valve", "0.3", "--duration", "-1"), "duration: must be a finite number > 0 s"),
        (("master", "--drive", "valve", "--track", "nonsense"), "--track: must be table1"),
        (("master", "--duration", "2"), "--duration: only with --drive force or --drive valve"),
        (("master", "--drive", "valve", "--valve-csv", "/nonexistent.csv"), "cannot be read"),
    ]),
)
def test_cli_errors(args, pattern):
    p = _cli("simulate", *args)
    assert p.returncode == 2 and pattern in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { bandwidth = 0 }",
         "hands.master.valve.bandwidth: must be > 0 Hz and <= 1e+06 Hz, got 0 Hz"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { damping = -1 }",
         "hands.master.valve.damping: must be > 0 and <= 100, got -1"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { rated_flow = \"x\" }",
         "hands.master.valve.rated_flow: expected a finite number in m^3/s"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { laminar_pressure = 4e6 }",
         "hands.master.valve.laminar_pressure: must be below rated_pressure_drop = 3.5e+06 Pa, got 4e+06 Pa"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { center_leakage = -1e-12 }",
         "hands.master.valve.center_leakage: must be >= 0 m^3/(s*Pa)"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = { stroke = 1 }",
         "hands.master.valve: unknown field 'stroke'"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045 }\nvalve = 3",
         "hands.master.valve: expected a table"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, dead_volume_bore = 0 }",
         "hands.master.cylinder.dead_volume_bore: must be > 0 m^3 and <= 1 m^3, got 0 m^3"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, leakage = -1 }",
         "hands.master.cylinder.leakage: must be >= 0 m^3/(s*Pa)"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, seal_viscous = inf }",
         "hands.master.cylinder.seal_viscous: expected a finite number in N*s/m"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, seal_coulomb = 500, seal_breakaway = 400 }",
         "hands.master.cylinder.seal_breakaway: must be >= seal_coulomb = 500 N"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, seal_stribeck_velocity = 0 }",
         "hands.master.cylinder.seal_stribeck_velocity: must be > 0 m/s"),
        ("cylinder = { bore = 0.100, rod = 0.045 }", "cylinder = { bore = 0.100, rod = 0.045, cushion = 1 }",
         "hands.master.cylinder: unknown field 'cushion'"),
        ("return_pressure = 0.0        # Pa", "return_pressure = 0.0\nrelief_pressure = 15e6",
         "hydraulics.relief_pressure: must be > supply_pressure = 1.6e+07 Pa, got 1.5e+07 Pa"),
        ("return_pressure = 0.0        # Pa", "return_pressure = 0.0\nbulk_modulus = -1e9",
         "hydraulics.bulk_modulus: must be > 0 Pa"),
        ("return_pressure = 0.0        # Pa", "return_pressure = 0.0\noil_density = 0",
         "hydraulics.oil_density: must be > 0 kg/m^3"),
    ],
)
def test_drive_fields_are_validated(old, new, pattern):
    with pytest.raises(DesignError) as e:
        parse_design(replace_in_reference(old, new))
    assert pattern in str(e.value) and "\n" not in str(e.value)


def test_drive_fields_are_read_and_round_trip():
    text = replace_in_reference(
        "cylinder = { bore = 0.100, rod = 0.045 }",
        "cylinder = { bore = 0.100, rod = 0.045, dead_volume_bore = 2e-4, seal_coulomb = 300, seal_viscous = 10 }\n"
        "valve = { bandwidth = 80.0, rated_flow = 5e-4, center_leakage = 1e-13 }",
    )
    text = text.replace("return_pressure = 0.0        # Pa", "return_pressure = 0.0\nbulk_modulus = 1.4e9\nrelief_pressure = 2e7")
    text += "\n[hands.adjusting.valve]\ndamping = 0.9\nlaminar_pressure = 2e5\n"
    d = parse_design(text)
    h = d.hand("master")
    assert (h.valve.bandwidth, h.valve.rated_flow, h.valve.center_leakage, h.valve.damping) == (80.0, 5e-4, 1e-13, 0.7)
    assert (h.cylinder.dead_volume_bore, h.cylinder.seal_coulomb, h.cylinder.seal_breakaway) == (2e-4, 300, 450)
    assert (d.hydraulics.bulk_modulus, d.hydraulics.relief_pressure) == (1.4e9, 2e7)
    a = d.hand("adjusting")
    assert (a.valve.damping, a.valve.laminar_pressure, a.valve.bandwidth) == (0.9, 2e5, 50.0)
    from pipeclamp.design import hand_from_json

    for x in (h, a):
        assert hand_from_json(x.to_json()).to_table() == x.to_table()
    reference = parse_design(replace_in_reference("J1 = 0.120", "J1 = 0.120")).hand("master")
    assert h.digest != reference.digest  # the drive's fields are part of what the hand's code depends on
