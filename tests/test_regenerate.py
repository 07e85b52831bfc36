"""Regeneration costs what a change costs: what each derived artifact is keyed by, where it comes from,
and that a derive from cached artifacts writes the bytes of a fresh derivation."""

import filecmp
import json
import subprocess
import sys

import pytest

from conftest import ROOT

MASTER_L1 = ("l1 = 0.120", "l1 = 0.121")
MASTER_ANGLES = (("p1_start = 85.649 ", "p1_start = 85.538 "), ("p2_start = -17.354 ", "p2_start = -17.648 "))


def _edited(tmp_path, *pairs, name="edited.toml"):
    text = (ROOT / "src/pipeclamp/data/reference.toml").read_text()
    for old, new in pairs:
        assert old in text
        text = text.replace(old, new, 1)
    p = tmp_path / name
    p.write_text(text)
    return p


def _derive(out, design=None, *extra, env=None):
    cmd = [sys.executable, "-m", "pipeclamp_derive", "all", "--out", str(out), *extra]
    if design is not None:
        cmd += ["--design", str(design)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    return p


def _files(root):
    return sorted(p.relative_to(root) for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts)


def test_a_loop_types_key_is_its_description_not_a_designs_numbers(design, tmp_path):
    from pipeclamp.design import load_design
    from pipeclamp_derive.artifacts import loop_key, paper_key

    other = load_design(_edited(tmp_path, MASTER_L1, *MASTER_ANGLES, ("m1 = 8.0", "m1 = 9.5")))
    assert loop_key(other.hand("master").loop) == loop_key(design.hand("master").loop)
    assert loop_key(design.hand("master").loop) != loop_key(design.hand("adjusting").loop)
    assert paper_key() == paper_key()
    from pipeclamp.loop import parse_loop

    eq1 = design.hand("master").loop
    table = json.loads(eq1.source)
    assert loop_key(parse_loop("eq1", table)) == loop_key(eq1)
    table["description"] = table.get("description", "") + " (reworded)"  # its prose goes into the code
    assert loop_key(parse_loop("eq1", table)) != loop_key(eq1)


def test_built_in_loops_come_from_the_packaged_tree_not_a_derivation(design, tmp_path, monkeypatch):
    """With the packaged artifacts current (the drift test keeps them so), a built-in loop type's
    artifact is copied from them: no SymPy runs for it, whatever the design."""
    import pipeclamp_derive.generate as G
    from pipeclamp_derive.artifacts import LOOP_FILE, _build_loop, entry_files, loop_key

    def refuse(*a, **k):
        raise AssertionError("a built-in loop type was derived again")

    monkeypatch.setattr(G, "write_loop_functions", refuse)
    spec = design.hand("adjusting").loop
    _build_loop(spec, loop_key(spec), tmp_path)
    entry = json.loads((tmp_path / LOOP_FILE).read_text())
    packaged = json.loads((ROOT / "generated" / "manifest.json").read_text())["loops"][spec.name]
    assert packaged.pop("key") == loop_key(spec) and entry == packaged
    for rel in entry_files(entry):
        assert (tmp_path / rel).read_bytes() == (ROOT / "generated" / rel).read_bytes(), rel


@pytest.mark.slow
def test_a_derive_with_nothing_to_do_says_so_in_one_line(tmp_path):
    out = tmp_path / "g"
    _derive(out)
    before = {f: (out / f).stat().st_mtime_ns for f in _files(out)}
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "derive", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0 and p.stderr == ""
    assert p.stdout.count("\n") == 1 and "up to date" in p.stdout and "nothing to derive" in p.stdout
    assert {f: (out / f).stat().st_mtime_ns for f in _files(out)} == before


@pytest.mark.slow
def test_a_number_change_from_cached_artifacts_equals_a_fresh_derivation(tmp_path):
    """The l1 of one hand changed: a derive from the cache (as a user runs it after an edit) writes
    exactly what a derivation from nothing writes for the same design."""
    design = _edited(tmp_path, MASTER_L1, *MASTER_ANGLES)
    warm, fresh = tmp_path / "warm", tmp_path / "fresh"
    _derive(warm, design)
    _derive(fresh, design, "--fresh")
    assert _files(warm) == _files(fresh)
    drift = [str(f) for f in _files(warm) if not filecmp.cmp(warm / f, fresh / f, shallow=False)]
    assert drift == []
    # and the numbers did change where they should: the hand's function, not the loop types'
    committed = ROOT / "generated"
    changed = {str(f) for f in _files(warm) if not filecmp.cmp(warm / f, committed / f, shallow=False)}
    assert "casadi/master_full.casadi" in changed and "c/pipeclamp_kernels_hands.c" in changed
    assert not {f for f in changed if f.startswith("casadi/eq")} and "c/pipeclamp_kernels.c" not in changed


@pytest.mark.slow
def test_a_damaged_artifact_is_derived_again_with_one_warning(tmp_path):
    """A loop type of a design's own: derived once into the cache; its entry damaged, the next derive
    says so once (not once per process), derives it again and writes the same tree."""
    import os

    env = {**os.environ, "PIPECLAMP_CACHE": str(tmp_path / "cache"), "PIPECLAMP_CACHE_KEY_FILE": str(tmp_path / "key")}
    design = ROOT / "examples" / "swing_cylinder.toml"
    first, second = tmp_path / "a", tmp_path / "b"
    _derive(first, design, env=env)
    entries = [p for p in (tmp_path / "cache" / "derive-loop").iterdir() if not p.name.startswith(("eq1-", "eq3-", "."))]
    assert len(entries) == 1  # the design's own loop type, and it alone, was derived
    state = next(entries[0].glob("casadi/*_state.casadi"))
    state.write_text(state.read_text()[:100])
    p = _derive(second, design, env=env)
    warnings = [line for line in p.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "corrupt or foreign" in warnings[0], p.stderr
    assert [f for f in _files(first) if not filecmp.cmp(first / f, second / f, shallow=False)] == []
