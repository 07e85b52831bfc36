"""Derived artifacts: what SymPy derives, once for exactly what goes into it.

Regenerating after a change costs what the change costs. A design's numbers never enter a
symbolic derivation: they enter only the specialized functions (:mod:`.specialize`, CasADi alone)
and the files that carry them. What SymPy derives depends on a loop type or on nothing of a design:

* a loop type's artifact (:func:`loop_artifact`): its state function and the functions cut from it,
  the multibody model, the hydraulic drive, the sweep program, the template of its specialized
  functions and the planner's coefficients (``casadi/<loop>_*.casadi``), and their manifest entry
  (``loop.json``). Its key: the loop's whole description, the derivation's sources, the SymPy and
  CasADi versions;
* the paper check (:func:`paper_artifact`): every finding that does not depend on a design, with
  slots for the design's sentences (``paper_check.json``, ``casadi/paper_force.casadi``; see
  :mod:`.paper_notes`). Its key: the built-in loop types, the derivation's sources, the versions.

Both kinds live in the verified cache (:mod:`pipeclamp.cache`: kinds ``derive-loop`` and
``derive-paper``). The generated tree that ships in the package holds the artifacts of the
built-in loop types and of the paper check, their keys recorded beside them (the manifest's
``loops.<loop>.key``, ``paper_check.json``'s ``key``): an entry missing from the cache is copied from
there when the key matches, so the built-in loops are never derived again for a user's design.
Entries still missing are derived in parallel processes (one per core).
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from importlib.metadata import version
from multiprocessing import get_context
from pathlib import Path

import casadi as ca

from pipeclamp.cache import derive_fingerprint, key_of
from pipeclamp.cache import entry as cache_entry
from pipeclamp.design import BUILTIN_LOOPS
from pipeclamp.errors import GeneratedCodeError
from pipeclamp.loop import LoopSpec

LOOP_KIND = "derive-loop"
PAPER_KIND = "derive-paper"
LOOP_FILE = "loop.json"
PAPER_FILE = "paper_check.json"
PAPER_FORCE = "casadi/paper_force.casadi"


@lru_cache(maxsize=None)
def tool_versions() -> tuple[str, str]:
    """The SymPy and CasADi versions (from the installed metadata: SymPy is not imported)."""
    return version("sympy"), version("casadi")


def loop_key(spec: LoopSpec) -> str:
    """The key of a loop type's artifact: its whole description, the derivation, the versions."""
    return key_of(LOOP_KIND, spec.name, spec.source, derive_fingerprint(), *tool_versions())


def paper_key() -> str:
    """The key of the paper check: the built-in loop types it derives, the derivation, the versions."""
    loops = BUILTIN_LOOPS
    return key_of(PAPER_KIND, *[x for n in sorted(loops) for x in (n, loops[n].source)], derive_fingerprint(),
                  *tool_versions())


class FolderWriter:
    """Writes files under a folder (the part of :class:`pipeclamp.outdir.OutputFolder` the derivation uses)."""

    def __init__(self, folder: Path):
        self.path = Path(folder)
        self.written: set[str] = set()

    def write(self, rel: str, data: bytes) -> Path:
        if rel in self.written:
            raise ValueError(f"{rel} written twice: two derived functions share a name")
        target = self.path / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
        self.written.add(rel)
        return target


def entry_files(entry) -> list[str]:
    """Every ``file`` a manifest entry names (its functions' files), in order of appearance."""
    out = []
    if isinstance(entry, dict):
        for k, v in entry.items():
            if k == "file" and isinstance(v, str):
                out.append(v)
            else:
                out += entry_files(v)
    elif isinstance(entry, list):
        for v in entry:
            out += entry_files(v)
    return out


def _dump(data, sort_keys: bool = True) -> bytes:
    return (json.dumps(data, indent=2, sort_keys=sort_keys) + "\n").encode()


#: Whether artifacts come from the cache and the packaged tree (see :func:`derive_fresh`).
_REUSE = True


def derive_fresh() -> None:
    """From now on (in this process) derive every artifact anew: none from the cache or the packaged
    tree, none kept (they are built in a private temporary cache). What the test that compares
    ``generated/`` with a fresh derivation uses."""
    import atexit
    import shutil
    import tempfile

    global _REUSE
    _REUSE = False
    tmp = tempfile.mkdtemp(prefix="pipeclamp-fresh-")
    atexit.register(shutil.rmtree, tmp, True)
    os.environ["PIPECLAMP_CACHE"] = tmp


def _packaged() -> Path:
    from pipeclamp.functions import packaged_dir

    return packaged_dir()


def _copy_packaged(files, tmp: Path) -> bool:
    """Copy ``files`` (relative paths) of the packaged generated tree into ``tmp``; False if one is
    missing (or artifacts are derived fresh)."""
    if not _REUSE:
        return False
    root = _packaged()
    try:
        blobs = {rel: (root / rel).read_bytes() for rel in files}
    except OSError:
        return False
    w = FolderWriter(tmp)
    for rel, data in blobs.items():
        w.write(rel, data)
    return True


# --------------------------------------------------------------------------------------
# A loop type
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LoopArtifact:
    """A loop type's derived functions in a (verified) folder, and their manifest entry."""

    spec: LoopSpec
    folder: Path
    key: str

    @property
    def entry(self) -> dict:
        return _read_json(self.folder / LOOP_FILE)

    def function(self, rel: str) -> ca.Function:
        return _load_function(self.folder / rel)

    def role(self, *path: str) -> ca.Function:
        """The function the entry names at ``path`` (``("roles", "state")``, ``("drive", "rhs")``, ...)."""
        e = self.entry
        for p in path:
            e = e[p]
        return self.function(e["file"])


def _build_loop(spec: LoopSpec, key: str, tmp: Path) -> None:
    if spec.name in BUILTIN_LOOPS and BUILTIN_LOOPS[spec.name].source == spec.source:
        manifest = _read_json(_packaged() / "manifest.json", missing={})
        packaged = dict(manifest.get("loops", {}).get(spec.name) or {})
        if packaged.pop("key", None) == key and _copy_packaged(entry_files(packaged), tmp):
            FolderWriter(tmp).write(LOOP_FILE, _dump(packaged))
            return
    from .generate import write_loop_functions

    w = FolderWriter(tmp)
    w.write(LOOP_FILE, _dump(write_loop_functions(spec, w)))


def loop_artifact(spec: LoopSpec) -> LoopArtifact:
    """The artifact of ``spec``: from the cache, else the packaged tree, else derived now."""
    return ensure([spec], paper=False)[0][spec.name]


# --------------------------------------------------------------------------------------
# The paper check
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PaperArtifact:
    """The design-independent findings of the paper check, and what the design's notes need."""

    folder: Path
    key: str

    @property
    def data(self) -> dict:
        return _read_json(self.folder / PAPER_FILE)

    def hooks(self):
        """The :class:`.paper_notes.DesignHooks` (None where the check found no frame)."""
        from .paper_notes import DesignHooks

        h = self.data.get("hooks")
        if h is None:
            return None
        return DesignHooks(float(h["eps"]), float(h["c"]), bool(h["sign_pos"]), _load_function(self.folder / PAPER_FORCE))


def paper_payload(key: str) -> tuple[dict, ca.Function | None]:
    """The paper check's findings (design slots left open), hooks and key; and the force function."""
    from .paper_check import check_all_symbolic

    findings, hooks = check_all_symbolic()
    data = {"key": key, "equations": [f.as_dict() for f in findings],
            "hooks": None if hooks is None else {"eps": hooks.eps, "c": hooks.c, "sign_pos": hooks.sign_pos}}
    return data, None if hooks is None else hooks.force_paper


def _build_paper(key: str, tmp: Path) -> None:
    packaged = _read_json(_packaged() / PAPER_FILE, missing={})
    files = [PAPER_FILE] + ([PAPER_FORCE] if packaged.get("hooks") else [])
    if packaged.get("key") == key and _copy_packaged(files, tmp):
        return
    write_paper(tmp, key)


def write_paper(out, key: str) -> None:
    """Derive the paper check into ``out`` (a folder or an object with ``write(rel, data)``)."""
    data, force = paper_payload(key)
    w = FolderWriter(out) if isinstance(out, (str, Path)) else out
    if force is not None:
        w.write(PAPER_FORCE, force.serialize().encode())
    w.write(PAPER_FILE, _dump(data, sort_keys=False))  # the findings' fields in their reading order


# --------------------------------------------------------------------------------------
# Getting them, in parallel where several are missing
# --------------------------------------------------------------------------------------
class _Missing(Exception):
    """Raised inside a cache build to learn that an entry is missing, without building it."""


def _missing(tmp: Path) -> None:
    raise _Missing


def _job(kind: str, name: str, source: str | None, reuse: bool) -> tuple[str, str, str, object]:
    """(kind, name, key, build) of an artifact: ``source`` is the loop type's description (JSON), None
    for the paper check."""
    global _REUSE
    _REUSE = reuse
    if kind == PAPER_KIND:
        key = paper_key()
        return kind, name, key, lambda tmp: _build_paper(key, tmp)
    from pipeclamp.loop import parse_loop

    spec = parse_loop(name, json.loads(source))
    key = loop_key(spec)
    return kind, name, key, lambda tmp: _build_loop(spec, key, tmp)


def _derive_one(kind: str, name: str, source: str | None, reuse: bool, warned: frozenset = frozenset()) -> None:
    """Build one artifact into the cache (in a worker process: SymPy stays out of the caller's);
    ``warned``: the warnings the caller has printed already (a damaged entry is reported once)."""
    from pipeclamp import cache

    cache._warned.update(warned)
    kind, name, key, build = _job(kind, name, source, reuse)
    cache_entry(kind, name, key, build)


def ensure(specs, paper: bool = True) -> tuple[dict[str, LoopArtifact], PaperArtifact | None]:
    """The artifacts of the loop types ``specs`` (and of the paper check). Those the cache lacks are
    derived in worker processes, in parallel where there are several, so that the calling process
    never imports SymPy (the runtime's commands call this)."""
    jobs = [(LOOP_KIND, spec.name, spec.source) for spec in specs] + ([(PAPER_KIND, "paper", None)] if paper else [])
    keys = [loop_key(spec) for spec in specs] + ([paper_key()] if paper else [])
    folders: dict[int, Path] = {}
    todo = []
    for i, ((kind, name, _), key) in enumerate(zip(jobs, keys)):
        try:
            folders[i] = cache_entry(kind, name, key, _missing)
        except _Missing:
            todo.append(i)
    if todo:
        from pipeclamp import cache

        # the slowest first (the paper check, then the loop types)
        order = sorted(todo, key=lambda i: jobs[i][0] != PAPER_KIND)
        workers = min(len(order), os.cpu_count() or 1)
        warned = frozenset(cache._warned)
        # spawn: a fresh interpreter (the caller may run threads: a progress line, a compiler pool)
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            for fut in [pool.submit(_derive_one, *jobs[i], _REUSE, warned) for i in order]:
                fut.result()  # a worker's error is the caller's
        for i in order:  # the entry is the one this process verifies, with this process's key
            try:
                folders[i] = cache_entry(jobs[i][0], jobs[i][1], keys[i], _missing)
            except _Missing:
                raise GeneratedCodeError(f"the derived artifact {jobs[i][0]}/{jobs[i][1]} was built but does not verify") from None
    loops = {spec.name: LoopArtifact(spec, folders[i], keys[i]) for i, spec in enumerate(specs)}
    pa = PaperArtifact(folders[len(specs)], keys[-1]) if paper else None
    return loops, pa


BLOB = "blob"


def cached_blob(kind: str, name: str, key: str) -> bytes | None:
    """The bytes kept in the verified cache entry ``kind``/``name`` for ``key``, or None (nothing built)."""
    try:
        return (cache_entry(kind, name, key, _missing) / BLOB).read_bytes()
    except (_Missing, OSError):
        return None


def store_blob(kind: str, name: str, key: str, data: bytes) -> None:
    """Keep ``data`` in the verified cache entry ``kind``/``name`` for ``key``."""
    cache_entry(kind, name, key, lambda tmp: (tmp / BLOB).write_bytes(data))


# --------------------------------------------------------------------------------------
def _read_json(path: Path, missing=None):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        if missing is not None:
            return missing
        raise GeneratedCodeError(f"derived artifact {path} is missing") from None
    except (OSError, ValueError) as exc:
        if missing is not None:
            return missing
        raise GeneratedCodeError(f"derived artifact {path} cannot be read ({exc})") from None


_FUNCTIONS: dict = {}


def _load_function(path: Path) -> ca.Function:
    """A serialized CasADi function of an artifact (kept per path and content for the process)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise GeneratedCodeError(f"derived function {path} cannot be read ({exc.strerror or exc})") from None
    key = (str(path), text)
    if key not in _FUNCTIONS:
        try:
            _FUNCTIONS[key] = ca.Function.deserialize(text)
        except Exception as exc:  # noqa: BLE001 - CasADi raises RuntimeError with long text
            raise GeneratedCodeError(f"derived function {path} cannot be loaded: {str(exc).splitlines()[0]}") from None
    return _FUNCTIONS[key]
