"""A sweep on a dask.distributed cluster (two worker processes, started here) gives the local run's rows."""

import numpy as np
import pytest

from pipeclamp.study.sweep import plan, sweep

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=50) as c:
        yield c


@pytest.mark.parametrize("sample", ["grid", "lhs"])
@pytest.mark.slow
def test_a_distributed_run_equals_the_local_run(cluster, design, sample):
    if sample == "grid":
        p = plan(design, "master", ["l1=0.05:0.14:7", "l2=0.18:0.22:5", "m_rod=4:6:3"],
                 metrics=["swing", "min_transmission_angle", "peak_force", "natural_frequency", "clamp_force", "reach"],
                 pipes="5in", constraints=["swing >= 18"], dt=5e-3)
    else:
        p = plan(design, "adjusting", ["l1=0.12:0.16", "cylinder.bore=0.04:0.06"], "lhs", 60, seed=7,
                 metrics=["swing", "natural_frequency"])
    local = sweep(p, chunk=23)
    remote = sweep(p, scheduler=cluster.scheduler_address, chunk=23)
    assert list(remote) == list(local)
    for k, v in local.items():
        if v.dtype.kind == "f":
            assert np.array_equal(remote[k], v, equal_nan=True), k
        else:
            assert np.array_equal(remote[k], v), k
    assert np.sum(local["assembles"]) > 0


def test_the_command_line_on_the_cluster(cluster, tmp_path, capsys):
    from pipeclamp.cli import main
    from pipeclamp.study.results import read

    args = ["sweep", "--hand", "positioning", "--vary", "l1=0.08:0.12:5", "--vary", "cylinder.bore=0.05:0.07:3",
            "--metric", "swing", "--metric", "natural_frequency", "--quiet"]
    a, b = tmp_path / "local.parquet", tmp_path / "remote.parquet"
    assert main([*args, "--out", str(a)]) == 0
    assert main([*args, "--out", str(b), "--scheduler", cluster.scheduler_address]) == 0
    ca, ma = read(a)
    cb, mb = read(b)
    assert all(np.array_equal(ca[k], cb[k], equal_nan=ca[k].dtype.kind == "f") for k in ca)
    assert ma["arguments"] == mb["arguments"][: len(ma["arguments"])]
