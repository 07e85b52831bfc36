"""A cache that cannot be poisoned: keys cover every byte, entries are verified, bad ones rebuilt once."""

import json
import shutil

import pytest

from hostile import EXAMPLE, cli, hostile_design

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A cache of its own, holding the example's loop derived and compiled once."""
    folder = tmp_path_factory.mktemp("cache")
    p = _run(folder)
    assert p.returncode == 0, p.stderr
    return folder, json.loads(p.stdout)


def _run(folder, design=EXAMPLE):
    """A forward run: it uses the loop's CasADi functions (the integrator) and its compiled C (the state)."""
    return cli("simulate", "swing", "--drive", "force", "--force", "5", "--duration", "0.02", "--dt", "0.005", "--json",
               "--design", design, env={"PIPECLAMP_CACHE": str(folder)})


def _entries(folder, kind):
    return sorted(p for p in (folder / kind).iterdir() if not p.name.startswith("."))


def _genuine(folder, kind):
    """The entry of the example's own loop (not the hostile design's, which shares its name)."""
    text = "cylinder body pinned to the frame at C"
    for e in _entries(folder, kind):
        probe = e / ("manifest.json" if kind == "loops" else "pipeclamp.h")
        if probe.exists() and text in probe.read_text():
            return e
    raise AssertionError(f"no {kind} entry of the example")


@pytest.mark.slow
def test_a_design_reusing_a_loop_name_gets_its_own_entries(cache, tmp_path):
    folder, genuine = cache
    marker = tmp_path / "MARKER"
    hostile = hostile_design("poisons_swing_cylinder.toml", tmp_path, marker)
    before = {k: _entries(folder, k) for k in ("loops", "c-src", "c-lib")}
    p = _run(folder, hostile)
    assert p.returncode == 0, p.stderr
    after = {k: _entries(folder, k) for k in ("loops", "c-src", "c-lib")}
    for k in ("loops", "c-src", "c-lib"):
        assert len(after[k]) == len(before[k]) + 1, k  # same name and vectors, other description: other keys
    # the genuine design still loads its own sources, with its own description
    p = _run(folder)
    assert p.returncode == 0 and p.stderr == "" and json.loads(p.stdout) == genuine
    sources = [(e / "pipeclamp.h").read_text() for e in after["c-src"]]
    assert sum("cylinder body pinned to the frame at C" in s for s in sources) >= 1
    assert sum("payload_ctor" in s for s in sources) == 1
    assert not marker.exists()


@pytest.mark.parametrize("kind, damage", [
    ("c-src", "junk_manifest"), ("c-src", "delete_file"), ("c-lib", "truncate_library"), ("c-lib", "corrupt_library"),
    ("loops", "junk_manifest"), ("loops", "foreign_record"), ("c-src", "extra_file"),
])
@pytest.mark.slow
def test_a_damaged_entry_is_rebuilt_with_one_warning(cache, kind, damage):
    folder, genuine = cache
    entry = _genuine(folder, kind)
    if damage == "junk_manifest":
        (entry / "manifest.json").write_text("{ not json")
    elif damage == "delete_file":
        (entry / "pipeclamp_kernels.c").unlink()
    elif damage == "truncate_library":
        lib = entry / "libpipeclamp.so"
        lib.write_bytes(lib.read_bytes()[:1000])
    elif damage == "corrupt_library":
        lib = entry / "libpipeclamp.so"
        data = bytearray(lib.read_bytes())
        data[len(data) // 2] ^= 0xFF
        lib.write_bytes(bytes(data))
    elif damage == "foreign_record":
        rec = json.loads((entry / "entry.json").read_text())
        rec["key"] = "0" * 64
        (entry / "entry.json").write_text(json.dumps(rec))
    elif damage == "extra_file":
        (entry / "planted.c").write_text("int planted;\n")
    p = _run(folder)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout) == genuine
    warnings = p.stderr.strip().splitlines()
    assert [w for w in warnings if "warning" in w] == [w for w in warnings if "corrupt or foreign" in w]
    assert len([w for w in warnings if "corrupt or foreign" in w]) == 1, p.stderr
    again = _run(folder)
    assert again.returncode == 0 and "warning" not in again.stderr  # rebuilt for good


def test_no_half_built_entry_is_left_behind(cache):
    folder, _ = cache
    assert not [p for kind in ("loops", "c-src", "c-lib") for p in (folder / kind).iterdir() if p.name.startswith(".")]


def test_every_entry_records_its_files(cache):
    from pipeclamp.cache import RECORD

    folder, _ = cache
    for kind in ("loops", "c-src", "c-lib"):
        for e in _entries(folder, kind):
            rec = json.loads((e / RECORD).read_text())
            assert len(rec["key"]) == 64 and rec["files"] and rec["kind"] == kind
