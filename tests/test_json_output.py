"""Every command's ``--json`` against the JSON Schema the package ships for it
(``pipeclamp/schemas/<command>.schema.json``), the naming convention (a number's key ends in its
unit), the deprecated aliases, one transmission angle, and the ``wrote FILE`` lines."""

import json
import math
from importlib import resources

import pytest

from pipeclamp.cli import main
from pipeclamp.cli import output as O

jsonschema = pytest.importorskip("jsonschema")

SCHEMAS = resources.files("pipeclamp") / "schemas"
#: Commands that print JSON (codegen, derive and design fix write files and name them).
COMMANDS = ("hands", "eval", "simulate", "optimize", "clamp", "sea-state", "sweep", "pareto", "synthesize", "equations",
            "fmu", "linearize", "capture", "sensitivity", "tolerance")


def schema(command):
    return json.loads((SCHEMAS / f"{command}.schema.json").read_text())


def validator(command):
    s = schema(command)
    cls = jsonschema.validators.validator_for(s)
    return cls(s, format_checker=cls.FORMAT_CHECKER)


def run_json(capsys, *argv):
    code = main([*map(str, argv), "--json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out), cap.err


def check(command, out):
    errors = sorted(validator(command).iter_errors(out), key=lambda e: list(e.absolute_path))
    assert not errors, "\n".join(f"{list(e.absolute_path)}: {e.message}" for e in errors[:10])


# ---- the schemas ---------------------------------------------------------------------------------

@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_ships_a_valid_draft_2020_12_schema(command):
    s = schema(command)
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(s)


def _objects(s, path=""):
    """Every object schema with named properties in ``s``, with where it is."""
    if isinstance(s, dict):
        if "properties" in s:
            yield path, s
        for k, v in s.items():
            yield from _objects(v, f"{path}/{k}")
    elif isinstance(s, list):
        for i, v in enumerate(s):
            yield from _objects(v, f"{path}/{i}")


@pytest.mark.parametrize("command", COMMANDS)
def test_schemas_are_strict_and_describe_every_field(command):
    for where, obj in _objects(schema(command)):
        assert obj.get("additionalProperties") is False or where.endswith("front/items"), where
        for name, prop in obj["properties"].items():
            assert prop.get("description") or "enum" in prop or "const" in prop, f"{where}/{name}"
            if prop.get("deprecated"):
                assert "deprecated alias" in prop["description"] or "deprecated" in prop["description"]


def test_every_deprecated_name_is_in_a_schema_as_deprecated():
    for command, names in O.DEPRECATED.items():
        text = json.dumps(schema(command))
        for old, new in names.items():
            assert f"`{new.split('.')[-1]}`" in text, (command, old, new)


# ---- every command's output ------------------------------------------------------------------------

CASES = [
    ("hands", ["hands"]),
    ("eval", ["eval", "master", "--s", 0.22, "--sdot", 0.013]),
    ("eval", ["eval", "adjusting", "--s", 0.08, "--sdot", 0.063, "--sddot", 0.5, "--moment", 2, "--model", "multibody"]),
    ("clamp", ["clamp", "master", "--pipe", "5in"]),
    ("clamp", ["clamp", "positioning", "--pipe", 0.1, "--force", 20000, "--friction"]),
    ("clamp", ["clamp", "master", "--pipe", "4-1/2in", "--seated", "--friction"]),
    ("sea-state", ["sea-state", "--pipe", "5in"]),
    ("sea-state", ["sea-state", "--hand", "master"]),
    ("simulate", ["simulate", "master"]),
    ("simulate", ["simulate", "--all"]),
    ("simulate", ["simulate", "master", "--model", "multibody", "--pipe", "5in"]),
    ("simulate", ["simulate", "master", "--pipe", "5in", "--end-arm-speed", 1]),
    ("simulate", ["simulate", "adjusting", "--drive", "force", "--force", 600, "--duration", 0.3, "--pipe", "5in"]),
    ("simulate", ["simulate", "positioning", "--drive", "force", "--force", 25, "--duration", 0.5]),
    ("simulate", ["simulate", "master", "--drive", "valve", "--valve", 1, "--duration", 0.5, "--pipe", "5in"]),
    ("simulate", ["simulate", "positioning", "--drive", "valve", "--track", "table1-smooth"]),
    ("optimize", ["optimize", "master", "--force-max", 20, "--force-min", -20]),
    ("optimize", ["optimize", "master", "--pipe", "5in", "--end-arm-speed", 0.05]),
    ("optimize", ["optimize", "master", "--objective", "jerk", "--duration", 4, "--intervals", 20]),
    ("optimize", ["optimize", "--sequence"]),
    ("equations", ["equations"]),
    ("linearize", ["linearize", "positioning", "--s", 0.22, "--sdot", 0.04]),
    ("capture", ["capture", "--sequence", "master@0", "--drive", "force", "--duration", 0.04, "--dt", 0.005]),
]


@pytest.mark.parametrize("command,argv", CASES, ids=[" ".join(map(str, a)) for _, a in CASES])
def test_json_matches_its_schema(capsys, command, argv):
    out, _ = run_json(capsys, *argv)
    check(command, out)
    assert_units_in_keys(out)


@pytest.mark.parametrize("command,argv,status", [
    ("optimize", ["optimize", "adjusting", "--force-max", 20, "--force-min", -20, "--moment", 1], 3),
    ("simulate", ["simulate", "adjusting", "--pipe", "5in", "--end-arm-speed", 0.001], 3),
    ("simulate", ["simulate", "master", "--drive", "valve", "--valve", -0.5, "--model", "multibody", "--duration", 0.2], 0),
], ids=["optimize infeasible", "simulate too fast", "simulate valve multibody"])
def test_json_of_other_outcomes_matches_its_schema(capsys, command, argv, status):
    """What a command prints with --json where the design cannot do what was asked (status 3: the
    JSON on standard output, the one line on standard error), and rarer combinations."""
    code = main([*map(str, argv), "--json"])
    cap = capsys.readouterr()
    assert code == status, cap.err
    assert cap.err.count("\n") == (status != 0)
    check(command, json.loads(cap.out))


@pytest.mark.slow
def test_json_of_the_hydraulic_optimum_matches_its_schema(capsys):
    out, _ = run_json(capsys, "optimize", "master", "--model", "hydraulic", "--pressure-max", 1.6e7)
    check("optimize", out)
    assert out["drive"]["pressure_max_Pa"] == 1.6e7 and out["drive"]["pressure_max"] == 1.6e7


def test_a_renamed_key_is_caught_by_the_schema(capsys):
    out, _ = run_json(capsys, "clamp", "master", "--pipe", "5in")
    out["clamp_force_kN"] = out.pop("clamp_force_N") / 1e3
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(out, schema("clamp"))


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "r.parquet"
    assert main(["sweep", "--hand", "master", "--vary", "l1=0.10:0.14:3", "--vary", "l2=0.18:0.22:2", "--metric", "swing",
                 "--metric", "clamp_force", "--pipes", "5in", "--out", str(path), "--quiet"]) == 0
    return path


def test_sweep_pareto_synthesize_json_match_their_schemas(capsys, results):
    out, _ = run_json(capsys, "sweep", "--hand", "master", "--vary", "l1=0.10:0.14:3", "--metric", "swing", "--metric",
                      "min_transmission_angle", "--metric", "reach", "--metric", "natural_frequency", "--pipes", "5in",
                      "--constraint", "swing >= 18")
    check("sweep", out)
    out, _ = run_json(capsys, "pareto", results, "--maximize", "clamp_force", "--maximize", "swing")
    check("pareto", out)
    assert out["front"] and all("clamp_force_N" in r and "swing_deg" in r for r in out["front"])
    out, _ = run_json(capsys, "synthesize", "master", "--objective", "swing", "--vary", "l1=0.10:0.14:3", "--vary",
                      "l2=0.18:0.22:3", "--starts", 1)
    check("synthesize", out)
    assert out["unit"] == "deg" and out["column"] == "swing_deg"


def test_sensitivity_and_tolerance_json_match_their_schemas(capsys):
    """Their numbers carry the unit in a key of their own (as sweep's metrics: the fields' units differ)."""
    pytest.importorskip("SALib")
    vary = ["--vary", "l1=0.11:0.13", "--vary", "l3=0.05:0.07"]
    for method in ("sobol", "morris"):
        out, _ = run_json(capsys, "sensitivity", "master", *vary, "--metric", "swing", "--method", method, "--count", 8)
        check("sensitivity", out)
    out, _ = run_json(capsys, "sensitivity", "master", "--local", *vary, "--metric", "swing")
    check("sensitivity", out)
    (m,) = out["metrics"]  # each number with its unit beside it: the swing in deg, d swing / d l1 in deg/m
    assert m["unit"] == "deg" and [(d["field"], d["unit"]) for d in m["derivatives"]] == [("l1", "deg/m"), ("l3", "deg/m")]
    out, _ = run_json(capsys, "tolerance", "master", "--tolerance", "l1=0.0002", "--metric", "swing", "--constraint",
                      "swing > 19.2", "--count", 50)
    check("tolerance", out)
    out, _ = run_json(capsys, "tolerance", "master", "--tolerance", "l1=0.0002", "--metric", "swing", "--count", 5)
    check("tolerance", out)
    assert out["failure"] is None


@pytest.mark.slow
def test_fmu_json_matches_its_schema(capsys, tmp_path):
    path = tmp_path / "m.fmu"
    out, err = run_json(capsys, "fmu", "master", "--out", path, "--kind", "cs")
    check("fmu", out)
    assert out["path"] == str(path) and out["size_bytes"] == path.stat().st_size
    assert err.splitlines() == [line for line in err.splitlines() if line.startswith(f"wrote {path}: FMI 2.0")]


#: Numbers whose keys carry no unit: the model's variables (docs/conventions.md, their units fixed
#: there), ratios and coefficients (unit 1), counts and indices.
UNITLESS = {
    "t", "s", "sdot", "sddot", "phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper", "moment",
    "friction_power", "u", "spool", "p_bore", "p_annulus", "q_bore", "q_annulus", "s_ref", "sdot_ref", "tracking_error",
    "clamp_force", "contact_moment", "jerk", "pressure_force", "reactions", "pivot", "arm_coupler", "coupler_rod",
    "rod_guide", "mechanical_advantage", "grip_friction", "friction_reduction", "slip_margin", "required_margin",
    "min_slip_margin", "flow_ratio", "command_saturated_fraction", "gap_rate", "normal", "branch", "intervals", "rows",
    "assembled", "feasible", "candidates", "row", "row_min", "row_max", "best_sweep_row", "dps", "fmi", "min", "max",
    "objective", "value", "start", "damping_ratio", "best_sweep_value", "start_value", "quality", "mechanical_advantage_range",
}
UNITS = ("_s", "_m", "_m_per_s", "_m_per_s2", "_rad", "_rad_per_s", "_rad_per_m", "_deg", "_N", "_N_m", "_Pa", "_J",
         "_W", "_kg", "_Hz", "_dB", "_m3", "_m3_per_s", "_bytes", "_per_s", "_deg_range", "_m_range", "_at_m")


def assert_units_in_keys(out, path="", deprecated=frozenset().union(*(
        {k.split(".")[-1] for k in names} for names in O.DEPRECATED.values()))):
    """Every key holding numbers ends in its unit, but the model's variables and numbers of unit 1
    (:data:`UNITLESS`) and the deprecated aliases."""
    if isinstance(out, dict):
        for k, v in out.items():
            name = k.split("[")[0]
            numeric = isinstance(v, (int, float)) and not isinstance(v, bool) or (
                isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v))
            if numeric and name not in UNITLESS and name not in deprecated and path not in (
                    ".violation", ".metrics", ".design", ".front[]", ".hands[].claw"):  # names of their own
                assert name.endswith(UNITS), f"{path}.{k}: a number without its unit"
            assert_units_in_keys(v, f"{path}.{k}")
    elif isinstance(out, list):
        for v in out[:3]:
            assert_units_in_keys(v, f"{path}[]")


# ---- names: the same quantity has the same name, the old names are aliases -----------------------------

def test_clamp_and_sea_state_name_the_grip_alike(capsys):
    cl, _ = run_json(capsys, "clamp", "master", "--pipe", "5in")
    sea, _ = run_json(capsys, "sea-state", "--pipe", "5in", "--static-tilt-deg", 0)
    row = sea["pipes"][0]
    for k in ("pipe_od_m", "clamp_force_N", "grip_capacity_N", "pipe_weight_N"):
        assert row[k] == pytest.approx(cl[k], rel=1e-12), k
    assert row["static"]["slip_margin"] == pytest.approx(cl["slip_margin"], rel=1e-12)
    assert cl["required_margin"] == sea["required_margin"] == 2.0
    assert sea["pressure_Pa"] == cl["pressure_Pa"] == 1.6e7


@pytest.mark.parametrize("argv,renames", [
    (["clamp", "master", "--pipe", "5in"], O.CLAMP),
    (["sea-state", "--pipe", "5in"], O.SEA_STATE),
])
def test_old_names_stay_as_aliases_of_the_same_value(capsys, argv, renames):
    out, _ = run_json(capsys, *argv)
    for old, new in renames.items():
        assert out[old] == out[new], old
    keys = list(out)
    assert max(keys.index(n) for n in renames.values()) < min(keys.index(o) for o in renames)  # the aliases last


def test_optimize_limits_are_plain_numbers(capsys):
    out, _ = run_json(capsys, "optimize", "master", "--force-max", 20, "--force-min", -20)
    lim = out["limits"]
    assert lim["force_max_N"] == 20.0 and lim["force_min_N"] == -20.0 and lim["accel_max_m_per_s2"] is None
    assert lim["force_max"] == {"value": 20.0, "unit": "N"}  # the deprecated form
    assert out["duration_s"] == out["duration"] == out["objective"] and out["objective_unit"] == "s"
    assert out["phases"][-1]["end_s"] == pytest.approx(out["duration_s"])


def test_the_transmission_angle_is_the_acute_one_everywhere(capsys):
    """``hands`` and ``clamp`` give the transmission angle as ``sweep`` does: the acute angle between
    coupler and arm (the reference positioning hand's interior angle runs 90 to 119 deg)."""
    hands, _ = run_json(capsys, "hands")
    pos = {h["hand"]: h for h in hands["hands"]}["positioning"]
    lo, hi = pos["transmission_angle_deg_range"]
    assert 0 < lo < hi <= 90 and all(0 <= x <= 90 for x in pos["quality"]["transmission_angle_deg"])
    sweep, _ = run_json(capsys, "sweep", "--hand", "positioning", "--vary", "l1=0.1:0.1:1", "--metric",
                        "min_transmission_angle")
    assert lo == pytest.approx(sweep["metrics"]["min_transmission_angle_deg"]["min"], abs=0.01)
    cl, _ = run_json(capsys, "clamp", "positioning", "--pipe", "5in")
    assert 0 < cl["transmission_angle_deg"] <= 90 and cl["transmission_angle"] == cl["transmission_angle_deg"]
    i = min(range(len(pos["quality"]["s"])), key=lambda k: abs(pos["quality"]["s"][k] - cl["s_contact_m"]))
    assert cl["transmission_angle_deg"] == pytest.approx(pos["quality"]["transmission_angle_deg"][i], abs=2.0)


# ---- text: kN and MPa, 'wrote FILE' ------------------------------------------------------------------

def test_text_gives_forces_in_kN_and_pressures_in_MPa(capsys):
    from pipeclamp.contact.vessel import slip_margins
    from pipeclamp.design import load_design

    hand = load_design().hand("master")
    assert main(["clamp", "master", "--pipe", "5in"]) == 0
    out = capsys.readouterr().out
    kN = hand.clamp("5in").clamp_force / 1e3
    assert f"clamping force {kN:.4g} kN" in out and "16 MPa on the bore" in out and " N " not in out.replace("N*m", "")
    assert main(["sea-state", "--pipe", "5in"]) == 0
    out = capsys.readouterr().out
    (res,) = slip_margins(hand, ["5in"])
    assert "7.968 kN" in out and f"{res.required_pressure / 1e6:.4g} MPa" in out


def test_every_file_written_is_named_on_one_line(capsys, tmp_path):
    csv = tmp_path / "m.csv"
    assert main(["simulate", "master", "--csv", str(csv)]) == 0
    assert capsys.readouterr().out.splitlines()[0] == f"wrote {csv}"
    assert main(["simulate", "master", "--csv", str(csv), "--json"]) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)  # standard output: the JSON alone
    assert cap.err == f"wrote {csv}\n"
    assert main(["simulate", "master", "--csv", str(csv), "--quiet"]) == 0
    assert "wrote" not in capsys.readouterr().out


@pytest.mark.slow
def test_figures_written_are_named_too(capsys, tmp_path):
    chart = tmp_path / "clamp.png"
    assert main(["clamp", "--chart", str(chart)]) == 0
    assert capsys.readouterr().out.splitlines() == [f"wrote {chart}"] and chart.stat().st_size > 0
    assert main(["clamp", "--chart", str(chart), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    plot = tmp_path / "h.png"
    assert main(["hands", "--plot", str(plot), "--json"]) == 0
    cap = capsys.readouterr()
    check("hands", json.loads(cap.out))
    assert cap.err == f"wrote {plot}\n"


def test_bad_input_is_one_line_with_status_2(capsys, tmp_path):
    assert main(["eval", "master", "--s", "5", "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.count("\n") == 1 and "Traceback" not in cap.err
    assert main(["fmu", "master", "--out", str(tmp_path / "m.txt"), "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.count("\n") == 1 and not (tmp_path / "m.txt").exists()
