"""Compiled evaluation: a hand's generated C library, loaded through ctypes.

``hand.state`` runs here when a C compiler is available (the default backend):

* the C sources of the reference design ship in ``pipeclamp.generated/c``: its
  hands' specialized functions, and the parametric functions of the built-in
  loop types, which serve every other hand of those types (one library for any
  geometry, as a design sweep wants);
* the parametric C of a loop type that a design defines itself is generated on
  first use by ``python -m pipeclamp_derive codegen-loop`` in a separate process
  (this runtime never imports SymPy) into a cache entry (:mod:`pipeclamp.cache`)
  whose key covers the loop's whole description and the derivation's sources;
* they are compiled once with the system compiler (``$CC``, default ``cc``,
  ``-std=c99 -O2 -fno-math-errno``, the sweep's AVX2 dispatch) into a shared library kept in a cache entry keyed by every
  source byte, the compiler and the flags, and verified before it is loaded;
* ctypes releases the GIL during a call, so long arrays are split over the
  machine's cores.

``PIPECLAMP_BACKEND=casadi`` selects CasADi's virtual machine instead (as does a
machine without a C compiler, with one warning).
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .cache import derive_fingerprint, key_of, warn
from .cache import entry as cache_entry
from .errors import GeneratedCodeError, InputError, shown
from .functions import casadi_version, packaged_dir
from .params import parameter_keys, parameter_vector
from .progress import working

#: The outputs of ``pipeclamp_<hand>_eval_full``, in order.
FULL_OUTPUTS = ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper", "dphi1_ds", "d2phi1_ds2")
#: The return codes of the C API (pipeclamp.h).
E_NOT_FINITE, E_STROKE, E_NO_CLOSURE, E_PARAM, E_RANGE = -1, -2, -3, -4, -5
#: The C sources of a generated folder, in link order (those present are compiled).
SOURCES = ("pipeclamp.c", "pipeclamp_planner.c", "pipeclamp_drive.c", "pipeclamp_sweep.c", "pipeclamp_kernels.c",
           "pipeclamp_kernels_hands.c")
#: Its headers (those present are read).
HEADERS = ("pipeclamp.h", "pipeclamp_drive.h", "pipeclamp_sweep.h", "pipeclamp_kernels.h", "pipeclamp_kernels_hands.h")
#: Arrays at least this long are split over the cores.
PARALLEL_MIN = 200_000

_dbl = ctypes.c_double
_pdbl = ctypes.POINTER(ctypes.c_double)
_size = ctypes.c_size_t
_lock = threading.Lock()
_libraries: dict[str, ctypes.CDLL] = {}
_hands: dict[str, "CompiledHand | None"] = {}


class CompiledHand:
    """The C entry points of one hand: its specialized functions, or its loop type's parametric ones.

    The parametric functions do not know the stroke, so here it is checked before
    they are called.
    """

    def __init__(self, lib: ctypes.CDLL, hand, path: Path, params: list[dict] | None = None):
        self.name = hand.name
        self.path = path
        self.lib = lib
        self.parametric = params is not None
        self._stroke = hand.stroke
        if params is None:
            prefix, lead = f"pipeclamp_{hand.name}_eval", []
            self._lead = ()
        else:
            prefix, lead = f"pipeclamp_{hand.loop.name}_eval_parametric", [_pdbl]
            self._params = (_dbl * len(params))(*parameter_vector(hand, parameter_keys(params)))
            self._lead = (self._params,)
        self._full = getattr(lib, f"{prefix}_full")
        self._full.argtypes = lead + [_dbl, _dbl, _dbl, _dbl, _pdbl]
        self._full.restype = ctypes.c_int
        self._n = getattr(lib, f"{prefix}_n")
        self._n.argtypes = lead + [_size, _pdbl, _size, _pdbl, _size, _pdbl, _size, _pdbl, _size, _pdbl, _size,
                                   ctypes.POINTER(_size)]
        self._n.restype = ctypes.c_int
        self._workers = max(1, min(4, os.cpu_count() or 1))

    def point(self, s: float, sdot: float, sddot: float, moment: float) -> tuple[int, tuple | None]:
        """(0, the 10 outputs) at one point, or (a negative PIPECLAMP_E_* code, None) where it is refused."""
        if self.parametric and not (self._stroke[0] <= s <= self._stroke[1]):
            return E_STROKE, None
        buf = (_dbl * 10)()
        rc = self._full(*self._lead, s, sdot, sddot, moment, buf)
        return (rc, None) if rc else (0, tuple(buf))

    def arrays(self, inputs: list[np.ndarray], n: int) -> tuple[int, int, np.ndarray | None]:
        """Evaluate n points: (0, 0, outputs), or (the first PIPECLAMP_E_* code met, its point, None).

        Each input is a contiguous float array of n values, or of 1 (repeated).
        """
        if self.parametric:
            s = inputs[0]
            outside = (s < self._stroke[0]) | (s > self._stroke[1])
            if np.any(outside):
                return E_STROKE, int(np.argmax(outside)), None
        out = np.empty((10, n))
        chunks = self._workers if n >= PARALLEL_MIN else 1
        bounds = [n * k // chunks for k in range(chunks + 1)]
        ptr = out.ctypes.data
        in_ptr = [(a.ctypes.data, 1 if a.size == n else 0) for a in inputs]

        def run(lo: int, hi: int):
            args = []
            for base, inc in in_ptr:
                args += [ctypes.cast(base + 8 * lo * inc, _pdbl), inc]
            failed = _size(0)
            rc = self._n(*self._lead, hi - lo, *args, ctypes.cast(ptr + 8 * lo, _pdbl), n, ctypes.byref(failed))
            return (rc, lo + failed.value)

        if chunks == 1:
            codes = [run(0, n)]
        else:
            codes = list(_pool(chunks).map(lambda k: run(bounds[k], bounds[k + 1]), range(chunks)))
        for rc, at in codes:
            if rc:
                return rc, at, None
        return 0, 0, out


_pools: dict[int, ThreadPoolExecutor] = {}


def _pool(workers: int) -> ThreadPoolExecutor:
    with _lock:
        if workers not in _pools:
            _pools[workers] = ThreadPoolExecutor(workers, thread_name_prefix="pipeclamp")
        return _pools[workers]


def _manifest(folder: Path) -> dict:
    try:
        data = json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _loop_params(manifest: dict, loop: str, where: Path) -> list[dict]:
    try:
        params = manifest["loops"][loop]["params"]
        parameter_keys(params)
        return params
    except (TypeError, KeyError, GeneratedCodeError):
        raise GeneratedCodeError(f"the generated C of loop '{loop}' in {where} lists no valid parameters") from None


def _sources(hand) -> tuple[Path, list[dict] | None]:
    """C sources for ``hand`` and, for parametric use, its loop's parameter entries.

    The hand's own specialized code where the packaged sources have it, else its loop type's
    parametric code: packaged, or generated once per loop type into a verified cache entry whose
    key covers the loop's whole description (its prose goes into the sources) and the derivation.
    """
    packaged = packaged_dir() / "c"
    manifest = _manifest(packaged)
    if manifest.get("hands", {}).get(hand.name) == hand.digest:
        return packaged, None
    entry = manifest.get("loops", {}).get(hand.loop.name)
    if entry and entry.get("digest") == hand.loop.digest:
        return packaged, _loop_params(manifest, hand.loop.name, packaged)
    name, source = hand.loop.name, hand.loop.source

    def generate(tmp: Path) -> None:
        cmd = [sys.executable, "-m", "pipeclamp_derive", "codegen-loop", "--name", name, "--out", str(tmp)]
        with working(f"generating the C of loop '{name}' (first use, then cached)"):
            proc = subprocess.run(cmd, input=source, text=True, capture_output=True, timeout=600)
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
            raise GeneratedCodeError(f"generating C for loop '{name}' failed: {last}")

    key = key_of("c-src", name, source, derive_fingerprint(), casadi_version())
    folder = cache_entry("c-src", name, key, generate)
    return folder, _loop_params(_manifest(folder), name, folder)


#: Flags of the library the runtime compiles for itself: each source's, and the link's. No C here reads
#: errno, and without it sqrt is the processor's instruction, which lets the sweep's loops vectorize;
#: PIPECLAMP_SWEEP_DISPATCH: the sweep's loops also for AVX2, chosen at load time (pipeclamp_sweep.c).
OBJECT_FLAGS = ("-std=c99", "-O2", "-fno-math-errno", "-DPIPECLAMP_SWEEP_DISPATCH", "-fPIC")
LINK_FLAGS = ("-shared",)
LIBRARY_FLAGS = (*OBJECT_FLAGS, *LINK_FLAGS)


def compiler() -> tuple[list[str], str]:
    """The C compiler (``$CC``, default ``cc``, split like a shell command) and a fingerprint of it
    (its resolved path, size and modification time), for cache keys."""
    try:
        argv = shlex.split(os.environ.get("CC", "cc"))
    except ValueError:
        raise GeneratedCodeError("CC: not a valid command line") from None
    exe = shutil.which(argv[0]) if argv else None
    if exe is None:
        raise GeneratedCodeError(f"no C compiler {shlex.join(argv) or repr('')} on this machine (set CC)")
    real = os.path.realpath(exe)
    st = os.stat(real)
    return [exe, *argv[1:]], f"{shlex.join(argv)}|{real}|{st.st_size}|{st.st_mtime_ns}"


_INCLUDE = re.compile(rb'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"', re.MULTILINE)


def _included(name: str, files: dict[str, bytes]) -> list[str]:
    """``name`` and the files of ``files`` it includes (``#include "..."``, transitively), sorted."""
    seen, todo = set(), [name]
    while todo:
        n = todo.pop()
        if n in seen or n not in files:
            continue
        seen.add(n)
        todo += [m.decode("ascii", "replace") for m in _INCLUDE.findall(files[n])]
    return sorted(seen)


def compile_objects(files: dict[str, bytes], sources, flags, where: str, kind: str = "c-obj") -> dict[str, Path]:
    """Compile each of ``sources`` (names in ``files``, the folder's sources and headers by name) with
    ``flags`` into an object file kept in a verified cache entry; return each source's object.

    An object's key covers its source, every header it includes (transitively), the compiler and
    the flags: a source whose bytes and headers did not change is not compiled again. The sources
    are compiled in parallel, one per core. ``where`` names the folder in errors, ``kind`` the
    cache entries (the FMU's objects are kept apart from the library's).
    """
    cc, identity = compiler()

    def one(name: str) -> Path:
        needs = _included(name, files)
        stem = name.rsplit(".", 1)[0]
        key = key_of(kind, name, *[x for n in needs for x in (n, files[n])], identity, *flags)

        def build(tmp: Path) -> None:
            import tempfile

            with tempfile.TemporaryDirectory() as work:
                for n in needs:
                    (Path(work) / n).write_bytes(files[n])
                proc = subprocess.run([*cc, *flags, "-c", name, "-o", f"{stem}.o"], cwd=work, capture_output=True,
                                      text=True)
                if proc.returncode != 0:
                    msg = (proc.stderr.strip().splitlines() or ["?"])[0]
                    raise GeneratedCodeError(f"compiling {name} of {where} failed: {msg}")
                shutil.copyfile(Path(work) / f"{stem}.o", tmp / f"{stem}.o")

        return cache_entry(kind, stem, key, build) / f"{stem}.o"

    names = list(sources)
    workers = max(1, min(len(names), os.cpu_count() or 1))
    if workers == 1:
        return {n: one(n) for n in names}
    with ThreadPoolExecutor(workers, thread_name_prefix="pipeclamp-cc") as pool:
        return dict(zip(names, pool.map(one, names)))


def build_library(src: Path) -> Path:
    """Compile the sources in ``src`` into a shared library in a verified cache entry; return its path.

    The entry's key covers every source byte, the compiler and the flags; an entry that fails
    verification (a corrupt or foreign library) is rebuilt with one warning. Each source is compiled
    on its own (in parallel, the objects cached: :func:`compile_objects`), then linked.
    """
    names = [n for n in (*SOURCES, *HEADERS) if (src / n).exists()]
    try:
        sources = {n: (src / n).read_bytes() for n in names}
    except OSError as exc:
        raise GeneratedCodeError(f"C sources in {src} cannot be read ({exc.strerror or exc})") from None
    cc, identity = compiler()
    key = key_of("c-lib", *[x for n in names for x in (n, sources[n])], identity, *LIBRARY_FLAGS)

    def compile_into(tmp: Path) -> None:
        for n, data in sources.items():  # the entry keeps what it was built from
            (tmp / n).write_bytes(data)
        with working("compiling the C library (first use, then cached)"):
            objects = compile_objects(sources, [n for n in names if n.endswith(".c")], OBJECT_FLAGS, str(src))
            cmd = [*cc, *LINK_FLAGS, "-o", str(tmp / "libpipeclamp.so"), *map(str, objects.values()), "-lm"]
            proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise GeneratedCodeError(f"linking {src} failed: {(proc.stderr.strip().splitlines() or ['?'])[-1]}")

    return cache_entry("c-lib", "libpipeclamp", key, compile_into) / "libpipeclamp.so"


def _load(path: Path) -> ctypes.CDLL:
    key = str(path)
    if key not in _libraries:
        _libraries[key] = ctypes.CDLL(key)
    return _libraries[key]


_UNSET = object()
BACKENDS = ("c", "casadi")


def backend() -> str:
    """The evaluation backend: ``$PIPECLAMP_BACKEND``, ``c`` (default) or ``casadi``."""
    value = os.environ.get("PIPECLAMP_BACKEND", "c")
    if value.lower() not in BACKENDS:
        raise InputError(f"PIPECLAMP_BACKEND: must be 'c' or 'casadi', got {shown(value)}")
    return value.lower()


def compiled_hand(hand) -> CompiledHand | None:
    """The compiled C of ``hand``, or None where the backend is CasADi or no compiler works.

    The choice is made once per hand (by its digest) and kept: :func:`reset_backends` forgets it.
    """
    result = _hands.get(hand.digest, _UNSET)
    if result is not _UNSET:
        return result
    use_c = backend() == "c"
    with _lock:
        if hand.digest in _hands:
            return _hands[hand.digest]
        result = None
        if use_c:
            try:
                src, params = _sources(hand)
                path = build_library(src)
                result = CompiledHand(_load(path), hand, path, params)
            except (GeneratedCodeError, OSError, subprocess.SubprocessError, AttributeError) as exc:
                warn(f"compiled C unavailable ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__}); "
                     "using CasADi's virtual machine")
        _hands[hand.digest] = result
        return result


def parametric_library(hand) -> tuple[ctypes.CDLL, list[dict]]:
    """The compiled library that holds the parametric functions of ``hand``'s loop type (and the design
    sweep's batch entries, ``pipeclamp_sweep.h``), and their parameter entries (the manifest's order)."""
    src, params = _sources(hand)
    if params is None:  # the hand's own specialized code: the folder has its loop type's parametric code too
        params = _loop_params(_manifest(src), hand.loop.name, src)
    path = build_library(src)
    with _lock:
        return _load(path), params


def reset_backends() -> None:
    """Forget which backend each hand uses (after changing ``PIPECLAMP_BACKEND``)."""
    with _lock:
        _hands.clear()


# --------------------------------------------------------------------------------------
# Building and checking a generated C folder (pipeclamp codegen --build)
# --------------------------------------------------------------------------------------
STRICT_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror")


def build_folder(folder: Path, force: bool = False) -> list[Path]:
    """Compile a generated C folder in place: libpipeclamp.a, libpipeclamp.so and the examples.

    Uses ``$CC`` (default ``cc``) with -std=c99 -O2 -Wall -Wextra -Werror. The folder is an
    :class:`~pipeclamp.outdir.OutputFolder`: the build writes no file pipeclamp did not write. The
    sources are compiled in parallel and their objects kept in the cache (:func:`compile_objects`):
    after a change of a design's numbers only the files that changed are compiled again.
    """
    from .outdir import OutputFolder

    cc, _ = compiler()
    out = OutputFolder(folder, force=force)
    folder = out.path

    def run(cmd):
        proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if proc.returncode != 0:
            msg = (proc.stderr.strip().splitlines() or ["?"])[0]
            raise GeneratedCodeError(f"building {folder} failed: {msg}")

    sources = [n for n in SOURCES if (folder / n).exists()]
    try:
        files = {n: (folder / n).read_bytes() for n in (*sources, *HEADERS) if (folder / n).exists()}
    except OSError as exc:
        raise GeneratedCodeError(f"C sources in {folder} cannot be read ({exc.strerror or exc})") from None
    objects = compile_objects(files, sources, (*STRICT_FLAGS, "-fPIC"), str(folder))
    objs = []
    for src, obj in objects.items():
        name = src.replace(".c", ".o")
        out.write(name, obj.read_bytes())
        objs.append(name)
    built = [out.claim("libpipeclamp.a"), out.claim("libpipeclamp.so")]
    run(["ar", "rcs", "libpipeclamp.a", *objs])
    examples = [e for e in ("example", "example_drive") if (folder / f"{e}.c").exists()]
    built += [out.claim(e) for e in examples]
    jobs = [[*cc, "-shared", "-o", "libpipeclamp.so", *objs, "-lm"]]
    jobs += [[*cc, *STRICT_FLAGS, "-o", e, f"{e}.c", "libpipeclamp.a", "-lm"] for e in examples]
    with ThreadPoolExecutor(max(1, min(len(jobs), os.cpu_count() or 1)), thread_name_prefix="pipeclamp-cc") as pool:
        list(pool.map(run, jobs))
    out.close()
    return built


def check_folder(design, folder: Path, points: int = 101) -> dict[str, float]:
    """Compare a built library's hands with CasADi's evaluation; largest relative difference per hand."""
    from .functions import loop_functions

    lib = ctypes.CDLL(str(Path(folder).resolve() / "libpipeclamp.so"))
    worst = {}
    for hand in design:
        ch = CompiledHand(lib, hand, Path(folder))
        s = np.linspace(hand.stroke[0], hand.stroke[1], points)
        v, a, m = 0.05 * np.cos(7 * s), 0.5 * np.sin(11 * s), 3.0 * np.cos(5 * s)
        _, _, got = ch.arrays([np.ascontiguousarray(x) for x in (s, v, a, m)], points)
        if got is None:
            raise GeneratedCodeError(f"hand '{hand.name}': the library refused points inside the stroke")
        fns = loop_functions(hand.loop)
        ref = fns.state(s=s[None], sdot=v[None], sddot=a[None], moment=m[None], params=parameter_vector(hand, fns.params))
        err = 0.0
        for k, name in enumerate(FULL_OUTPUTS):
            r = np.asarray(ref[name]).ravel()
            scale = max(float(np.max(np.abs(r))), 1e-300)
            err = max(err, float(np.max(np.abs(got[k] - r))) / scale)
        worst[hand.name] = err
    return worst
