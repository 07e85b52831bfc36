"""A supply that two hands share (issue 22): one supply state in the capture, the pressure drop when both
move at once, its volume balance, and hands on supplies of their own exactly as before."""

import json

import numpy as np
import pytest

from pipeclamp.capture.run import capture
from pipeclamp.design import parse_design
from pipeclamp.drive import Plant
from pipeclamp.functions import drive_functions
from pipeclamp.supply.shared import shared_supplies

from conftest import REFERENCE_TEXT

#: The shared supply of the test variant: a pump between either hand's flow and the two together
#: (adjusting 1.24e-4, positioning 2.49e-4 m^3/s at Table 1's extend speeds), with a small accumulator.
DECK = ("[hydraulics.supplies.deck]\nmax_flow = 3.0e-4\ntime_constant = 0.05\nline_volume = 5.0e-4\n"
        "accumulator = { volume = 5.0e-4, precharge_pressure = 9.0e6 }\n")


def reference_variant(supplies: str, adjusting: str, positioning: str) -> str:
    """The reference design with the adjusting and positioning hands on the named supplies ``supplies``
    (TOML tables) instead of their own pumps: ``supply = "NAME"`` each."""
    text = REFERENCE_TEXT.replace("pump_flow = 1.310e-4", f'supply = "{adjusting}"')
    text = text.replace("pump_flow = 2.494e-4", f'supply = "{positioning}"')
    assert text.count("\nsupply = \"") == 2
    return text.replace("[friction]", supplies + "\n[friction]", 1)


SHARED = parse_design(reference_variant(DECK, "deck", "deck"), "shared supply")
HANDS = ["adjusting", "positioning"]
RUN = dict(hands=HANDS, duration=0.35, dt=5e-3)


def test_the_supply_function_is_each_drives_own_supply():
    # the shared supply's generated function with one hand's valve flow is that hand's own supply, at
    # states all over: pressures below and above the compensator's band, the accumulator's precharge, relief
    rng = np.random.default_rng(7)
    for h in SHARED:
        plant = Plant(h)
        fns = drive_functions(h.loop)
        own = dict(zip((k for _, k in fns.supply_params), plant.params[[plant.keys.index(k)
                                                                          for k in fns.supply_params]]))
        par = np.array([own[k] for _, k in fns.supply_params])
        for _ in range(40):
            x = plant.initial_state(0.5 * sum(h.stroke))
            x[4] = rng.uniform(0.3, 1.12) * plant.values["p_s"]
            x[7] = rng.uniform(0, 1) * plant.values["Q_pump"]
            x[5], x[6], x[8], x[9] = rng.uniform(0, 1.6e7, 4)
            x[2] = rng.uniform(-1, 1)
            r = plant.rhs(x, 0.0)
            s = fns.supply(p_supply=x[4], q_pump=x[7], q_valves=r["q_supply"], params=par)
            assert float(s["d_p_supply"]) == pytest.approx(r["xdot"][4], rel=1e-12, abs=1e-9 * plant.values["p_s"])
            assert float(s["d_q_pump"]) == pytest.approx(r["xdot"][7], rel=1e-12, abs=1e-15)


def test_the_stored_volume_is_the_integral_of_the_capacitance():
    # the node's stored oil (closed form) against its capacitance integrated by the midpoint rule on a
    # grid with the accumulator's precharge (where the capacitance jumps) on it
    sup = shared_supplies(list(SHARED))[0]
    p = np.concatenate([np.linspace(1e6, 9e6, 100001), np.linspace(9e6, 1.7e7, 100001)[1:]])

    def node(x, key):
        out = sup.function(p_supply=x.reshape(1, -1), q_pump=0, q_valves=0, params=sup.params)
        return np.asarray(out[key]).ravel()

    v = node(p, "stored_volume")
    integral = np.concatenate([[0], np.cumsum(node(0.5 * (p[1:] + p[:-1]), "C_supply") * np.diff(p))])
    assert np.max(np.abs(v - v[0] - integral)) <= 1e-8 * v[-1]
    assert set(sup.hands) == {"adjusting", "positioning"}


def test_the_shared_supply_starts_at_rest_as_a_hands_own_supply_of_its_pump():
    # the shared state's rest (the supply function) against the rest of a hand's own drive on that pump
    # (the drive's right-hand side): the pump delivering the bleed, the pressure below the setting
    (sup,) = shared_supplies(list(SHARED))
    x = sup.initial_state()
    r = sup.terms(x, 0.0)
    assert abs(float(r["d_p_supply"])) < 1e-9 * sup.pressure and abs(float(r["d_q_pump"])) < 1e-12 * sup.max_flow
    assert float(r["q_bleed"]) == pytest.approx(x[1], rel=1e-12) and x[0] < sup.pressure
    own = Plant(SHARED.hand("adjusting")).initial_state()
    assert (own[4], own[7]) == pytest.approx(tuple(x), rel=1e-12)


def test_an_ideal_supply_of_two_hands_is_one_entry():
    # an ideal named supply has no state to share: each hand's valve sees p_s, and the capture reports it once
    from pipeclamp.cli.capture import supply_line

    d = parse_design(reference_variant("[hydraulics.supplies.deck]\nideal = true\n", "deck", "deck"), "ideal deck")
    assert shared_supplies(list(d)) == []
    r = capture(d, sequence="adjusting@0,positioning@0", hands=HANDS, duration=0.01, dt=5e-3)
    (entry,) = r.supplies
    assert entry["name"] == "deck" and entry["hands"] == HANDS and entry["kind"] == "ideal" and not entry["shared"]
    assert supply_line(entry) == "supply 'deck' of adjusting, positioning: an ideal source at 16 MPa"


def test_the_supply_line_gives_every_volume_in_litres():
    from pipeclamp.cli.capture import supply_line

    vb = {"pump_delivery_m3": 1.5e-4, "node_discharge_m3": 2.5e-5, "valve_inflow_m3": 1.6e-4, "bleed_m3": 1.5e-5,
          "relief_m3": 0.0, "residual_m3": 8e-15}
    s = {"name": "deck", "hands": HANDS, "shared": True, "kind": "pump", "lowest_pressure_Pa": 1.4e7,
         "lowest_pressure_time_s": 0.1, "pressure_setting_Pa": 1.6e7, "overlaps": [], "volume_balance": vb}
    line = supply_line(s)
    assert line.endswith("volume: pump 0.15 L + discharge 0.025 L = valves 0.16 L + bleed 0.015 L + relief 0 L, "
                         "residual 8e-12 L") and "m^3" not in line


@pytest.fixture(scope="module")
def runs():
    return {seq: capture(SHARED, sequence=seq, **RUN)
            for seq in ("adjusting@0,positioning@0", "adjusting@0,positioning@1", "positioning@0,adjusting@1")}


@pytest.mark.slow
def test_two_hands_moving_at_once_drop_the_shared_supply_below_either_alone(runs):
    both, adjusting, positioning = (r.supplies[0] for r in runs.values())
    for s in (both, adjusting, positioning):
        assert s["shared"] and s["name"] == "deck" and s["hands"] == HANDS
    lowest = [s["lowest_pressure_Pa"] for s in (both, adjusting, positioning)]
    assert lowest[0] < min(lowest[1:]) - 1e6  # more than 1 MPa below either hand alone
    assert both["overlaps"] and both["overlaps"][0]["hands"] == HANDS and both["overlaps"][0]["start_s"] < 0.05
    assert adjusting["overlaps"] == positioning["overlaps"] == []
    # the accumulator's gas state: the pressure at the end against the oil it gave up (p V^n = const)
    vb = both["volume_balance"]
    acc = SHARED.hydraulics.named_supply("deck").accumulator
    line = 5e-4 / SHARED.hydraulics.bulk_modulus
    p0, p1 = both["pressure_Pa"][0], both["pressure_Pa"][-1]

    def oil(p):
        return acc.volume * (1 - (acc.precharge_pressure / p) ** (1 / acc.polytropic_exponent)) + line * p

    assert oil(p0) - oil(p1) == pytest.approx(vb["node_discharge_m3"], rel=1e-12)


@pytest.mark.slow
def test_the_shared_supplys_volume_balance_and_the_energy_balance_close(runs):
    for r in runs.values():
        vb = r.supplies[0]["volume_balance"]
        assert vb["valve_inflow_m3"] > 1e-5 and vb["pump_delivery_m3"] > 1e-5
        assert vb["largest_residual_m3"] <= 1e-7 * vb["valve_inflow_m3"]
        # the valves' inflow over time (that it is the hands' own P-port flows summed: the twin-hands test below)
        q = r.series["supply.deck:q_valves"]
        assert q.shape == r.t.shape and np.all(np.isfinite(q))
        e = r.energy
        assert abs(e["largest_residual_J"]) <= 1e-6 * e["cylinder_work_J"]


@pytest.mark.slow
def test_one_hand_moving_on_the_shared_supply_is_that_hand_on_the_pump_alone(runs):
    # the other formulation: the positioning hand on the same pump of its own (its generated drive's own supply
    # state); the idle adjusting hand's valve draws only its centre leakage from the shared one
    text = REFERENCE_TEXT.replace("pump_flow = 2.494e-4", 'supply = "deck"').replace("[friction]", DECK + "\n[friction]", 1)
    alone = capture(parse_design(text, "the positioning hand alone on the pump"), sequence="positioning@0,adjusting@1",
                    **RUN)
    shared = runs["positioning@0,adjusting@1"]
    p_alone = alone.series["positioning:p_supply"]
    assert np.max(p_alone) - np.min(p_alone) > 5e5  # the pump's lag drops it
    np.testing.assert_allclose(shared.series["supply.deck:p_supply"], p_alone, rtol=0, atol=1e-6 * 1.6e7)
    np.testing.assert_allclose(shared.series["positioning:p_supply"], p_alone, rtol=0, atol=1e-6 * 1.6e7)
    np.testing.assert_allclose(shared.series["positioning:s"], alone.series["positioning:s"], rtol=0, atol=1e-9)


@pytest.mark.slow
def test_hands_on_supplies_of_their_own_are_as_before():
    # named supplies of one hand each, equal to the hands' own pumps: the capture is the reference's exactly
    own = ("[hydraulics.supplies.a]\nmax_flow = 1.310e-4\ntime_constant = 0.05\nline_volume = 5.0e-4\n"
           "[hydraulics.supplies.p]\nmax_flow = 2.494e-4\ntime_constant = 0.05\nline_volume = 5.0e-4\n")
    separate = parse_design(reference_variant(own, "a", "p"), "separate supplies")
    assert shared_supplies(list(separate)) == []
    kw = dict(sequence="adjusting@0,positioning@0", hands=HANDS, duration=0.1, dt=5e-3)
    ref = capture(parse_design(REFERENCE_TEXT, "reference"), **kw)
    sep = capture(separate, **kw)
    assert ref.series.keys() == sep.series.keys()
    for k in ref.series:
        np.testing.assert_array_equal(ref.series[k], sep.series[k], err_msg=k)
    assert ref.energy == sep.energy
    for a, b in zip(ref.supplies, sep.supplies):
        assert a["name"] is None and b["name"] in ("a", "p") and not a["shared"] and not b["shared"]
        assert a["pressure_Pa"] == b["pressure_Pa"]


@pytest.mark.slow
def test_the_capture_reports_the_shared_supply_in_json_text_and_figure(tmp_path, capsys):
    from test_json_output import assert_units_in_keys, check

    from pipeclamp.cli import main
    from pipeclamp.cli.capture import supply_line

    f = tmp_path / "shared.toml"
    f.write_text(SHARED.to_toml())
    png = tmp_path / "c.png"
    argv = ["capture", "--design", str(f), "--sequence", "adjusting@0,positioning@0,master@5", "--duration", "0.04",
            "--plot", str(png), "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    check("capture", out)
    assert_units_in_keys(out)
    sup = out["supplies"]
    assert [s["shared"] for s in sup] == [True, False] and sup[0]["hands"] == HANDS and sup[1]["hands"] == ["master"]
    assert len(sup[0]["pressure_Pa"]) == len(out["t_s"]) and "volume_balance" in sup[0]
    assert f"wrote {png}" in cap.err and png.stat().st_size > 1000
    # the text's lines (what the command prints without --json)
    assert supply_line(sup[0]).startswith("supply 'deck' shared by adjusting, positioning: lowest ")
    assert " MPa at " in supply_line(sup[0]) and "residual" in supply_line(sup[0])
    assert supply_line(sup[1]).startswith("master's own supply: lowest ")


def test_two_like_hands_on_a_double_supply_are_one_hand_on_its_half():
    # the other formulation, at the equations: two copies of the positioning hand on one supply of twice the
    # pump, line and accumulator are each that hand alone on the supply's half (its drive's own supply state),
    # below the relief (a shared supply has one relief valve). A hand's flow counted twice, or one missed,
    # breaks the equal pressure rates; the valves' inflow is twice the hand's P-port flow of its own drive.
    from pipeclamp.capture import stand as capture_stand
    from pipeclamp.capture.claws import HandPlane
    from pipeclamp.capture.model import build
    from pipeclamp.capture.run import hand_height

    start, end = REFERENCE_TEXT.find("[hands.positioning]"), REFERENCE_TEXT.find("[hands.adjusting]")
    block = REFERENCE_TEXT[start:end]

    def supply(name, k):
        return (f"[hydraulics.supplies.{name}]\nmax_flow = {k * 2.494e-4!r}\ntime_constant = 0.05\n"
                f"line_volume = {k * 5.0e-4!r}\naccumulator = {{ volume = {k * 5.0e-4!r}, precharge_pressure = 9.0e6 }}\n")

    twins = REFERENCE_TEXT.replace(block, block + block.replace("[hands.positioning", "[hands.twin"))
    twins = twins.replace("pump_flow = 2.494e-4", 'supply = "deck"').replace("[friction]", supply("deck", 2) + "\n[friction]", 1)
    alone = REFERENCE_TEXT.replace("pump_flow = 2.494e-4", 'supply = "half"')
    alone = alone.replace("[friction]", supply("half", 1) + "\n[friction]", 1)
    stand = capture_stand.make_stand("5in", 28.0, 1.0)

    def model(design, names):
        planes = [HandPlane(design.hand(n), hand_height(design.hand(n), stand.length)) for n in names]
        ode, _, hands, sizes = build(stand, planes, "valve", True, True)
        return ode, hands, sizes

    ode2, hands2, sizes2 = model(parse_design(twins, "twins"), ["positioning", "twin"])
    ode1, hands1, sizes1 = model(parse_design(alone, "alone"), ["positioning"])
    assert len(sizes2["supplies"]) == 1 and sizes1["supplies"] == []
    plant = hands1[0].plant
    nx, p_s = hands1[0].nx, plant.values["p_s"]
    inflow = 6 + sizes2["n_drive"] + 3 * 2 + 2 + 1  # the shared supply's valve inflow among the integrals
    rng = np.random.default_rng(11)
    for _ in range(20):
        x = plant.initial_state(float(rng.uniform(*plant.hand.stroke)))
        x[1], x[2] = rng.uniform(-0.1, 0.1), rng.uniform(-1, 1)
        x[4], x[7] = rng.uniform(0.4, 1.05) * p_s, rng.uniform(0, 1) * plant.values["Q_pump"]
        x[5], x[6], x[8], x[9] = rng.uniform(0.1, 1.05, 4) * p_s
        z1 = np.concatenate([np.zeros(6), x, np.zeros(sizes1["n_int"])])
        z2 = np.concatenate([np.zeros(6), x, x, [x[4], 2 * x[7]], np.zeros(sizes2["n_int"])])
        d1 = np.asarray(ode1(z1, 0.01, [0.0])).ravel()
        d2 = np.asarray(ode2(z2, 0.01, [0.0, 0.0])).ravel()
        own, sup = d1[6:6 + nx], d2[6 + 2 * nx:6 + 2 * nx + 2]
        assert sup[0] == pytest.approx(own[4], rel=1e-9, abs=1e-9 * p_s)  # the supply's pressure rate
        assert sup[1] == pytest.approx(2 * own[7], rel=1e-9, abs=1e-15)  # its pump's flow rate, twice
        q_hand = plant.rhs(x, 0.0)["q_supply"]
        assert d2[inflow] == pytest.approx(2 * q_hand, rel=1e-12, abs=1e-18)
        # each hand's own rates as alone (the spool's rate aside: the position controller's gains are
        # designed on each hand's plant with the whole supply it names)
        keep = [k for k in range(nx) if k not in (3, 4, 7)]
        for h in (0, 1):
            np.testing.assert_allclose(d2[6 + h * nx:6 + (h + 1) * nx][keep], own[keep], rtol=1e-12, atol=1e-12)
