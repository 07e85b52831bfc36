"""The committed generated/ tree is exactly what the derivation writes, and the runtime needs no SymPy."""

import filecmp
import subprocess
import sys

import pytest

from conftest import ROOT


def _files(root):
    return sorted(p.relative_to(root) for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts)


def _derive(out, *extra):
    p = subprocess.run([sys.executable, "-m", "pipeclamp_derive", "all", "--out", str(out), *extra],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


def _drift(a, b):
    assert _files(a) == _files(b)
    return [str(f) for f in _files(a) if not filecmp.cmp(a / f, b / f, shallow=False)]


@pytest.mark.slow
def test_regenerating_changes_nothing(tmp_path):
    """A fresh derivation (nothing from the cache or the packaged artifacts) writes generated/ exactly."""
    out = tmp_path / "generated"
    _derive(out, "--fresh")
    drift = _drift(out, ROOT / "generated")
    assert drift == [], f"generated/ is stale, run `pipeclamp derive`: {drift}"


@pytest.mark.slow
def test_warm_derive_equals_the_fresh_one(tmp_path):
    """From the cache or the packaged artifacts, derive writes the bytes of a fresh derivation (the
    committed tree is one, see above); a second run finds nothing to do and says so."""
    out = tmp_path / "generated"
    _derive(out)
    assert _drift(out, ROOT / "generated") == []
    said = _derive(out)
    assert said.count("\n") == 1 and "up to date" in said
    (out / "equations.md").write_text("edited\n")  # a file changed since: derive again
    assert "up to date" not in _derive(out)
    assert _drift(out, ROOT / "generated") == []


@pytest.mark.slow
def test_generation_is_deterministic(tmp_path):
    from pipeclamp.design import BUILTIN_LOOPS
    from pipeclamp_derive.artifacts import FolderWriter
    from pipeclamp_derive.generate import write_loop_functions

    a, b = FolderWriter(tmp_path / "a"), FolderWriter(tmp_path / "b")
    assert write_loop_functions(BUILTIN_LOOPS["eq3"], a) == write_loop_functions(BUILTIN_LOOPS["eq3"], b)
    assert a.written == b.written
    for rel in a.written:
        assert (a.path / rel).read_bytes() == (b.path / rel).read_bytes(), rel


def test_runtime_never_imports_sympy():
    code = (
        "import sys, pipeclamp, numpy as np\n"
        "d = pipeclamp.load_design()\n"
        "[h.state(np.linspace(*h.stroke, 5), sdot=0.01) for h in d]\n"
        "from pipeclamp import cli, table1\n"
        "assert 'sympy' not in sys.modules, 'sympy imported'\n"
        "assert 'pipeclamp_derive' not in sys.modules\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


def test_manifest_documents_every_input(design):
    import json

    m = json.loads((ROOT / "generated" / "manifest.json").read_text())
    entry = m["loops"]["eq1"]
    assert [i["name"] for i in entry["inputs"]] == ["s", "sdot", "sddot", "moment", "params"]
    assert [p["name"] for p in entry["params"]] == ["l1", "l2", "l3", "branch", "phi1_ref", "phi2_ref", "J1", "m_rod"]
    assert all(p["unit"] for p in entry["params"] if p["name"] != "branch")
    assert entry["digest"] == design.hand("master").loop.digest


def test_role_functions_agree_with_state(design):
    import numpy as np

    from pipeclamp.functions import loop_functions
    from pipeclamp.params import parameter_vector

    h = design.hand("adjusting")
    fns = loop_functions(h.loop)
    p = parameter_vector(h, fns.params)
    s = np.linspace(*h.stroke, 9).reshape(1, -1)
    full = fns.state(s=s, sdot=0.05, sddot=-0.2, moment=1.0, params=p)
    pos = fns.role("position")(s=s, params=p)
    vel = fns.role("velocity")(s=s, sdot=0.05, params=p)
    acc = fns.role("acceleration")(s=s, sdot=0.05, sddot=-0.2, params=p)
    ratio = fns.role("ratio")(s=s, params=p)
    force = fns.role("force")(s=s, sdot=0.05, sddot=-0.2, moment=1.0, params=p)
    for part in (pos, vel, acc, ratio, force):
        for k, v in part.items():
            np.testing.assert_array_equal(np.asarray(v), np.asarray(full[k]), err_msg=k)
    import pytest

    from pipeclamp.errors import GeneratedCodeError

    with pytest.raises(GeneratedCodeError, match="no generated function 'jerk'"):
        fns.role("jerk")


@pytest.mark.slow
def test_arrays_equal_the_sympy_path(design):
    """hand.state on arrays against the SymPy derivation evaluated with numpy, to 1e-12 relative."""
    import numpy as np

    from pipeclamp.functions import loop_functions
    from pipeclamp.params import parameter_vector
    from pipeclamp_derive.state_program import loop_program

    for h in design:
        prog = loop_program(h.loop)
        run = prog.evaluator()
        s = np.linspace(*h.stroke, 1001)
        v, a, m = 0.04 * np.sin(9 * s), 0.3 * np.cos(5 * s), 2.0 + 0 * s
        ref = run(s, v, a, m, *parameter_vector(h, loop_functions(h.loop).params))
        st = h.state(s, v, a, m)
        for name in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper"):
            r = np.asarray(ref[name])
            np.testing.assert_allclose(getattr(st, name), r, rtol=1e-12, atol=1e-12 * np.max(np.abs(r)), err_msg=name)
