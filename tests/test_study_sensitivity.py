"""Sensitivity and tolerance studies: the indices against SALib run directly on the same metric
computed through the public API, the local derivatives against central differences, the Monte Carlo
samples reproducible from their seed on any engine."""

import math

import numpy as np
import pytest

import pipeclamp
from pipeclamp.errors import InputError
from pipeclamp.study.fields import hand_fields, row_design
from pipeclamp.study.sensitivity import analyze, global_indices, local, tolerance_samples, tolerance_study

pytest.importorskip("SALib")


@pytest.fixture(scope="module")
def design():
    return pipeclamp.load_design()


def _swing_by_api(design, hand, names, X):
    """swing (deg) of each sample's design file, from hand.state at the stroke ends (the public API)."""
    fields = hand_fields(design, hand)
    out = []
    for x in X:
        h = row_design(design, hand, fields, dict(zip(names, map(float, x)))).hand(hand)
        st = h.state(np.array(h.stroke))
        out.append(math.degrees(abs(float(st.phi1[1]) - float(st.phi1[0]))))
    return np.array(out)


@pytest.mark.parametrize("hand, vary", [
    ("master", ["l1=0.11:0.13", "l2=0.19:0.21", "l3=0.05:0.07"]),
    ("adjusting", ["l1=0.135:0.145", "l2=0.195:0.205"]),
])
@pytest.mark.parametrize("method", [pytest.param("sobol", marks=pytest.mark.slow), "morris"])
def test_indices_agree_with_salib_on_the_api_metric(design, hand, vary, method):
    count = 16 if method == "sobol" else 8
    r = global_indices(design, hand, vary, ["swing"], method, count, seed=3)
    X = r["samples"]
    names = r["problem"]["names"]
    y = _swing_by_api(design, hand, names, X)
    np.testing.assert_allclose(np.asarray(r["columns"]["swing_deg"], dtype=float), y, rtol=1e-10)
    direct = analyze(r["problem"], method, X, y, seed=3)
    for mine, ref in zip(r["metrics"]["swing_deg"]["indices"], direct):
        assert mine["field"] == ref["field"]
        keys = ("S1", "ST") if method == "sobol" else ("mu_star", "sigma")
        for k in keys:
            conf = ref.get(f"{k}_conf", 0.0)
            assert abs(mine[k] - ref[k]) <= max(conf, 1e-9 * max(abs(ref[k]), 1.0)), (k, mine[k], ref[k], conf)


def test_sobol_needs_a_power_of_two_and_two_fields(design):
    with pytest.raises(InputError, match="power of 2"):
        global_indices(design, "master", ["l1=0.11:0.13", "l2=0.19:0.21"], ["swing"], "sobol", 12)
    with pytest.raises(InputError, match="two fields or more"):
        global_indices(design, "master", ["l1=0.11:0.13"], ["swing"], "sobol", 16)


@pytest.mark.parametrize("method, what", [("sobol", "confidence interval"), ("morris", "sigma")])
def test_one_base_sample_is_refused(design, method, what):
    """N = 1 (a power of 2) gave Sobol confidence intervals of 0 and a Morris sigma of NaN."""
    for count in (0, 1):
        with pytest.raises(InputError, match=f"--count: must be a whole number from 2 to .*{method} needs at least 2 "
                                             f".*{what}") as e:
            global_indices(design, "master", ["l1=0.11:0.13", "l2=0.19:0.21"], ["swing"], method, count)
        assert "\n" not in str(e.value)


def test_tolerance_of_an_unknown_field_names_the_tolerance_option(design):
    fields = hand_fields(design, "master")
    with pytest.raises(InputError, match=r"^--tolerance: 'nope' is not a numeric field"):
        tolerance_samples(fields, {"nope": 1e-4}, "normal", 10, 0)


def _central(design, hand, metric_col, metric, name, h_rel=1e-6, **sweep_args):
    """The central difference of the sweep's own evaluation of the metric (an independent path: the
    C sweep, the numpy claw and contact code, the expression evaluator), one field moved."""
    from pipeclamp.study.metrics import evaluate
    from pipeclamp.study.sweep import plan

    fields = hand_fields(design, hand)
    x0 = fields[name].value
    step = h_rel * max(abs(x0), 1e-3)
    p = plan(design, hand, [], metrics=[metric], **sweep_args)
    vals = []
    for x in (x0 - step, x0 + step):
        cols = evaluate(design, hand, fields, {name: np.array([x])}, 1, p.study.options)
        vals.append(float(cols[metric_col][0]))
    return (vals[1] - vals[0]) / (2 * step)


@pytest.mark.parametrize("hand, metric, names, sweep_args", [
    ("master", "swing", ["l1", "l2", "l3", "stroke.1"], {}),
    ("master", "min_transmission_angle", ["l1", "l2", "l3", "stroke.0"], {}),
    ("master", "peak_force", ["l1", "l3", "m_rod", "J1"], {}),
    ("adjusting", "swing", ["l1", "l2", "stroke.0"], {}),
    ("adjusting", "min_transmission_angle", ["l1", "l2", "stroke.1"], {}),
    ("master", "natural_frequency", ["l1", "cylinder.bore", "hydraulics.bulk_modulus", "stroke.0"], {}),
    ("adjusting", "natural_frequency", ["l1", "l2", "cylinder.rod"], {}),
    # the master's V cradles the pipe on both faces at once: the force of both, the contact moving with the fields
    ("master", "clamp_force", ["l1", "l2", "cylinder.bore", "hydraulics.supply_pressure"], {"pipes": "5in"}),
    ("master", "clamp_force", ["l1", "l3"], {"pipes": "5in,4in"}),
    ("adjusting", "clamp_force", ["l1", "l2", "cylinder.bore"], {"pipes": "5in"}),
    # the positioning hand's roller: one face, its contact stroke moving with the claw's fields too
    ("positioning", "clamp_force", ["l1", "claw.point.0", "claw.point.1", "claw.radius"], {"pipes": "5in"}),
    ("master", "ratio=max(abs(dphi1_ds))", ["l1", "l3", "stroke.1"], {}),
    ("adjusting", "mix=mean(transmission_angle) + 0.5 * swing", ["l1", "l2", "stroke.1"], {}),
    ("adjusting", "grip=clamp_force[5in] * at(phi1, s=0.08) + range(phi2) * 1 kN", ["l1", "l2"], {"pipes": "5in"}),
])
def test_local_derivatives_equal_central_differences(design, hand, metric, names, sweep_args):
    r = local(design, hand, metric, names, **sweep_args)
    assert r["value"] == pytest.approx(r["expected"], rel=1e-12)
    for name in names:
        d = r["derivatives"][name]
        fd = _central(design, hand, r["metric"], metric, name, **sweep_args)
        assert abs(d - fd) <= 1e-6 * max(abs(d), abs(fd), 1e-3 * abs(r["value"])), (name, d, fd)


@pytest.mark.parametrize("metric, names, sweep_args, message", [
    ("min_time", ["l1"], {}, "min_time has no derivative: the value of an optimization"),
    ("reach", ["l1"], {"pipes": "5in"}, "reach has no derivative"),
    ("above=swing > 19 deg", ["l1"], {}, "a comparison"),
    ("t=min_time * 2", ["l1"], {}, "reads min_time, which has no derivative"),
    ("clamp_force", ["claw.point.0"], {"pipes": "5in"}, "touches two faces of the claw at once; a change of claw.point.0"),
    ("volume", ["l1"], {}, "is not a metric with a derivative"),
])
def test_local_refuses_metrics_without_a_derivative_in_one_line(design, metric, names, sweep_args, message):
    with pytest.raises(InputError, match=message) as e:
        local(design, "master", metric, names, **sweep_args)
    assert "\n" not in str(e.value)


def test_tolerance_samples_follow_their_distribution_and_seed(design):
    fields = hand_fields(design, "master")
    axes, X = tolerance_samples(fields, {"l1": 3e-4, "l3": 1e-4}, "normal", 20000, 5)
    _, Y = tolerance_samples(fields, {"l1": 3e-4, "l3": 1e-4}, "normal", 20000, 5)
    assert np.array_equal(X, Y)
    assert np.std(X[:, 0]) == pytest.approx(1e-4, rel=0.03) and np.mean(X[:, 0]) == pytest.approx(0.12, abs=3e-6)
    _, U = tolerance_samples(fields, {"l1": 3e-4}, "uniform", 20000, 5)
    assert np.all(np.abs(U[:, 0] - 0.12) <= 3e-4) and np.std(U[:, 0]) == pytest.approx(3e-4 / math.sqrt(3), rel=0.03)
    with pytest.raises(InputError, match="more than half"):
        tolerance_samples(fields, {"l1": 0.1}, "normal", 10, 0)


def test_tolerance_quantiles_and_failure_probability(design):
    r = tolerance_study(design, "master", {"l1": 2e-4, "l3": 1e-4}, ["swing"], "uniform", 400, 2,
                        constraints=["swing > 19.2"])
    y = np.asarray(r["columns"]["swing_deg"], dtype=float)
    q = r["metrics"]["swing_deg"]
    assert (q["q01"], q["q50"], q["q99"]) == tuple(np.quantile(y, [0.01, 0.5, 0.99]))
    f = r["failure"]
    assert f["failed"] == int(np.count_nonzero(~(y > 19.2)))
    assert f["low"] <= f["probability"] <= f["high"]
    again = tolerance_study(design, "master", {"l1": 2e-4, "l3": 1e-4}, ["swing"], "uniform", 400, 2,
                            constraints=["swing > 19.2"], workers=1)
    assert np.array_equal(again["columns"]["swing_deg"], r["columns"]["swing_deg"])


@pytest.mark.slow
def test_tolerance_on_a_distributed_cluster_gives_the_same_numbers(design):
    distributed = pytest.importorskip("distributed")
    args = (design, "master", {"l1": 2e-4, "l3": 1e-4}, ["swing", "min_transmission_angle"], "normal", 300, 11)
    local_run = tolerance_study(*args, constraints=["min_transmission_angle > 76.99"])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as c:
        remote = tolerance_study(*args, constraints=["min_transmission_angle > 76.99"], scheduler=c.scheduler_address)
    assert remote["metrics"] == local_run["metrics"] and remote["failure"] == local_run["failure"]


def test_hand_sensitivities_are_the_study_s_local_derivatives(design):
    h = design.hand("adjusting")
    got = h.sensitivities("swing", ["l1", "l2"])
    ref = local(design, "adjusting", "swing", ["l1", "l2"])["derivatives"]
    assert got == pytest.approx(ref, rel=1e-12)
    for name in ("l1", "l2"):
        fd = _central(design, "adjusting", "swing_deg", "swing", name)
        assert abs(got[name] - fd) <= 1e-6 * max(abs(fd), 1e-3)


def test_cli_local_takes_several_metrics_each_with_its_own_options(design, capsys):
    """--pipes goes to the metrics that read a clamping force only; the derivatives are local()'s."""
    import json

    from pipeclamp.cli import main

    code = main(["sensitivity", "master", "--local", "--vary", "l1", "--vary", "l2", "--metric", "clamp_force",
                 "--metric", "natural_frequency", "--metric", "r=max(abs(dphi1_ds))", "--pipes", "5in", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    got = {m["column"]: {d["field"]: d["value"] for d in m["derivatives"]} for m in out["metrics"]}
    assert list(got) == ["clamp_force_N", "natural_frequency_Hz", "r_rad_m"]
    assert got["natural_frequency_Hz"] == local(design, "master", "natural_frequency", ["l1", "l2"])["derivatives"]
    assert got["clamp_force_N"] == local(design, "master", "clamp_force", ["l1", "l2"], pipes="5in")["derivatives"]
