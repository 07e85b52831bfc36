"""Compiled evaluation: a hand's generated C library, loaded through ctypes.

``hand.state`` runs here when a C compiler is available (the default backend):

* the C sources of the reference design ship in ``pipeclamp.generated/c``: its
  hands' specialized functions, and the parametric functions of the built-in
  loop types, which serve every other hand of those types (one library for any
  geometry, as a design sweep wants);
* the parametric C of a loop type that a design defines itself is generated on
  first use by ``python -m pipeclamp_derive codegen-loop`` in a separate process
  (this runtime never imports SymPy) into the cache folder (see
  :func:`pipeclamp.functions.cache_dir`);
* they are compiled once with the system compiler (``$CC``, default ``cc``,
  ``-std=c99 -O2``) into a shared library kept in the cache, keyed by a hash of
  the sources;
* ctypes releases the GIL during a call, so long arrays are split over the
  machine's cores.

``PIPECLAMP_BACKEND=casadi`` selects CasADi's virtual machine instead (as does a
machine without a C compiler, with one warning).
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .errors import GeneratedCodeError
from .functions import cache_dir, packaged_dir

#: The outputs of ``pipeclamp_<hand>_eval_full``, in order.
FULL_OUTPUTS = ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper", "dphi1_ds", "d2phi1_ds2")
#: The C sources of a generated folder, in link order (those present are compiled).
SOURCES = ("pipeclamp.c", "pipeclamp_planner.c", "pipeclamp_kernels.c")
#: Arrays at least this long are split over the cores.
PARALLEL_MIN = 200_000

_dbl = ctypes.c_double
_pdbl = ctypes.POINTER(ctypes.c_double)
_size = ctypes.c_size_t
_lock = threading.Lock()
_libraries: dict[str, ctypes.CDLL] = {}
_hands: dict[str, "CompiledHand | None"] = {}
_warned = False


class CompiledHand:
    """The C entry points of one hand: its specialized functions, or its loop type's parametric ones.

    The parametric functions do not know the stroke, so here it is checked before
    they are called.
    """

    def __init__(self, lib: ctypes.CDLL, hand, path: Path, params: list[str] | None = None):
        self.name = hand.name
        self.path = path
        self.lib = lib
        self.parametric = params is not None
        self._stroke = hand.stroke
        if params is None:
            prefix, lead = f"pipeclamp_{hand.name}_eval", []
            self._lead = ()
        else:
            from .model import parameter_vector

            prefix, lead = f"pipeclamp_{hand.loop.name}_eval_parametric", [_pdbl]
            self._params = (_dbl * len(params))(*parameter_vector(hand, params))
            self._lead = (self._params,)
        self._full = getattr(lib, f"{prefix}_full")
        self._full.argtypes = lead + [_dbl, _dbl, _dbl, _dbl, _pdbl]
        self._full.restype = ctypes.c_int
        self._n = getattr(lib, f"{prefix}_n")
        self._n.argtypes = lead + [_size, _pdbl, _size, _pdbl, _size, _pdbl, _size, _pdbl, _size, _pdbl, _size,
                                   ctypes.POINTER(_size)]
        self._n.restype = ctypes.c_int
        self._workers = max(1, min(4, os.cpu_count() or 1))

    def point(self, s: float, sdot: float, sddot: float, moment: float) -> tuple | None:
        """The 10 outputs at one point, or None where the inputs are refused."""
        if self.parametric and not (self._stroke[0] <= s <= self._stroke[1]):
            return None
        buf = (_dbl * 10)()
        if self._full(*self._lead, s, sdot, sddot, moment, buf):
            return None
        return tuple(buf)

    def arrays(self, inputs: list[np.ndarray], n: int) -> np.ndarray | None:
        """Evaluate n points, or None where an input is refused.

        Each input is a contiguous float array of n values, or of 1 (repeated).
        """
        if self.parametric:
            s = inputs[0]
            if not (np.all(s >= self._stroke[0]) and np.all(s <= self._stroke[1])):
                return None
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
        return None if any(rc for rc, _ in codes) else out


_pools: dict[int, ThreadPoolExecutor] = {}


def _pool(workers: int) -> ThreadPoolExecutor:
    with _lock:
        if workers not in _pools:
            _pools[workers] = ThreadPoolExecutor(workers, thread_name_prefix="pipeclamp")
        return _pools[workers]


def _manifest(folder: Path) -> dict:
    try:
        return json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return {}


def _sources(hand) -> tuple[Path, list[str] | None]:
    """C sources for ``hand`` and, for parametric use, its loop's parameter names.

    The hand's own specialized code where the packaged sources have it, else its
    loop type's parametric code: packaged, or generated once per loop type.
    """
    from . import __version__

    packaged = packaged_dir() / "c"
    manifest = _manifest(packaged)
    if manifest.get("hands", {}).get(hand.name) == hand.digest:
        return packaged, None
    entry = manifest.get("loops", {}).get(hand.loop.name)
    if entry and entry["digest"] == hand.loop.digest:
        return packaged, entry["params"]
    folder = cache_dir() / "c-src" / f"loop-{hand.loop.name}-{hand.loop.digest}-{__version__}"
    if not (folder / "manifest.json").exists():
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=".tmp-"))
        cmd = [sys.executable, "-m", "pipeclamp_derive", "codegen-loop", "--name", hand.loop.name, "--out", str(tmp)]
        proc = subprocess.run(cmd, input=hand.loop.source, text=True, capture_output=True, timeout=600)
        if proc.returncode != 0:
            shutil.rmtree(tmp, ignore_errors=True)
            last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
            raise GeneratedCodeError(f"generating C for loop '{hand.loop.name}' failed: {last}")
        try:
            tmp.rename(folder)
        except OSError:  # another process was first
            shutil.rmtree(tmp, ignore_errors=True)
    return folder, _manifest(folder)["loops"][hand.loop.name]["params"]


def build_library(src: Path) -> Path:
    """Compile the sources in ``src`` into a cached shared library; return its path."""
    sources = sorted(p for p in src.glob("*.[ch]") if p.name != "example.c")
    h = hashlib.sha256()
    for p in sources:
        h.update(p.name.encode() + b"\0" + p.read_bytes())
    cc = os.environ.get("CC", "cc")
    h.update(cc.encode())
    lib = cache_dir() / "c-lib" / h.hexdigest()[:16] / "libpipeclamp.so"
    if lib.exists():
        return lib
    if shutil.which(cc) is None:
        raise GeneratedCodeError(f"no C compiler '{cc}' on this machine (set CC)")
    lib.parent.mkdir(parents=True, exist_ok=True)
    tmp = lib.with_name(f".tmp-{os.getpid()}-{threading.get_ident()}.so")
    cmd = [cc, "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(tmp)]
    cmd += [str(src / n) for n in SOURCES if (src / n).exists()] + ["-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise GeneratedCodeError(f"compiling {src} failed: {(proc.stderr.strip().splitlines() or ['?'])[-1]}")
    tmp.replace(lib)
    return lib


def _load(path: Path) -> ctypes.CDLL:
    key = str(path)
    if key not in _libraries:
        _libraries[key] = ctypes.CDLL(key)
    return _libraries[key]


_UNSET = object()


def compiled_hand(hand) -> CompiledHand | None:
    """The compiled C of ``hand``, or None where the backend is CasADi or no compiler works.

    The choice is made once per hand (by its digest) and kept: :func:`reset_backends` forgets it.
    """
    result = _hands.get(hand.digest, _UNSET)
    if result is not _UNSET:
        return result
    global _warned
    with _lock:
        if hand.digest in _hands:
            return _hands[hand.digest]
        result = None
        if os.environ.get("PIPECLAMP_BACKEND", "c").lower() != "casadi":
            try:
                src, params = _sources(hand)
                path = build_library(src)
                result = CompiledHand(_load(path), hand, path, params)
            except (GeneratedCodeError, OSError, subprocess.SubprocessError, AttributeError) as exc:
                if not _warned:
                    print(f"pipeclamp: compiled C unavailable ({exc}); using CasADi's virtual machine", file=sys.stderr)
                    _warned = True
        _hands[hand.digest] = result
        return result


def reset_backends() -> None:
    """Forget which backend each hand uses (after changing ``PIPECLAMP_BACKEND``)."""
    with _lock:
        _hands.clear()


# --------------------------------------------------------------------------------------
# Building and checking a generated C folder (pipeclamp codegen --build)
# --------------------------------------------------------------------------------------
STRICT_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror")


def build_folder(folder: Path) -> list[Path]:
    """Compile a generated C folder in place: libpipeclamp.a, libpipeclamp.so and the example.

    Uses ``$CC`` (default ``cc``) with -std=c99 -O2 -Wall -Wextra -Werror.
    """
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise GeneratedCodeError(f"no C compiler '{cc}' on this machine (set CC)")
    folder = Path(folder)

    def run(cmd):
        proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if proc.returncode != 0:
            msg = (proc.stderr.strip().splitlines() or ["?"])[0]
            raise GeneratedCodeError(f"building {folder} failed: {msg}")

    objs = []
    for src in (n for n in SOURCES if (folder / n).exists()):
        obj = src.replace(".c", ".o")
        run([cc, *STRICT_FLAGS, "-fPIC", "-c", src, "-o", obj])
        objs.append(obj)
    run(["ar", "rcs", "libpipeclamp.a", *objs])
    run([cc, "-shared", "-o", "libpipeclamp.so", *objs, "-lm"])
    built = [folder / "libpipeclamp.a", folder / "libpipeclamp.so"]
    if (folder / "example.c").exists():
        run([cc, *STRICT_FLAGS, "-o", "example", "example.c", "libpipeclamp.a", "-lm"])
        built.append(folder / "example")
    return built


def check_folder(design, folder: Path, points: int = 101) -> dict[str, float]:
    """Compare a built library's hands with CasADi's evaluation; largest relative difference per hand."""
    from .functions import loop_functions
    from .model import parameter_vector

    lib = ctypes.CDLL(str(Path(folder).resolve() / "libpipeclamp.so"))
    worst = {}
    for hand in design:
        ch = CompiledHand(lib, hand, Path(folder))
        s = np.linspace(hand.stroke[0], hand.stroke[1], points)
        v, a, m = 0.05 * np.cos(7 * s), 0.5 * np.sin(11 * s), 3.0 * np.cos(5 * s)
        got = ch.arrays([np.ascontiguousarray(x) for x in (s, v, a, m)], points)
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
