"""FMU export (issue 12): FMPy validates every kind and version; FMPy's simulations (Model Exchange
with CVode, Co-Simulation with the FMU's own integrator) agree with ``pipeclamp simulate`` from the
same start and inputs; the binary rebuilt from the FMU's sources by FMPy's build gives the same
numbers; directional derivatives against finite differences; the FMU's C and symbols; bad input."""

import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import zipfile
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from conftest import ROOT  # noqa: E402

CC = os.environ.get("CC", "cc")
pytestmark = pytest.mark.skipif(shutil.which(CC) is None, reason="no C compiler")
HEADERS = os.path.join(os.path.dirname(fmpy.__file__), "c-code")


def cli(*args):
    """``pipeclamp ARGS`` in this process: (exit status, stdout, stderr)."""
    from pipeclamp.cli import main

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    """fmu(hand, fmi, kind, drive, *options) -> path: each FMU built once per module, by the command line."""
    folder = tmp_path_factory.mktemp("fmus")
    made = {}

    def get(hand="master", fmi=2, kind="both", drive="valve", *options):
        key = (hand, fmi, kind, drive, options)
        if key not in made:
            path = folder / f"{hand}_{drive}_{fmi}_{kind}_{len(made)}.fmu"
            code, out, err = cli("fmu", hand, "--out", path, "--fmi", fmi, "--kind", kind, "--drive", drive, *options)
            assert code == 0 and err == "", err
            assert str(path) in out and out.count("\n") == 1
            made[key] = path
        return made[key]

    return get


def simulate_json(*args):
    code, out, err = cli("simulate", *args, "--json")
    assert code == 0, err
    return json.loads(out)


def rel_error(got, ref):
    """Largest difference relative to the signal's largest magnitude."""
    got, ref = np.asarray(got, dtype=float), np.asarray(ref, dtype=float)
    assert got.shape == ref.shape
    return float(np.max(np.abs(got - ref)) / max(np.max(np.abs(ref)), 1e-300))


# ---- validation ---------------------------------------------------------------------------------
CASES = [("master", 2, "both", "valve"), ("master", 3, "both", "valve"), ("master", 2, "me", "valve"),
         ("master", 2, "cs", "valve"), ("master", 3, "me", "valve"), ("master", 3, "cs", "valve"),
         ("positioning", 2, "both", "force"), ("positioning", 3, "both", "force")]


@pytest.mark.parametrize("case", [CASES[0], *(pytest.param(c, marks=pytest.mark.slow) for c in CASES[1:])],
                         ids=lambda c: "-".join(map(str, c)))
def test_fmpy_validation_finds_no_problem(fmu, case):
    path = fmu(*case)
    assert validate_fmu(str(path)) == []
    hand, fmi, kind, drive = case
    md = read_model_description(str(path))
    assert md.fmiVersion == f"{fmi}.0"
    assert (md.modelExchange is not None) == (kind in ("me", "both"))
    assert (md.coSimulation is not None) == (kind in ("cs", "both"))
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    platform = "linux64" if fmi == 2 else "x86_64-linux"
    if sys.platform == "linux" and os.uname().machine == "x86_64":
        assert f"binaries/{platform}/pipeclamp_{hand}_{drive}.so" in names
    assert {"modelDescription.xml", "documentation/index.html", "sources/fmu_core.c", f"sources/fmu_fmi{fmi}.c",
            "sources/fmu_model.c", "sources/fmu_kernels.c"} <= names
    assert ("sources/buildDescription.xml" in names) == (fmi == 3)
    assert ("sources/pipeclamp_drive.c" in names) == (drive == "valve")
    assert not any(n.endswith("fmi2Functions.h") or n.endswith("fmi3Functions.h") for n in names)  # the importer's


@pytest.mark.slow
def test_variables_units_and_start_values(fmu):
    from pipeclamp import load_design
    from pipeclamp.drive import Plant
    from pipeclamp.drive.plant import STATE

    md = read_model_description(str(fmu("master", 3)))
    v = {x.name: x for x in md.modelVariables}
    units = {u.name: u for u in md.unitDefinitions}
    assert {"u", "moment"} == {x.name for x in md.modelVariables if x.causality == "input"}
    outputs = {x.name for x in md.modelVariables if x.causality == "output"}
    assert outputs == {"s", "sdot", "phi1", "dphi1", "phi2", "dphi2", "force", "p_supply", "p_bore", "p_annulus", "spool",
                       "sddot"}
    assert [d.variable.name for d in md.derivatives] == [f"der({n})" for n in STATE]
    for x in md.modelVariables:
        assert x.description and x.unit in units, x.name
    assert v["p_bore"].unit == "Pa" and v["der(p_bore)"].unit == "Pa/s" and v["moment"].unit == "N*m"
    n = units["N"].baseUnit
    assert (n.kg, n.m, n.s) == (1, 1, -2)
    g = units["m^3/(s*Pa)"].baseUnit  # m^3 s^-1 (kg m^-1 s^-2)^-1
    assert (g.kg, g.m, g.s) == (-1, 4, 1)
    hand = load_design().hand("master")
    plant = Plant(hand)
    for name, value in plant.values.items():
        assert float(v[name].start) == value, name
    assert float(v["geometry.l1"].start) == hand.geometry["l1"] and float(v["J1"].start) == hand.J1
    assert [float(v[s].start) for s in STATE] == list(plant.initial_state())
    assert {x.name for x in md.modelVariables if x.initial == "approx"} == {"s", "p_bore", "p_annulus", "p_line_bore",
                                                                               "p_line_annulus"}
    # the supply and the hoses are the design's (the pump of the flow Table 1 implies, 3 m of hose)
    assert float(v["Q_pump"].start) == hand.pump_flow and float(v["V_line"].start) == hand.lines.volume
    assert v["cs_tolerance"].causality == "parameter"
    me_only = {x.name for x in read_model_description(str(fmu("master", 3, "me"))).modelVariables}
    assert "cs_tolerance" not in me_only


@pytest.mark.slow
def test_the_token_is_a_digest_of_the_content(fmu, tmp_path):
    """The same hand and options give the same bytes; the GUID differs between FMUs."""
    a = fmu("master", 2)
    code, _, err = cli("fmu", "master", "--out", tmp_path / "again.fmu", "--fmi", 2)
    assert code == 0, err
    assert (tmp_path / "again.fmu").read_bytes() == a.read_bytes()
    tokens = {read_model_description(str(fmu(*c))).guid for c in CASES}
    assert len(tokens) == len(CASES)


# ---- simulation against pipeclamp simulate -----------------------------------------------------
# (the master's pump gives 13 mm/s extending, 16.3 mm/s retracting: runs of about a second move it > 10 mm)
VALVE_RUNS = [
    ("--valve", "0.5", "--duration", "1.0"),
    ("--valve", "-0.7", "--moment", "-15", "--duration", "0.8"),
    ("--valve", "0.8", "--moment", "10", "--duration", "0.9"),
]


def _valve_start(ref, args, states: bool):
    """Start values: the run's command and moment; with ``states`` its first state as well (otherwise the FMU
    starts where ``pipeclamp simulate`` does by itself)."""
    u = float(args[1])
    moment = float(args[args.index("--moment") + 1]) if "--moment" in args else 0.0
    start = {"u": u, "moment": moment}
    if states:
        start.update({k: ref[k][0] for k in ("s", "sdot", "spool", "p_bore", "p_annulus")})
    return start


@pytest.mark.parametrize("fmi", [2, pytest.param(3, marks=pytest.mark.slow)])
@pytest.mark.parametrize("args, states", [(VALVE_RUNS[0], False), (VALVE_RUNS[1], False), (VALVE_RUNS[2], True)],
                         ids=["extend", "retract-loaded", "extend-assisted-states-given"])
def test_model_exchange_and_co_simulation_agree_with_pipeclamp_simulate(fmu, fmi, args, states):
    ref = simulate_json("master", "--drive", "valve", *args)
    path = str(fmu("master", fmi))
    duration = float(args[args.index("--duration") + 1])
    out = ["s", "sdot", "spool", "p_bore", "p_annulus", "phi1", "dphi1", "force"]
    me = simulate_fmu(path, fmi_type="ModelExchange", stop_time=duration, output_interval=1e-3, relative_tolerance=1e-10,
                      start_values=_valve_start(ref, args, states), output=out)
    cs = simulate_fmu(path, fmi_type="CoSimulation", stop_time=duration, output_interval=1e-3,
                      start_values=_valve_start(ref, args, states), output=out)
    for res in (me, cs):
        assert np.allclose(res["time"], ref["t"], rtol=0, atol=1e-12)
    for k in ("s", "p_bore", "p_annulus", "sdot", "spool", "phi1", "dphi1"):
        # (the speed's peak is the supply line's decompression when the valve opens, a millisecond's jet at
        # ten times the pump's speed, where the integrators' steps differ most: 2e-6 of it, and 5e-4 for
        # co-simulation's internal integrator at its tolerance of 1e-7)
        speed = k in ("sdot", "dphi1")  # the rod's speed and the arm's, g0 times it
        assert rel_error(me[k], ref[k]) < (2e-6 if speed else 1e-6), k
        assert rel_error(cs[k], ref[k]) < (5e-4 if speed else 1e-4), k
    # the force is a small difference of the pressure forces: its error is theirs, on their scale p_s * A_bore
    start = {v.name: v.start for v in read_model_description(path).modelVariables}
    stall = float(start["p_s"]) * float(start["A_bore"])
    assert np.max(np.abs(np.asarray(me["force"]) - ref["force"])) < 1e-6 * stall
    assert np.max(np.abs(np.asarray(cs["force"]) - ref["force"])) < 1e-4 * stall
    assert abs(ref["s"][-1] - ref["s"][0]) > 0.01  # the rod moved
    if "--moment" in args:
        assert abs(ref["p_bore"][0] - ref["p_annulus"][0]) > 1e4  # and started holding its load


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.slow
def test_the_force_driven_fmu_agrees_with_the_forward_run(fmu, fmi):
    """Up to where ``simulate --drive force`` stops at the stroke end; the FMU's end stop then holds the rod."""
    ref = simulate_json("positioning", "--drive", "force", "--force", "25", "--moment", "0.5", "--duration", "2")
    t_end = ref["summary"]["end_time_s"]
    n = int(math.floor(t_end / 1e-3 + 1e-9))
    path = str(fmu("positioning", fmi, "both", "force"))
    start = {"force": 25.0, "moment": 0.5}
    out = ["s", "sdot", "sddot", "phi1", "dphi1", "phi2", "dphi2"]
    me = simulate_fmu(path, fmi_type="ModelExchange", stop_time=n * 1e-3, output_interval=1e-3, relative_tolerance=1e-11,
                      start_values=start, output=out)
    cs = simulate_fmu(path, fmi_type="CoSimulation", stop_time=n * 1e-3, output_interval=1e-3, start_values=start, output=out)
    for k in out:
        r = np.asarray(ref[k][: n + 1])
        assert rel_error(me[k], r) < 1e-6, k
        assert rel_error(cs[k], r) < 1e-4, k
    # beyond the stroke end the stop holds it: at most a small overtravel, no rebound past the start
    late = simulate_fmu(path, fmi_type="CoSimulation", stop_time=t_end + 0.1, output_interval=1e-3, start_values=start,
                        output=["s"])
    s_max = read_model_description(path)
    s_max = next(float(v.start) for v in s_max.modelVariables if v.name == "s_max")
    assert s_max - 1e-3 < late["s"][-1] < s_max + 1e-4


@pytest.mark.slow
def test_a_design_s_own_loop_type_with_hostile_text(tmp_path):
    """A loop type of a design's own (derived on first use) under a design file name and description full of
    markup: the FMU is valid, its text is the design's text, and it agrees with ``pipeclamp simulate``."""
    src = (ROOT / "tests" / "hostile" / "designs" / "markdown_html.toml").read_text().replace("@MARKER@", str(tmp_path / "marker"))
    design = tmp_path / "a&b<c>'d\".toml"
    design.write_text(src)
    path = tmp_path / "swing.fmu"
    code, out, err = cli("fmu", "swing", "--design", design, "--out", path, "--fmi", 3, "--kind", "me")
    assert code == 0, err
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert "design a&b<c>'d\".toml" in md.description
    with zipfile.ZipFile(path) as zf:
        html = zf.read("documentation/index.html").decode()
    assert "<script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert not (tmp_path / "marker").exists()
    ref = simulate_json("swing", "--design", design, "--drive", "valve", "--valve", "0.8", "--duration", "0.2")
    me = simulate_fmu(str(path), stop_time=0.2, output_interval=1e-3, relative_tolerance=1e-10, start_values={"u": 0.8},
                      output=["s", "p_bore", "p_annulus", "phi1"])
    for k in ("s", "p_bore", "p_annulus", "phi1"):
        assert rel_error(me[k], ref[k]) < 1e-6, k


# ---- rebuilt from its sources -------------------------------------------------------------------
@pytest.mark.parametrize("case", [("master", 2, "both", "valve"), ("positioning", 3, "both", "force")],
                         ids=["fmi2-valve", "fmi3-force"])
@pytest.mark.slow
def test_rebuilt_from_its_sources_by_fmpy_it_gives_the_same_results(fmu, case, tmp_path, monkeypatch):
    """FMPy's build (CMake, its own compile settings) from the FMU's sources and FMPy's headers alone."""
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    if shutil.which("cmake") is None:
        pytest.skip("no cmake")
    path = fmu(*case)
    clean = tmp_path / "clean"
    with zipfile.ZipFile(path) as zf:
        zf.extractall(clean)
    original = tmp_path / "original"
    shutil.copytree(clean, original)
    shutil.rmtree(clean / "binaries")  # nothing but the FMU's sources and FMPy's headers
    proc = subprocess.run([sys.executable, "-c", f"from fmpy.build import build_platform_binary as b; b({str(clean)!r})"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    built = sorted(p.relative_to(clean) for p in (clean / "binaries").rglob("*") if p.is_file())
    assert built == sorted(p.relative_to(original) for p in (original / "binaries").rglob("*") if p.is_file())
    start = {"u": 0.6} if case[3] == "valve" else {"force": 30.0}
    out = ["s", "sdot", "phi1"] + (["p_bore", "p_annulus", "force"] if case[3] == "valve" else [])
    for kind in ("ModelExchange", "CoSimulation"):
        a, b = (simulate_fmu(str(d), fmi_type=kind, stop_time=0.15, output_interval=1e-3, relative_tolerance=1e-9
                             if kind == "ModelExchange" else None, start_values=start, output=out) for d in (original, clean))
        for k in out:
            assert rel_error(b[k], a[k]) < 1e-12, (kind, k)


# ---- the FMI API --------------------------------------------------------------------------------
def _instance(path, folder, kind="ModelExchange", **options):
    from fmpy import extract, instantiate_fmu

    md = read_model_description(str(path))
    unzip = extract(str(path), unzipdir=str(folder / "unzipped"))
    inst = instantiate_fmu(unzip, md, fmi_type=kind, **options)
    return md, inst


def _vr(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def _enter_init(md, inst):
    if md.fmiVersion == "2.0":
        inst.setupExperiment(startTime=0.0)
        inst.enterInitializationMode()
    else:
        inst.enterInitializationMode(startTime=0.0)


def _set(md, inst, vrs, values):
    (inst.setReal if md.fmiVersion == "2.0" else inst.setFloat64)(list(vrs), list(values))


def _get(md, inst, vrs):
    return np.array((inst.getReal if md.fmiVersion == "2.0" else inst.getFloat64)(list(vrs)))


@pytest.mark.parametrize("case", [("master", 2, "both", "valve"), pytest.param(("master", 3, "both", "valve"), marks=pytest.mark.slow),
                                  pytest.param(("positioning", 2, "both", "force"), marks=pytest.mark.slow)],
                         ids=["fmi2-valve", "fmi3-valve", "fmi2-force"])
def test_directional_derivatives_against_finite_differences(fmu, case, tmp_path):
    """The generated Jacobian behind GetDirectionalDerivative (and FMI 3's adjoint) against central
    differences of the derivatives and outputs, at a state in motion; the model structure's dependencies
    hold every nonzero."""
    md, inst = _instance(fmu(*case), tmp_path)
    vr = _vr(md)
    try:
        _enter_init(md, inst)
        states = [d.variable.derivative for d in md.derivatives]
        knowns = [s.valueReference for s in states] + [v.valueReference for v in md.modelVariables if v.causality == "input"]
        unknowns = [d.variable.valueReference for d in md.derivatives] + [o.variable.valueReference for o in md.outputs]
        if case[3] == "valve":
            x = {"s": 0.215, "sdot": 0.04, "spool": 0.3, "spool_rate": 20.0, "p_supply": 16e6, "p_bore": 7e6,
                 "p_annulus": 3e6, "u": 0.45, "moment": 4.0}
        else:
            x = {"s": 0.1, "sdot": 0.05, "force": 20.0, "moment": 1.0}
        _set(md, inst, [vr[k] for k in x], x.values())
        nominal = {v.valueReference: float(v.nominal or 1.0) for v in md.modelVariables}
        base = {k: float(_get(md, inst, [k])[0]) for k in knowns}
        jac = np.column_stack([inst.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns])
        fd = np.empty_like(jac)
        for j, k in enumerate(knowns):
            h = 1e-6 * max(nominal[k], abs(base[k]), 1.0 if k not in (vr.get("s"), vr.get("sdot")) else 0.01)
            _set(md, inst, [k], [base[k] + h])
            up = _get(md, inst, unknowns)
            _set(md, inst, [k], [base[k] - h])
            down = _get(md, inst, unknowns)
            _set(md, inst, [k], [base[k]])
            fd[:, j] = (up - down) / (2 * h)
        scale = np.max(np.abs(fd), axis=1, keepdims=True) + 1e-30
        assert np.max(np.abs(jac - fd) / scale) < 1e-5
        whole = np.asarray(inst.getDirectionalDerivative(unknowns, knowns, [1.0] * len(knowns)))
        assert np.allclose(whole, jac.sum(axis=1), rtol=1e-12, atol=1e-12 * np.max(np.abs(jac)))
        if md.fmiVersion.startswith("3"):
            seed = np.linspace(0.5, 1.5, len(unknowns))
            adj = np.asarray(inst.getAdjointDerivative(unknowns, knowns, list(seed), nSensitivity=len(knowns)))
            assert np.allclose(adj, seed @ jac, rtol=1e-12, atol=1e-12 * np.max(np.abs(jac)))
        # dependencies: every nonzero of the Jacobian is declared
        index = {v.valueReference: v for v in md.modelVariables}
        for i, u in enumerate(md.derivatives + md.outputs):
            declared = {d.valueReference for d in (u.dependencies or [])}
            nonzero = {knowns[j] for j in range(len(knowns)) if jac[i, j] != 0.0}
            assert nonzero <= declared, index[unknowns[i]].name
    finally:
        inst.freeInstance()


@pytest.mark.parametrize("fmi", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_fmu_states_restore_and_serialize(fmu, fmi, tmp_path):
    md, inst = _instance(fmu("master", fmi), tmp_path, "CoSimulation")
    vr = _vr(md)
    try:
        _enter_init(md, inst)
        _set(md, inst, [vr["u"]], [0.7])
        inst.exitInitializationMode()
        t = 0.0
        for _ in range(20):
            inst.doStep(t, 1e-3)
            t += 1e-3
        get, put = (inst.getFMUstate, inst.setFMUstate) if fmi == 2 else (inst.getFMUState, inst.setFMUState)
        ser, deser = ((inst.serializeFMUstate, inst.deSerializeFMUstate) if fmi == 2
                      else (inst.serializeFMUState, inst.deserializeFMUState))
        state = get()
        blob = ser(state)
        keys = [vr[k] for k in ("s", "p_bore", "p_annulus", "phi1")]
        for _ in range(30):
            inst.doStep(t, 1e-3)
            t += 1e-3
        first = _get(md, inst, keys)
        put(state)
        t2 = 0.02
        for _ in range(30):
            inst.doStep(t2, 1e-3)
            t2 += 1e-3
        assert np.array_equal(_get(md, inst, keys), first)
        put(deser(blob))
        for _ in range(30):
            inst.doStep(0.02 + _ * 1e-3, 1e-3)
        assert np.array_equal(_get(md, inst, keys), first)
    finally:
        inst.freeInstance()


@pytest.mark.parametrize("fmi", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_given_states_are_kept_and_the_others_start_at_rest(fmu, fmi, tmp_path):
    """States set before the end of initialization are kept; s, p_bore, p_annulus not set start where
    ``pipeclamp simulate`` starts (at rest holding the moment; at the stroke end under a negative command)."""
    from pipeclamp import load_design
    from pipeclamp.drive import Plant

    plant = Plant(load_design().hand("master"))
    md, inst = _instance(fmu("master", fmi), tmp_path, "ModelExchange")
    vr = _vr(md)
    keys = [vr[k] for k in ("s", "p_bore", "p_annulus", "sdot")]
    try:
        _enter_init(md, inst)
        _set(md, inst, [vr["u"], vr["moment"]], [-0.3, 12.0])
        assert np.array_equal(_get(md, inst, keys), [*plant.initial_state(plant.hand.stroke[1], 12.0)[[0, 5, 6]], 0.0])
        _set(md, inst, [vr["s"], vr["p_bore"]], [0.21, 4.5e6])
        inst.exitInitializationMode()
        expected = plant.initial_state(0.21, 12.0)
        assert np.array_equal(_get(md, inst, keys), [0.21, 4.5e6, expected[6], 0.0])
    finally:
        inst.freeInstance()


@pytest.mark.parametrize("fmi", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_a_bad_parameter_is_refused_naming_it(fmu, fmi, tmp_path):
    messages = []

    def logger(*args):
        messages.append(args[-1].decode() if isinstance(args[-1], bytes) else str(args[-1]))

    md, inst = _instance(fmu("master", fmi), tmp_path, "CoSimulation", logger=logger)
    vr = _vr(md)
    try:
        _enter_init(md, inst)
        _set(md, inst, [vr["m_rod"]], [-1.0])
        with pytest.raises(Exception):
            inst.exitInitializationMode()
        assert any("m_rod" in m and "range" in m for m in messages), messages
        with pytest.raises(Exception):
            _set(md, inst, [vr["der(s)"]], [1.0])  # a derivative is never set
        with pytest.raises(Exception):
            _set(md, inst, [vr["u"]], [float("nan")])
    finally:
        inst.freeInstance()


# ---- the C and the binary -----------------------------------------------------------------------
def _sources(path, folder):
    with zipfile.ZipFile(path) as zf:
        zf.extractall(folder)
    return folder / "sources"


@pytest.mark.parametrize("case", [("master", 2, "both", "valve"), ("positioning", 3, "both", "force")],
                         ids=["fmi2-valve", "fmi3-force"])
@pytest.mark.slow
def test_the_sources_compile_without_a_warning(fmu, case, tmp_path):
    src = _sources(fmu(*case), tmp_path)
    for c in sorted(src.glob("*.c")):
        p = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-I", str(src), "-I", HEADERS,
                            "-c", str(c), "-o", str(tmp_path / "x.o")], capture_output=True, text=True)
        assert p.returncode == 0 and p.stderr == "", (c.name, p.stderr[:2000])


def _standard_functions(fmi):
    text = open(os.path.join(HEADERS, f"fmi{fmi}Functions.h")).read()
    return set(re.findall(rf"^#define (fmi{fmi}\w+)\s+fmi{fmi}FullName", text, re.M))


@pytest.mark.skipif(shutil.which("nm") is None or sys.platform != "linux", reason="no nm, or not Linux")
@pytest.mark.parametrize("case", [("master", 2, "both", "valve"), pytest.param(("master", 3, "both", "valve"), marks=pytest.mark.slow)],
                         ids=["fmi2", "fmi3"])
def test_the_binary_exports_every_fmi_function_and_nothing_else(fmu, case, tmp_path):
    with zipfile.ZipFile(fmu(*case)) as zf:
        lib = next(n for n in zf.namelist() if n.startswith("binaries/"))
        (tmp_path / "lib.so").write_bytes(zf.read(lib))
    nm = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / "lib.so")], capture_output=True, text=True)
    exported = {line.split()[-1] for line in nm.stdout.splitlines() if line.strip() and line.split()[-2] in "TtDdBbRr"}
    assert exported == _standard_functions(case[1])


@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm")
@pytest.mark.parametrize("fmi", [3])
@pytest.mark.slow
def test_with_the_function_prefix_the_sources_link_statically(fmu, fmi, tmp_path):
    """FMI3_FUNCTION_PREFIX gives every FMI function the model identifier's prefix, as the standard has it
    for static linking (the shared library in binaries/ has the plain names). The FMU's C names the
    functions only through the headers' macros; FMPy's own fmi2Functions.h ignores FMI2_FUNCTION_PREFIX
    (it says so), so only FMI 3 can be checked against the headers FMPy ships."""
    src = _sources(fmu("master", fmi), tmp_path)
    prefix = "pipeclamp_master_valve_"
    obj = tmp_path / "fmi.o"
    p = subprocess.run([CC, "-std=c99", "-O2", f"-DFMI{fmi}_FUNCTION_PREFIX={prefix}", "-I", str(src), "-I", HEADERS, "-c",
                        str(src / f"fmu_fmi{fmi}.c"), "-o", str(obj)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    nm = subprocess.run(["nm", "-g", "--defined-only", str(obj)], capture_output=True, text=True)
    defined = {line.split()[-1] for line in nm.stdout.splitlines() if line.strip()}
    assert defined == {prefix + f for f in _standard_functions(fmi)}


@pytest.mark.slow
def test_every_identifier_of_the_sources_is_named_in_cnames(fmu, tmp_path):
    """The FMU's own identifiers have its fixed prefixes (no design name can make one); the library's are
    the design's (pipeclamp.cnames)."""
    from pipeclamp.cnames import FMU_PREFIXES, RESERVED_PREFIXES, design_identifiers, loop_prefixes
    from pipeclamp.design import BUILTIN_LOOPS, load_design

    known = design_identifiers(load_design().hands, BUILTIN_LOOPS)
    families = (*RESERVED_PREFIXES, *FMU_PREFIXES, *(p for lp in BUILTIN_LOOPS for p in loop_prefixes(lp)))
    for case, sub in ((("master", 3, "both", "valve"), "v"), (("positioning", 2, "both", "force"), "f")):
        src = _sources(fmu(*case), tmp_path / sub)
        for f in src.glob("*.[ch]"):
            text = f.read_text()
            names = set(re.findall(r"^#define (\w+)", text, re.M))
            names |= set(re.findall(r"^(?:static )?(?:const )?(?:int|void|double|char|fmi\w+|casadi_\w+)\s*\*?\s*(?:const )?(\w+)\s*[\[(=]", text, re.M))
            names |= set(re.findall(r"^typedef .*?(\w+);$", text, re.M))
            names |= set(re.findall(r"}\s*(\w+);$", text, re.M))
            for name in names:
                if name.startswith(("casadi_", "CASADI_", "_")):
                    continue
                assert name in known or name.upper().startswith(tuple(p.upper() for p in families)), (f.name, name)


# ---- the command line ---------------------------------------------------------------------------
@pytest.mark.parametrize("args, says", [
    (["nohand", "--out", "x.fmu"], "hand 'nohand' is not in the design"),
    (["master", "--out", "x.zip"], "ends in .fmu"),
    (["master", "--out", "no/such/folder/x.fmu"], "does not exist"),
    (["master", "--out", "x.fmu", "--fmi", "4"], "--fmi"),
    (["master", "--out", "x.fmu", "--kind", "all"], "--kind"),
    (["master", "--out", "x.fmu", "--drive", "pump"], "--drive"),
    (["master", "--out", "x.fmu", "--design", "no_such_design.toml"], "cannot be read"),
    (["master"], "--out"),
])
def test_bad_input_is_one_line_and_exit_status_2(args, says, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli("fmu", *args)
    assert code == 2, err
    assert err.count("\n") == 1 and says in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())


def test_help_names_the_options_and_exit_statuses():
    code, out, _ = cli("fmu", "--help")
    assert code == 0
    for text in ("--out", "--fmi", "--kind", "--drive", "--design", "exit status"):
        assert text in out


@pytest.mark.slow
def test_the_fmu_with_a_pipe_clamps_it_as_pipeclamp_simulate_does(fmu):
    """``fmu --pipe 5in``: the claws press on the pipe in the FMU's kernels; its clamp_force and contact
    outputs follow ``simulate_valve(..., pipe="5in")`` (Model Exchange, 1e-10), and the contact starts when the
    run's does."""
    from pipeclamp import load_design
    from pipeclamp.drive import simulate_valve

    path = fmu("master", 2, "both", "valve", "--pipe", "5in")
    md = read_model_description(str(path))
    outputs = {x.name: x for x in md.modelVariables if x.causality == "output"}
    assert outputs["clamp_force"].unit == "N" and "contact" in outputs
    run = simulate_valve(load_design().hand("master"), 1.0, duration=2.2, dt=1e-3, pipe="5in")
    me = simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=2.2, output_interval=1e-3, relative_tolerance=1e-10,
                      start_values={"u": 1.0}, output=["s", "clamp_force", "contact"])
    ref = run.contact["arrays"]["clamp_force"]
    assert ref[-1] > 1e4  # it clamps
    assert rel_error(me["clamp_force"], ref) < 1e-6 and rel_error(me["s"], run.state("s")) < 1e-9
    t_fmu = float(me["time"][np.argmax(np.asarray(me["contact"]) > 0.5)])
    assert t_fmu == pytest.approx(run.summary()["contact"]["t_contact_s"], abs=2e-3)


@pytest.mark.slow
def test_co_simulation_with_a_pipe_clamps_it_as_model_exchange_and_the_statics_do(fmu):
    """``fmu --pipe 5in``, valve fully open for 3 s (the rod touches the pipe at 1.73 s): Co-Simulation (1 ms
    communication steps, the FMU's own integrator at its default tolerance) carries the contact as Model Exchange
    does, and the clamp is the static one. Independent checks: the static clamp (``pipeclamp.contact.clamp``,
    rigid-body statics) at the chamber pressure the run ends with, within 1e-3, and at the design's supply pressure
    within 1 % (the run's supply settles in its compensator's droop); Model Exchange (CVode, rtol 1e-10) on s within
    1e-8 of its peak (measured 1.5e-9) and on clamp_force within 1e-5 (measured 7e-7); the compliant law's overlap:
    at rest each face overlaps the pipe by its static normal force over the contact stiffness (the rod's travel
    past the touching point times the face's gap rate), and nowhere in the run more than the law gives at the
    relief pressure (the drive's implicit step without the contact drove the rod 16 mm into the pipe); the
    contact flag is 1 exactly where s is past the touching point."""
    from pipeclamp import load_design
    from pipeclamp.contact import clamp

    hand = load_design().hand("master")
    path = str(fmu("master", 2, "both", "valve", "--pipe", "5in"))
    start = {v.name: float(v.start) for v in read_model_description(path).modelVariables if v.causality == "parameter"}
    out = ["s", "clamp_force", "contact", "p_bore", "p_annulus"]
    me = simulate_fmu(path, fmi_type="ModelExchange", stop_time=3.0, output_interval=1e-3, relative_tolerance=1e-10,
                      start_values={"u": 1.0}, output=out)
    cs = simulate_fmu(path, fmi_type="CoSimulation", stop_time=3.0, output_interval=1e-3, start_values={"u": 1.0},
                      output=out)
    assert rel_error(cs["s"], me["s"]) < 1e-8
    assert rel_error(cs["clamp_force"], me["clamp_force"]) < 1e-5
    assert np.array_equal(cs["contact"], me["contact"])
    # the static clamp: at the run's own end pressures, and at the design's supply pressure
    end_pressure = float(cs["p_bore"][-1]) - float(cs["p_annulus"][-1]) * start["A_annulus"] / start["A_bore"]
    at_end = clamp(hand, "5in", pressure=end_pressure)
    assert float(cs["clamp_force"][-1]) == pytest.approx(at_end.clamp_force, rel=1e-3)
    assert float(cs["clamp_force"][-1]) == pytest.approx(clamp(hand, "5in").clamp_force, rel=1e-2)
    # the compliant law's overlap, per face of a claw: delta_j = N_j / k at rest, |d gap_j/ds| (s - s_contact)
    k = hand.contact_settings.stiffness
    s_contact = at_end.contact.s_contact
    rates = np.array([abs(f["rate"]) for f in at_end.contact.faces])
    overlap = rates * (float(cs["s"][-1]) - s_contact)
    assert overlap == pytest.approx(np.array(at_end.normal_forces[0]) / k, rel=5e-3)
    relief = clamp(hand, "5in", pressure=start["p_relief"])
    assert np.all(rates * (float(np.max(cs["s"])) - s_contact) < np.array(relief.normal_forces[0]) / k)
    # the contact flag: 1 where the rod is past the touching point (away from it by more than 0.1 um), else 0
    s = np.asarray(cs["s"])
    away = np.abs(s - s_contact) > 1e-7
    assert np.array_equal(np.asarray(cs["contact"])[away] > 0.5, s[away] > s_contact)
    assert cs["contact"][0] == 0 and cs["contact"][-1] == 1
