"""Shared fixtures. Custom loop types are derived into a per-session cache folder.

Speed (issue 18): a test that takes a second or more (itself or through a fixture only such tests use)
is marked ``slow``; ``python -m pytest -m "not slow"`` is the quick subset, in which every test file
keeps a test and every module of pipeclamp is exercised.
The whole suite runs on every core (pytest-xdist: ``-n auto --dist loadgroup`` in pyproject.toml).
Workers share the run's cache folder (entries are built atomically); while they start, the
controller builds in it what nearly every worker needs first (the packaged C library, the example's
loop type), so that the workers do not build it each. A test file with module-scoped fixtures (a
compiled library, FMUs, a Dask cluster) runs in one worker, so they are built once; so do the
notebooks (one Jupyter kernel at a time). ``-n 0`` runs everything in this process (e.g. to debug).
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

#: The run's cache folder, made here unless given: inherited by xdist's workers (started after this),
#: removed at the end by the process that made it.
_OWN_CACHE = None
if not os.environ.get("PIPECLAMP_CACHE"):
    _OWN_CACHE = tempfile.mkdtemp(prefix="pipeclamp-cache-")
    os.environ["PIPECLAMP_CACHE"] = _OWN_CACHE

import pipeclamp  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_TEXT = pipeclamp.design.reference_design_text()

#: Command lines whose first run fills the cache with what most test files use (run at once, then cached).
WARM_UP = (
    ["eval", "master", "--s", "0.22", "--sdot", "0.013", "--json"],  # the packaged C library
    ["eval", "swing", "--s", "0.3", "--json", "--design", str(ROOT / "examples" / "swing_cylinder.toml")],  # a loop of a design's own
)
#: The file the warm-up writes when it is done, named to the workers in the environment.
WARM_UP_ENV = "PIPECLAMP_TEST_WARM_UP"
_WARM_UP_SCRIPT = """
import json, subprocess, sys
try:
    procs = [subprocess.Popen([sys.executable, "-m", "pipeclamp.cli", *a], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL) for a in json.loads(sys.argv[2])]
    for p in procs:
        try:
            p.wait(timeout=240)
        except subprocess.TimeoutExpired:
            p.kill()
finally:
    open(sys.argv[1], "w").close()
"""


def _xdist_controller(config) -> bool:
    return (not hasattr(config, "workerinput") and getattr(config.option, "dist", "no") != "no"
            and bool(getattr(config.option, "numprocesses", 0)) and not config.option.collectonly)


def pytest_sessionstart(session):
    """In xdist's controller, before the workers start: warm the shared cache in the background while the
    workers start and collect; each waits for it before its first test (fixture ``_warm_cache``). A failure
    here is left to the tests that need what failed (they report it)."""
    if not _xdist_controller(session.config):
        return
    import json

    done = Path(tempfile.mkdtemp(prefix="pipeclamp-warm-up-")) / "done"
    os.environ[WARM_UP_ENV] = str(done)  # inherited by the workers, which xdist starts after this hook
    session.config._pipeclamp_warm_up = subprocess.Popen([sys.executable, "-c", _WARM_UP_SCRIPT, str(done), json.dumps(WARM_UP)])


@pytest.fixture(scope="session", autouse=True)
def _warm_cache():
    done = os.environ.get(WARM_UP_ENV)
    if done:
        deadline = time.monotonic() + 300
        while not os.path.exists(done) and time.monotonic() < deadline:
            time.sleep(0.05)


def pytest_collection_modifyitems(config, items):
    """Under ``--dist loadgroup``: the tests of a file with a module-scoped fixture of its own share a worker
    (the fixture is then set up once), and so do the notebooks; other tests go wherever a worker is free."""
    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue
        module = item.nodeid.split("::")[0]
        defs = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {})
        shared = any(d[-1].scope == "module" and d[-1].baseid.split("::")[0] == module for d in defs.values() if d)
        if shared or module.endswith("test_notebooks.py"):
            item.add_marker(pytest.mark.xdist_group(module))


def pytest_unconfigure(config):
    if hasattr(config, "workerinput"):
        return
    warm_up = getattr(config, "_pipeclamp_warm_up", None)
    if warm_up is not None:
        warm_up.wait()
        shutil.rmtree(Path(os.environ.pop(WARM_UP_ENV)).parent, ignore_errors=True)
    if _OWN_CACHE:
        shutil.rmtree(_OWN_CACHE, ignore_errors=True)


@pytest.fixture(scope="session")
def design():
    return pipeclamp.load_design()


@pytest.fixture(scope="session", params=["master", "positioning", "adjusting"])
def hand(request, design):
    return design.hand(request.param)


def slow_after(n: int, cases: list[tuple]) -> list:
    """Parametrize cases of one kind (tuples of the arguments), each a command line run in a process of its
    own: the first ``n`` stay in the quick subset, the others are marked slow (the whole suite runs them all)."""
    return [c if i < n else pytest.param(*c, marks=pytest.mark.slow) for i, c in enumerate(cases)]


def replace_in_reference(old: str, new: str) -> str:
    """The reference design text with one exact line fragment replaced (it must occur once)."""
    assert REFERENCE_TEXT.count(old) == 1, old
    return REFERENCE_TEXT.replace(old, new)


def without_claw(text: str, hand: str) -> str:
    """A design text without the claw table and pipe_center of ``hand`` (for loops in other frames)."""
    out, section = [], None
    for line in text.splitlines(keepends=True):
        if line.startswith("["):
            section = line.split("]")[0].strip("[")
        if section == f"hands.{hand}.claw" or (section == f"hands.{hand}" and line.startswith("pipe_center")):
            continue
        out.append(line)
    return "".join(out)


def start_angles_deg(loop, geometry, s0, branch):
    """Start angles (deg) of a loop at s0 on a branch, from the plain numpy solution."""
    import math

    import numpy as np

    sol = pipeclamp.design.BUILTIN_LOOPS[loop].solve(np.array([s0]), geometry, branch)
    return math.degrees(float(sol.p1[0])), math.degrees(float(sol.p2[0]))


def single_hand_design(loop="eq1", geometry=None, stroke=(0.2, 0.2416), start=None, branch=1, name="h", mech=None):
    """TOML text of a design with one hand; start angles computed on ``branch`` unless given."""
    geometry = geometry or {"l1": 0.12, "l2": 0.2, "l3": 0.06}
    if start is None:
        start = start_angles_deg(loop, geometry, stroke[0], branch)
    m = {"m1": 8.0, "c1": 0.1, "J1": 0.12, "m2": 1.5, "J2": 0.0055, "m_rod": 5.0}
    m.update(mech or {})
    geo = "\n".join(f"{k} = {v!r}" for k, v in geometry.items())
    mech_text = "\n".join(f"{k} = {v!r}" for k, v in m.items())
    return f"""
[hydraulics]
supply_pressure = 16.0e6
return_pressure = 0.0

[friction]
static = 0.5
dynamic = 0.3
stiction_velocity = 1.0e-3

[hands.{name}]
loop = "{loop}"
{geo}
stroke = [{stroke[0]!r}, {stroke[1]!r}]
p1_start = {start[0]!r}
p2_start = {start[1]!r}
{mech_text}
pin_radius = {{ pivot = 0.015, arm_coupler = 0.012, coupler_rod = 0.012 }}
cylinder = {{ bore = 0.100, rod = 0.045 }}
"""
