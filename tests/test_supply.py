"""The supply and the hoses (issue 22): the design file's tables and their one-line errors, the supply every
model reads, the accumulator and the hoses against their laws, the pump's limit named alike everywhere, and
clamp's pressure checked against the supply."""

import math

import numpy as np
import pytest

from pipeclamp.design import parse_design
from pipeclamp.errors import DesignError
from pipeclamp.supply import Accumulator, Lines, hand_supply
from pipeclamp.supply.limits import default_speed_limits, valve_no_load_speeds

from conftest import REFERENCE_TEXT

SUPPLY = "[hydraulics.supply]          # each hand's own pressure-compensated pump (max_flow: each hand's pump_flow)"


def with_supply(table: str, text: str = REFERENCE_TEXT) -> str:
    """The reference with its [hydraulics.supply] table's fields replaced by ``table`` (TOML lines)."""
    head, rest = text.split(SUPPLY + "\n", 1)
    rest = rest.split("\n", 2)[2]  # its two fields
    return head + "[hydraulics.supply]\n" + table + "\n" + rest


def test_reference_supply_is_each_hands_own_pump(design):
    for h in design:
        sup = hand_supply(h, list(design))
        assert sup.kind == "pump" and sup.flow_source == "pump_flow" and sup.max_flow == h.pump_flow
        assert sup.pressure == 16e6 and sup.relief_pressure == pytest.approx(1.1 * 16e6) and sup.shared_with == ()
        assert sup.time_constant == 0.05 and sup.line_volume == 5e-4


def test_an_old_design_file_gets_the_flow_table1_implies():
    text = REFERENCE_TEXT
    for line in [x for x in text.splitlines() if x.startswith("pump_flow = ")]:
        text = text.replace(line + "\n", "")
    h = parse_design(text).hand("positioning")
    sup = hand_supply(h)
    assert sup.flow_source == "table1" and sup.max_flow == pytest.approx(0.08 * math.pi / 4 * 0.063**2)


def test_ideal_and_named_supplies():
    d = parse_design(with_supply("ideal = true").replace("pump_flow = 1.021e-4", "").replace(
        "pump_flow = 2.494e-4", "").replace("pump_flow = 1.310e-4", ""))
    assert all(hand_supply(h).ideal for h in d)
    text = REFERENCE_TEXT.replace("pump_flow = 2.494e-4", 'supply = "shared"').replace(
        "pump_flow = 1.310e-4", 'supply = "shared"')
    text = text.replace("[friction]", "[hydraulics.supplies.shared]\nmax_flow = 3.0e-4\n"
                        "accumulator = { volume = 1.0e-3, precharge_pressure = 1.0e7 }\n\n[friction]", 1)
    d = parse_design(text)
    sup = hand_supply(d.hand("positioning"), list(d))
    assert sup.name == "shared" and sup.max_flow == 3e-4 and sup.shared_with == ("adjusting",)
    assert sup.accumulator == Accumulator(1e-3, 1e7, 1.4)
    assert parse_design(d.to_toml()).hydraulics == d.hydraulics  # the file round-trips


@pytest.mark.parametrize("table, message", [
    ("max_flow = 0.0", r"hydraulics\.supply\.max_flow: must be > 0 m\^3/s"),
    ("time_constant = -1", r"hydraulics\.supply\.time_constant: must be > 0 s"),
    ("ideal = 1", r"hydraulics\.supply\.ideal: expected true or false"),
    ("ideal = true\nmax_flow = 1e-4", r"hydraulics\.supply: an ideal source has no max_flow"),
    ("compensator_pressure = 2e7", r"hydraulics\.supply\.compensator_pressure: must be < the relief pressure"),
    ("accumulator = { volume = 1e-3, precharge_pressure = 2e7 }", r"accumulator\.precharge_pressure: must be below"),
    ("accumulator = { volume = 1e-3, precharge_pressure = 1e7, polytropic_exponent = 3 }",
     r"accumulator\.polytropic_exponent: must be >= 1 and <= 2"),
    ("pump = 1", r"hydraulics\.supply: unknown field 'pump'"),
])
def test_supply_fields_are_checked_in_one_line(table, message):
    with pytest.raises(DesignError, match=message):
        parse_design(with_supply(table))


@pytest.mark.parametrize("old, new, message", [
    ("length = 3.0 ", "length = -3.0 ", r"hands\.master\.lines\.length: must be > 0 m"),
    ("bulk_modulus_effective = 5.0e8 # Pa, hose and oil at 10-20 MPa\n[hands.master.claw]",
     "bulk_modulus_effective = 5.0e8\nwall_stiffness = 1e9\n[hands.master.claw]",
     r"hands\.master\.lines: give bulk_modulus_effective or wall_stiffness"),
    ("pump_flow = 1.021e-4", 'supply = "nowhere"', r"hands\.master\.supply: unknown supply 'nowhere'"),
])
def test_hose_and_hand_supply_fields_are_checked(old, new, message):
    assert REFERENCE_TEXT.count(old) == 1, old
    with pytest.raises(DesignError, match=message):
        parse_design(REFERENCE_TEXT.replace(old, new))


def test_hose_and_accumulator_laws():
    L = Lines(3.0, 0.008, wall_stiffness=1.0e9)
    assert L.volume == pytest.approx(math.pi / 4 * 0.008**2 * 3.0)
    assert L.bulk_modulus(1.5e9) == pytest.approx(1 / (1 / 1.5e9 + 1 / 1.0e9))
    # Hagen-Poiseuille against the mean velocity form dp = 32 mu L v / d^2
    q = 1e-4
    v = q / L.area
    assert L.laminar_resistance(0.04) * q == pytest.approx(32 * 0.04 * 3.0 * v / 0.008**2, rel=1e-12)
    # the accumulator: dV_oil/dp against a central difference of V_oil(p) = V0 (1 - (p0/p)^(1/n))
    a = Accumulator(1e-3, 1e7, 1.3)
    oil = lambda p: a.volume * (1 - (a.precharge_pressure / p) ** (1 / a.polytropic_exponent))
    for p in (1.2e7, 1.6e7):
        assert a.capacitance(p) == pytest.approx((oil(p * (1 + 1e-6)) - oil(p * (1 - 1e-6))) / (2e-6 * p), rel=1e-8)
    assert a.capacitance(0.9e7) == 0.0


def test_the_drives_line_flow_is_the_series_law():
    """The derivation's hose flow solves dp = R Q + k Q |Q| (both signs, and k = 0)."""
    import sympy as sp

    from pipeclamp_derive.drive import line_flow

    dp = sp.Symbol("dp", real=True)
    R, k = 2.4e8, 3.0e13
    for x in (-4e5, -10.0, 0.0, 10.0, 4e5):
        q = float(line_flow(dp, R, k).subs(dp, x))
        assert R * q + k * q * abs(q) == pytest.approx(x, rel=1e-12, abs=1e-9)
        assert float(line_flow(dp, R, 0).subs(dp, x)) == pytest.approx(x / R, rel=1e-12)


def test_hoses_lower_the_natural_frequency(design):
    """omega_h with the hoses, against the formula computed here from the design's numbers."""
    for h in design:
        s = np.linspace(*h.stroke, 5)
        beta, L = h.hydraulics.bulk_modulus, h.lines
        A_b, A_a = h.cylinder.bore_area, h.cylinder.annulus_area
        line = L.volume / L.bulk_modulus(beta)
        C_b = (h.cylinder.dead_volume_bore + A_b * (s - h.stroke[0])) / beta + line
        C_a = (h.cylinder.dead_volume_annulus + A_a * (h.stroke[1] - s)) / beta + line
        g = h.state(s).dphi1_ds
        w = np.sqrt((A_b**2 / C_b + A_a**2 / C_a) / (2 * h.J1 * g**2 + h.m_rod))
        assert np.allclose(h.natural_frequency(s), w, rtol=1e-12)
        assert np.all(w < np.sqrt((A_b**2 / (C_b - line) + A_a**2 / (C_a - line)) / (2 * h.J1 * g**2 + h.m_rod)))  # none


def test_every_model_reads_the_same_speed_limit(design):
    """The rigid optimizer's default speed limits are the pump's flow over the areas and name it; the valve's
    full opening would go faster (the reference's valves are sized with room)."""
    for h in design:
        vmax, vmin, by = default_speed_limits(h)
        assert by == "pump_flow"
        assert vmax == pytest.approx(h.pump_flow / h.cylinder.bore_area) and vmin == pytest.approx(
            -h.pump_flow / h.cylinder.annulus_area)
        ext, ret = valve_no_load_speeds(h)
        assert ext > vmax and ret > -vmin
        assert h.optimize("time").limits.speed_limited_by == "pump_flow"


def test_clamp_flags_a_pressure_beyond_the_supply(design):
    h = design.hand("master")
    cl = h.clamp("5in")
    low = cl.holding(safety_factor=1e-3)
    high = cl.holding(safety_factor=1e3)
    assert low["within_supply"] is True and low["within_relief"] is True
    assert high["within_supply"] is False and high["within_relief"] is False
    assert high["pressure_for_safety_factor"] > hand_supply(h).relief_pressure


def _shared_design(max_flow):
    text = REFERENCE_TEXT.replace("pump_flow = 2.494e-4", 'supply = "shared"').replace(
        "pump_flow = 1.310e-4", 'supply = "shared"')
    return parse_design(text.replace("[friction]", f"[hydraulics.supplies.shared]\nmax_flow = {max_flow}\n\n[friction]", 1))


@pytest.mark.slow
def test_a_shared_supply_sees_the_overlap():
    """Two hands on one pump: in sequence they draw its flow one after the other; overlapping, the flows add up
    beyond the pump's, and the result says so (the flows computed here from the moves and the areas)."""
    from pipeclamp.optimize.sequence import sequence

    d = _shared_design(2.494e-4)
    apart = sequence(d, overlap=0.0)
    (entry,) = apart.supplies
    assert entry["within"] and entry["hands"] == ["adjusting", "positioning"] and apart.message == "solved"
    both = sequence(d, overlap=0.2)
    (entry,) = both.supplies
    a, p = both.moves[0], both.moves[1]
    t = entry["peak_time_s"]
    q = (d.hand("adjusting").cylinder.bore_area * np.interp(t - both.starts[0], a.t, a.sdot)
         + d.hand("positioning").cylinder.bore_area * np.interp(t - both.starts[1], p.t, p.sdot))
    assert entry["peak_demand_m3_per_s"] == pytest.approx(q, rel=1e-9)
    assert not entry["within"] and q > 2.494e-4 and "pressure falls" in both.message


def test_a_dead_headed_pump_holds_its_compensator_pressure(design):
    """The valve held open against the stroke's end: the pump's lag overshoots, then the compensator
    de-strokes to its bleed's flow and the supply settles in its droop band below the compensator's
    setting (p_s (1 - 0.01 b / (1 + b)), b the bleed's fraction), not at relief."""
    from pipeclamp.drive.run import simulate_valve

    h = design.hand("master")
    p_s = hand_supply(h).pressure
    r = simulate_valve(h, 0.5, duration=0.4, s0=h.stroke[1], dt=1e-2)
    p = r.state("p_supply")
    assert p.max() > 1.02 * p_s  # the lag's overshoot (the bleed is what brings it back)
    assert 0.99 * p_s < p[-1] < p_s
    assert abs(r.state("sdot")[-1]) < 1e-3 * h.table1.extend_speed  # the rod stands at its end stop


def test_a_run_starts_with_the_pump_supply_at_rest(design):
    """At rest the pump delivers its compensator's bleed and the valve's leakage: its demand
    Q (p_s - p) / (droop p_s) equals the bleed b Q (p - (1 - droop) p_s - band / 2) / (droop p_s) (past the
    bleed's onset band) plus the valve's P-port flow, a linear equation in p solved here; with the valve
    centred the supply then stays there (a pump that starts delivering nothing loses tens of kPa first)."""
    from pipeclamp_derive.drive import COMPENSATOR_BLEED, COMPENSATOR_DROOP, VALVE_ONSET

    from pipeclamp.drive import Plant
    from pipeclamp.drive.run import simulate_valve

    b, droop = COMPENSATOR_BLEED, COMPENSATOR_DROOP
    for h in design:
        plant = Plant(h)
        v = plant.values
        x0 = plant.initial_state(0.5 * sum(h.stroke), 5.0)
        leak = plant.rhs(x0, 0.0, 5.0)["q_supply"]
        p_s, g = v["p_s"], v["Q_pump"] / (droop * v["p_s"])
        # g (p_s - p) = b g (p - (1 - droop) p_s - band / 2) + leak
        p = (g * p_s + b * g * ((1 - droop) * p_s + VALVE_ONSET * v["p_relief"] / 2) - leak) / (g * (1 + b))
        assert x0[4] == pytest.approx(p, rel=1e-12) and x0[7] == pytest.approx(g * (p_s - p), rel=1e-9)
    h = design.hand("master")
    r = simulate_valve(h, 0.0, duration=0.05, moment=5.0, dt=1e-3)
    p = r.state("p_supply")
    assert np.max(np.abs(p - p[0])) < 1e-9 * hand_supply(h).pressure
