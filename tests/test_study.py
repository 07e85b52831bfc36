"""Design studies: every metric of a row equals what the public API gives for that row's design file,
validity equals loading that design file, the C batch entry's closure is exact, Pareto fronts
against brute force, synthesis against the sweep, and the pieces (samples, constraints, results)."""

import itertools
import math

import numpy as np
import pytest

import pipeclamp
from pipeclamp.errors import DesignError, InfeasibleError, InputError
from pipeclamp.study.constraints import Constraint
from pipeclamp.study.engine import run_chunk
from pipeclamp.study.fields import hand_fields, row_design
from pipeclamp.study.pareto import front
from pipeclamp.study.sweep import plan, sweep

REL = 1e-12


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def _exported(design, p, cols, i):
    """The design file of row i (through its text: what --export-design writes), or the DesignError."""
    hand = p.study.hand
    fields = hand_fields(design, hand)
    values = {name: float(cols[f.column][i]) for name, f in fields.items() if f.column in cols}
    try:
        d = row_design(design, hand, fields, values)
    except DesignError as exc:
        return None, exc
    return pipeclamp.design.parse_design(d.to_toml(), "<row>"), None


STUDIES = [
    # hand, vary, metrics (invalid rows: no closure, claws that do not close, J1 < m1 c1^2, rod >= bore)
    ("master", ["l1=0.09:0.15:4", "l2=0.12:0.24:4", "l3=0.03:0.09:3"],
     ["swing", "min_transmission_angle", "peak_force", "natural_frequency", "clamp_force", "reach", "min_time"]),
    ("positioning", ["stroke.0=0.18:0.22:3", "claw.radius=0.0:0.04:3", "cylinder.rod=0.03:0.07:3"],
     ["swing", "min_transmission_angle", "clamp_force", "reach", "natural_frequency", "min_time"]),
    ("adjusting", ["l1=0.10:0.18:4", "J1=0.03:0.07:3", "pipe_center.0=0.14:0.19:3"],
     ["swing", "min_transmission_angle", "peak_force", "clamp_force", "reach", "natural_frequency", "min_time"]),
]


@pytest.fixture(scope="module", params=range(len(STUDIES)), ids=[s[0] for s in STUDIES])
def study(request, design):
    hand, vary, metrics = STUDIES[request.param]
    p = plan(design, hand, vary, metrics=metrics, pipes="5in,3-1/2in", profile="table1-smooth", dt=2e-3, points=41)
    return p, sweep(p)


@pytest.mark.slow
def test_every_metric_of_a_row_equals_the_api_on_its_design_file(design, study):
    from pipeclamp.simulate import make_profile, simulate

    p, cols = study
    n = len(cols["row"])
    assert n > 20 and 0 < int(np.sum(cols["assembles"])) < n  # valid and invalid rows both
    hand = p.study.hand
    checked = 0
    for i in range(n):
        d, err = _exported(design, p, cols, i)
        assert (d is not None) == bool(cols["assembles"][i]), (i, cols["reason"][i], err)
        if d is None:
            assert cols["reason"][i] and np.isnan(cols["swing_deg"][i])
            continue
        if i % 3:
            continue
        checked += 1
        h = d.hand(hand)
        sol = h.solve_loop(np.array(h.stroke))
        assert _rel(cols["swing_deg"][i], abs(math.degrees(float(sol.p1[1] - sol.p1[0])))) < 1e-13
        w, at = h.lowest_natural_frequency()
        assert _rel(cols["natural_frequency_Hz"][i], w / (2 * math.pi)) < REL
        r = h.reach()
        assert _rel(cols["reach_od_max_m"][i], r.od_max) < REL and abs(cols["reach_od_min_m"][i] - r.od_min) < 1e-15
        for pipe in ("5in", "3-1/2in"):
            got = cols[f"clamp_force_N[{pipe}]"][i]
            try:
                ref = h.clamp(pipe).clamp_force
            except InfeasibleError:
                assert np.isnan(got) and pipe in cols["notes"][i]
                continue
            assert _rel(got, ref) < REL
        move = h.optimize("time")  # pipeclamp optimize HAND: the compiled planner, its default limits and intervals
        assert move.status == "optimal" and _rel(cols["min_time_s"][i], move.duration) < 1e-6
        if "peak_force_N" in cols:
            run = simulate(h, make_profile(h, "table1-smooth", dt=2e-3)).summary()
            assert _rel(cols["peak_force_N"][i], run["peak_force_N"]) < REL
            assert cols["peak_force_time_s"][i] == run["peak_force_time_s"]
    assert checked >= 5


def _transmission(h, s):
    """Independently: the arm tip as the intersection of two circles, the folded angle at it (deg)."""
    from independent_geometry import _tip

    ref = math.radians(h.p1_start_deg)
    l1 = h.geometry["l1"]
    prev = np.array([math.cos(ref), math.sin(ref) if h.loop.name == "eq1" else -math.sin(ref)]) * l1
    out = []
    for x in s:
        O, cands, B = _tip(h, x)
        A = min(cands, key=lambda c: np.linalg.norm(c - O - prev))
        prev = A - O
        u, v = O - A, B - A
        ang = math.degrees(abs(math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)))
        out.append(min(ang, 180.0 - ang))
    return np.array(out)


@pytest.mark.slow
def test_least_transmission_angle_against_an_independent_geometry(design, study):
    p, cols = study
    hand = p.study.hand
    for i in np.nonzero(cols["assembles"])[0][::7]:
        d, _ = _exported(design, p, cols, i)
        h = d.hand(hand)
        at = cols["min_transmission_angle_at_m"][i]
        got = cols["min_transmission_angle_deg"][i]
        assert abs(_transmission(h, [at])[0] - got) < 1e-9
        fine = _transmission(h, np.linspace(*h.stroke, 1001))
        assert got <= fine.min() + 1e-9 and got >= fine.min() - 1e-6


@pytest.mark.slow
def test_cli_export_design_then_eval_clamp_and_hands(tmp_path, design):
    import json
    import subprocess
    import sys

    args = ["sweep", "--hand", "master", "--vary", "l1=0.10:0.14:3", "--vary", "l2=0.18:0.22:3"]
    p = plan(design, "master", ["l1=0.10:0.14:3", "l2=0.18:0.22:3"], metrics=["swing", "clamp_force", "min_time"],
             pipes="5in")
    cols = sweep(p)
    # a row whose claws reach the pipe, nearest the middle of the grid
    reach = np.nonzero(np.isfinite(np.asarray(cols["clamp_force_N[5in]"], dtype=float)))[0]
    assert reach.size
    i = int(reach[np.argmin(np.abs(reach - 4))])
    out = tmp_path / "row.toml"

    def cli(*a):
        r = subprocess.run([sys.executable, "-m", "pipeclamp.cli", *a], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout

    cli(*args, "--export-design", str(i), "--out", str(out))
    hands = json.loads(cli("hands", "--design", str(out), "--json"))
    m = next(h for h in hands["hands"] if h["hand"] == "master")
    assert _rel(cols["swing_deg"][i], m["swing_deg"]) < 1e-13
    clamp = json.loads(cli("clamp", "master", "--pipe", "5in", "--design", str(out), "--json"))
    assert _rel(cols["clamp_force_N[5in]"][i], clamp["clamp_force_N"]) < REL
    opt = json.loads(cli("optimize", "master", "--design", str(out), "--json"))
    assert _rel(cols["min_time_s"][i], opt["duration_s"]) < 1e-6
    h = pipeclamp.load_design(out).hand("master")
    ends = [json.loads(cli("eval", "master", "--s", repr(s), "--design", str(out), "--json"))["phi1"] for s in h.stroke]
    assert _rel(cols["swing_deg"][i], abs(math.degrees(ends[1] - ends[0]))) < REL


def test_start_angles_varied_select_their_branch_or_none(design):
    h = design.hand("master")
    p = plan(design, "master", [f"p1_start={h.p1_start_deg - 0.1}:{h.p1_start_deg + 0.1}:5",
                                f"p2_start={h.p2_start_deg}:{h.p2_start_deg}:1"], metrics=["swing"])
    cols = sweep(p)
    # the design's own angles match their branch; 0.1 deg off, none does (the tolerance is 0.05 deg)
    assert list(cols["assembles"][[0, 2, 4]]) == [False, True, False]
    assert "assembly branch" in cols["reason"][0]
    for i in range(5):
        assert (_exported(design, p, cols, i)[0] is not None) == cols["assembles"][i]


def test_the_c_closure_check_is_exact_between_grid_points():
    """A loop that fails to close only inside its stroke, between two grid points: the closure factors'
    vertex finds it (eq1 with the rod pin passing under the pivot: |d| < l1 - l2 around s = 0)."""
    from pipeclamp.study.batch import NO_CLOSURE, OK, loop_batch

    h = pipeclamp.load_design().hand("master")
    b = loop_batch(h)
    keys = [k[1] for k in b.keys]

    def row(l1, l2, l3):
        vals = {"l1": l1, "l2": l2, "l3": l3, "branch": 1.0, "phi1_ref": 1.5, "phi2_ref": 0.0, "J1": 0.1, "m_rod": 5.0}
        return [vals[k] for k in keys]

    params = np.array([row(0.2, 0.15, 0.01), row(0.2, 0.15, 0.06)])
    stroke = np.array([[-0.1, 0.1], [-0.1, 0.1]])
    for grid in (2, 4, 101):
        reason, _ = b.sweep(params, stroke, grid)
        assert reason[0] == NO_CLOSURE  # |d|^2 = s^2 + 1e-4 < 0.05^2 near s = 0
        assert reason[1] == OK
    # the C entry refuses arguments out of range as a whole
    with pytest.raises(pipeclamp.errors.GeneratedCodeError):
        b.sweep(params, stroke, 1)


def test_the_sweep_outputs_are_those_the_header_lists():
    import re

    from conftest import ROOT

    from pipeclamp.study.batch import OUTPUTS, REASONS

    text = (ROOT / "generated" / "c" / "pipeclamp_sweep.h").read_text()
    outs = dict((m.group(1).lower(), int(m.group(2))) for m in re.finditer(r"#define PIPECLAMP_SWEEP_OUT_(\w+) (\d+)", text))
    assert [k for k, _ in sorted(outs.items(), key=lambda kv: kv[1])] == list(OUTPUTS)
    codes = re.findall(r"#define PIPECLAMP_SWEEP_(OK|PARAM|NO_CLOSURE|DEAD_POINT|RATIO|RANGE) (\d+)", text)
    assert [int(c) for _, c in codes] == list(range(len(REASONS)))


def test_dead_points_and_velocity_ratio_reasons_agree_with_loading(design):
    """Long arms whose strokes run into the toggle (the coupler across the rod: dphi1/ds through zero)."""
    p = plan(design, "master", ["l1=0.25:0.35:6", "l2=0.08:0.12:5", "stroke.1=0.25:0.32:8"], metrics=["swing"], points=41)
    cols = sweep(p)
    reasons = set(cols["reason"])
    assert any("dphi1/ds is zero" in r for r in reasons) and any("does not close" in r for r in reasons)
    for i in range(len(cols["row"])):
        assert (_exported(design, p, cols, i)[0] is not None) == cols["assembles"][i], (i, cols["reason"][i])


# ---- samples, chunks ------------------------------------------------------------------
def test_rows_do_not_depend_on_the_chunks(design):
    for sample, count in (("grid", None), ("sobol", 100), ("lhs", 100)):
        vary = ["l1=0.10:0.14:5", "l2=0.18:0.22:4", "m_rod=4:6:5"] if sample == "grid" else \
            ["l1=0.10:0.14", "l2=0.18:0.22", "m_rod=4:6"]
        p = plan(design, "master", vary, sample, count, seed=3, metrics=["swing", "min_transmission_angle"], points=11)
        whole = run_chunk(p.study, 0, p.study.rows, p.study.space.unit_samples())
        unit = p.study.space.unit_samples()
        parts = [run_chunk(p.study, a, min(a + 17, p.study.rows), None if unit is None else unit[a:a + 17])
                 for a in range(0, p.study.rows, 17)]
        for k, v in whole.items():
            got = np.concatenate([q[k] for q in parts])
            assert np.array_equal(got, v) or (v.dtype.kind == "f" and np.array_equal(got, v, equal_nan=True)), k
        for a in p.study.space.axes:
            x = whole[a.field.column]
            assert np.all((x >= a.low) & (x <= a.high))


def test_grid_rows_are_row_major(design):
    p = plan(design, "master", ["l1=0.10:0.12:3", "l2=0.18:0.20:2"], metrics=["swing"])
    cols = sweep(p)
    combos = list(itertools.product(np.linspace(0.10, 0.12, 3), np.linspace(0.18, 0.20, 2)))
    assert [(a, b) for a, b in zip(cols["l1_m"], cols["l2_m"])] == combos


# ---- Pareto -----------------------------------------------------------------------------
def _brute(v):
    n = len(v)
    keep = []
    for i in range(n):
        dom = any(np.all(v[j] <= v[i]) and np.any(v[j] < v[i]) for j in range(n) if j != i)
        if not dom:
            keep.append(i)
    return keep


@pytest.mark.parametrize("k", [1, 2, 3])
def test_pareto_front_against_brute_force(k):
    rng = np.random.default_rng(k)
    for trial in range(20):
        n = int(rng.integers(1, 60))
        v = rng.integers(0, 6, size=(n, k)).astype(float)  # many ties
        assert list(front(v)) == _brute(v)


def test_pareto_of_sweep_results(design):
    from pipeclamp.study.pareto import pareto

    p = plan(design, "master", ["l1=0.10:0.14:9", "l2=0.18:0.22:9"], metrics=["swing", "natural_frequency"],
             constraints=["swing >= 19"])
    cols = sweep(p)
    idx, names, signs = pareto(cols, minimize=["swing"], maximize=["natural_frequency"])
    ok = np.nonzero(cols["feasible"])[0]
    v = np.column_stack([cols["swing_deg"][ok], -cols["natural_frequency_Hz"][ok]])
    assert list(idx) == list(ok[_brute(v)])
    assert names == ["swing_deg", "natural_frequency_Hz"] and signs == [1, -1]


# ---- constraints --------------------------------------------------------------------------
def _resolve(name):
    if name in ("a", "b", "c", "clamp_force[5in]"):
        return name
    raise InputError(f"--constraint: {name!r} is not a metric")


def test_constraint_grammar():
    cols = {"a": np.array([1.0, 2.0, 3.0, np.nan]), "b": np.array([5.0, 0.0, 5.0, 5.0]), "c": np.zeros(4),
            "clamp_force[5in]": np.array([1.0, 2.0, 3.0, 4.0])}
    assert list(Constraint("a >= 2", _resolve).holds(cols)) == [False, True, True, False]
    assert list(Constraint("2 <= a", _resolve).holds(cols)) == [False, True, True, False]
    assert list(Constraint("a < 2 or b > 1 and a > 2", _resolve).holds(cols)) == [True, False, True, False]
    assert list(Constraint("(a < 2 or b > 1) and a > 2", _resolve).holds(cols)) == [False, False, True, False]
    assert list(Constraint("not a == 2", _resolve).holds(cols)) == [True, False, True, False]
    assert list(Constraint("clamp_force[5in] != 2", _resolve).holds(cols)) == [True, False, True, True]
    assert list(Constraint("a>-1e3 and b<1", _resolve).holds(cols)) == [False, True, False, False]


@pytest.mark.parametrize("text, message", [
    ("a >=", "expected a metric or a number"),
    ("a 40", "expected a comparison operator"),
    ("40 >= 30", "a metric on one side"),
    ("a >= b", "one metric and one number"),
    ("(a > 1", "expected ')'"),
    ("a > 1 b < 2", "expected 'and', 'or' or the end"),
    ("a > 1; import os", "unexpected ';'"),
    ("__import__('os') > 1", "unexpected"),
    ("zzz > 1", "is not a metric"),
    ("", "empty"),
    ("a > inf", "is not a metric"),
])
def test_constraint_errors_are_one_line(text, message):
    with pytest.raises(InputError) as e:
        Constraint(text, _resolve)
    assert message in str(e.value) and "\n" not in str(e.value)


_UNITS = {"a": "deg", "b": "N*m", "c": "", "clamp_force[5in]": "N"}


def test_constraint_numbers_may_carry_units_of_the_metric_s_dimension():
    """A number with a unit is the metric's number in its column's unit: 0.3 rad is degrees(0.3) deg,
    2 kN is 2000 N, as a bare number in that unit would be."""
    cols = {"a": np.array([10.0, 17.0, 17.5, 19.0]), "b": np.array([0.5, 1.0, 1.5, 2.0]), "c": np.zeros(4),
            "clamp_force[5in]": np.array([1500.0, 2000.0, 2500.0, 3000.0])}

    def same(with_unit, bare):
        got = Constraint(with_unit, _resolve, _UNITS).holds(cols)
        assert list(got) == list(Constraint(bare, _resolve, _UNITS).holds(cols)), with_unit
        return list(got)

    assert same("a >= 19 deg", "a >= 19") == [False, False, False, True]
    assert same("a > 0.3 rad", f"a > {math.degrees(0.3)!r}") == [False, False, True, True]
    assert same("17.2deg < a", "a > 17.2") == [False, False, True, True]
    assert same("clamp_force[5in] >= 2 kN and a < 0.33 rad", "clamp_force[5in] >= 2000 and a < 18.9076") == [
        False, True, True, False]
    assert same("c == 0 and a < 1e3 deg", "c == 0") == [True] * 4


@pytest.mark.parametrize("text, message", [
    ("a > 2 N", "2 N is N, a is in deg (different units)"),
    ("c > 1 deg", "c is in unit 1 (different units)"),
    ("clamp_force[5in] > 2 m", "2 m is m, clamp_force[5in] is in N"),
    ("a > 1 degrees", "expected 'and', 'or' or the end"),
    ("b > 1 kN", "b is in N*m"),
])
def test_constraint_units_are_checked(text, message):
    with pytest.raises(InputError) as e:
        Constraint(text, _resolve, _UNITS)
    assert message in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(InputError, match="has no unit known here"):
        Constraint("a > 1 deg", _resolve)


def test_a_sweep_constraint_in_other_units_is_the_same_constraint(design):
    vary = ["l1=0.10:0.14:3", "l2=0.18:0.22:3"]
    bare = sweep(plan(design, "master", vary, metrics=["swing"], constraints=["swing >= 19.5"]))
    rad = sweep(plan(design, "master", vary, metrics=["swing"], constraints=[f"swing >= {math.radians(19.5)!r} rad"]))
    assert 0 < bare["feasible"].sum() < len(bare["feasible"]) and list(rad["feasible"]) == list(bare["feasible"])
    with pytest.raises(InputError, match="different units"):
        plan(design, "master", vary, metrics=["swing"], constraints=["swing >= 19 kN"])


# ---- results files ------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_results_round_trip_with_metadata(tmp_path, design, suffix):
    from pipeclamp.study.results import read, write
    from pipeclamp.study.sweep import metadata

    p = plan(design, "master", ["l1=0.05:0.14:4", "l2=0.18:0.22:2"], metrics=["swing", "clamp_force"], pipes="5in",
             constraints=["swing > 20"])
    cols = sweep(p)
    f = tmp_path / f"r{suffix}"
    write(cols, f, metadata(p, ["sweep", "--hand", "master"]))
    back, meta = read(f)
    assert list(back) == list(cols)
    for k, v in cols.items():
        if v.dtype.kind == "f":
            assert np.array_equal(back[k], v, equal_nan=True), k
        else:
            assert [str(x) for x in back[k]] == [str(x) for x in v], k
    assert meta["design_text"] == p.study.text and meta["vary"] == ["l1=0.05:0.14:4", "l2=0.18:0.22:2"]
    assert meta["units"]["swing_deg"] == "deg" and meta["units"]["l1_m"] == "m"
    # the recorded design and arguments give the same rows again
    d2 = pipeclamp.design.parse_design(meta["design_text"], meta["design_source"])
    p2 = plan(d2, meta["hand"], meta["vary"], meta["sample"], meta["count"], meta["seed"], meta["metrics"],
              meta["constraints"], meta["pipes"], meta["profile"], meta["dt"], meta["ramp"], meta["moment"], meta["points"])
    again = sweep(p2)
    assert all(np.array_equal(again[k], v, equal_nan=v.dtype.kind == "f") for k, v in cols.items())


# ---- synthesis ----------------------------------------------------------------------------
def test_synthesis_beats_its_sweep_and_a_fine_grid(design):
    from pipeclamp.study.synthesize import synthesize

    vary = ["l1=0.10:0.14:4", "l2=0.18:0.22:4"]
    p = plan(design, "master", vary, metrics=["min_transmission_angle"], constraints=["swing >= 20"])
    res = synthesize(p, "min_transmission_angle", starts=3)
    assert res.value >= res.sweep_value and res.improved
    fine = sweep(plan(design, "master", ["l1=0.10:0.14:121", "l2=0.18:0.22:121"], metrics=["min_transmission_angle"],
                      constraints=["swing >= 20"]))
    best_fine = np.nanmax(np.where(fine["feasible"], fine["min_transmission_angle_deg"], np.nan))
    assert res.value >= best_fine - 1e-9
    # the result is a valid design meeting the constraint, with the metrics an exact sweep row gives
    fields = hand_fields(design, "master")
    values = {name: float(res.columns[f.column]) for name, f in fields.items() if f.column in res.columns}
    d = row_design(design, "master", fields, values)
    h = d.hand("master")
    sol = h.solve_loop(np.array(h.stroke))
    assert abs(math.degrees(float(sol.p1[1] - sol.p1[0]))) >= 20.0
    assert abs(_transmission(h, np.linspace(*h.stroke, 1001)).min() - res.value) < 1e-6


@pytest.mark.slow
def test_synthesis_of_the_clamping_force(design):
    from pipeclamp.study.synthesize import synthesize

    vary = ["l1=0.10:0.14:3", "l2=0.18:0.22:3", "l3=0.05:0.07:3"]
    cons = ["swing >= 20 and min_transmission_angle >= 60"]
    p = plan(design, "master", vary, metrics=["clamp_force"], constraints=cons, pipes="5in,4-1/2in")
    res = synthesize(p, "clamp_force", starts=2)
    assert res.value > res.sweep_value
    fine = sweep(plan(design, "master", ["l1=0.10:0.14:17", "l2=0.18:0.22:17", "l3=0.05:0.07:9"], metrics=["clamp_force"],
                      constraints=cons, pipes="5in,4-1/2in"))
    assert res.value >= np.nanmax(np.where(fine["feasible"], fine["clamp_force_N"], np.nan))
    fields = hand_fields(design, "master")
    values = {name: float(res.columns[f.column]) for name, f in fields.items() if f.column in res.columns}
    h = row_design(design, "master", fields, values).hand("master")
    assert _rel(min(h.clamp("5in").clamp_force, h.clamp("4-1/2in").clamp_force), res.value) < REL


@pytest.mark.slow
def test_a_design_with_a_loop_type_of_its_own(design):
    """The swing-cylinder example: its loop's batch entries come from the cache, derived on first use."""
    from conftest import ROOT

    d = pipeclamp.load_design(ROOT / "examples" / "swing_cylinder.toml")
    hand = next(h.name for h in d if h.loop.name not in ("eq1", "eq3"))
    p = plan(d, hand, ["l1=0.08:0.22:8", "stroke.1=0.30:0.36:3"], metrics=["swing", "min_transmission_angle",
                                                                          "natural_frequency"], points=51)
    cols = sweep(p)
    assert 0 < int(np.sum(cols["assembles"])) <= len(cols["row"])
    for i in range(len(cols["row"])):
        e, err = _exported(d, p, cols, i)
        assert (e is not None) == bool(cols["assembles"][i]), (i, cols["reason"][i], err)
        if e is None:
            continue
        h = e.hand(hand)
        sol = h.solve_loop(np.array(h.stroke))
        assert _rel(cols["swing_deg"][i], abs(math.degrees(float(sol.p1[1] - sol.p1[0])))) < 1e-12
        assert _rel(cols["natural_frequency_Hz"][i], h.lowest_natural_frequency()[0] / (2 * math.pi)) < REL
        # no arm/coupler names: the angle between the links of unknown angle, folded (pipeclamp.contact.quality)
        from pipeclamp.contact import quality

        q = quality(h, 2001).transmission_angle
        assert cols["min_transmission_angle_deg"][i] <= q.min() + 1e-9 and cols["min_transmission_angle_deg"][i] >= \
            q.min() - 1e-5


@pytest.mark.slow
def test_synthesis_of_the_minimum_time(design):
    """Geometry and move together: a controller's force limit of 40 N (a soft move, physical numbers;
    at the design's own limits the move is speed-limited and the geometry cannot change its time) makes
    the move force-limited, so the arm's geometry sets its inertia and the time."""
    from pipeclamp.study.synthesize import synthesize

    limits = {"force_max": 40.0, "force_min": -40.0, "speed_max": 0.2}
    p = plan(design, "master", ["l1=0.10:0.14:3", "l2=0.18:0.22:3"], metrics=["min_time"],
             constraints=["swing >= 20"], limits=limits)
    res = synthesize(p, "min_time", starts=2)
    assert res.value < res.sweep_value
    fine = sweep(plan(design, "master", ["l1=0.10:0.14:41", "l2=0.18:0.22:41"], metrics=["min_time"],
                      constraints=["swing >= 20"], limits=limits))
    assert res.value <= np.nanmin(np.where(fine["feasible"], fine["min_time_s"], np.nan))
    fields = hand_fields(design, "master")
    values = {name: float(res.columns[f.column]) for name, f in fields.items() if f.column in res.columns}
    h = row_design(design, "master", fields, values).hand("master")
    assert _rel(h.optimize("time", limits=limits).duration, res.value) < 1e-6
