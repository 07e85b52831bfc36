"""An FMU's binary for this platform, and the FMU archive.

The binary is compiled with the system compiler (``$CC``, default ``cc``: C99, ``-O2``, a shared
library whose only exported symbols are the FMI functions) from the FMU's own ``sources/``, with
the FMI headers of the FMPy package (``fmpy/c-code``: the standard's headers, as an importer
provides them), and linked with the math library; the objects are compiled side by side and, like
the library, kept in cache entries keyed by every byte that goes into them, the compiler and the
flags (:mod:`pipeclamp.cache`). The archive is a zip
file whose bytes depend only on its files (fixed time stamps, sorted names).
"""

from __future__ import annotations

import io
import platform
import subprocess
import sys
import zipfile
from pathlib import Path

from ..cache import entry as cache_entry
from ..cache import key_of
from ..compiled import compile_objects, compiler
from ..errors import GeneratedCodeError, InputError

#: Flags of the FMU's objects (only the FMI functions are exported) and of the link.
OBJECT_FLAGS = ("-std=c99", "-O2", "-fPIC", "-fvisibility=hidden")
LINK_FLAGS = ("-shared",)
#: Objects compiled at once.


def fmi_headers() -> Path:
    """The folder of the FMI 2 and FMI 3 headers: FMPy's (a dependency of pipeclamp)."""
    try:
        import fmpy
    except ImportError:
        raise InputError("pipeclamp fmu: needs FMPy for the FMI headers (pip install fmpy)") from None
    folder = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (folder / "fmi2Functions.h").is_file() or not (folder / "fmi3Functions.h").is_file():
        raise InputError(f"pipeclamp fmu: FMPy {getattr(fmpy, '__version__', '')} has no FMI headers in its c-code folder")
    return folder


def platform_folder(fmi: int) -> tuple[str, str]:
    """(the folder under ``binaries/``, the shared library's extension) for this platform and FMI version."""
    machine = platform.machine().lower()
    arch = {"x86_64": "x86_64", "amd64": "x86_64", "aarch64": "aarch64", "arm64": "aarch64"}.get(machine)
    system = {"linux": "linux", "darwin": "darwin"}.get(sys.platform)
    if arch is None or system is None:
        raise InputError(f"pipeclamp fmu: builds binaries on Linux and macOS (x86_64, aarch64), not on {sys.platform} {machine}")
    ext = ".so" if system == "linux" else ".dylib"
    if fmi == 3:
        return f"{arch}-{system}", ext
    if arch != "x86_64":
        raise InputError(f"pipeclamp fmu --fmi 2: FMI 2 names no binary folder for {system} on {arch}; use --fmi 3")
    return ("linux64" if system == "linux" else "darwin64"), ext


def compile_binary(folder: Path, build: dict) -> tuple[str, bytes]:
    """(the binary's path in the FMU, its bytes) for the sources in ``folder`` (``build``: fmu-build.json).

    Each object is kept in a cache entry keyed by its source, the headers it includes, the compiler
    and the flags (FMUs of one hand share most of them), the library in one keyed by its objects.
    """
    headers = fmi_headers()
    fmi, ident = int(build["fmi"]), str(build["model_identifier"])
    sub, ext = platform_folder(fmi)
    rel = f"binaries/{sub}/{ident}{ext}"
    files = {f.removeprefix("sources/"): (folder / f).read_bytes() for f in build["files"] if f.startswith("sources/")}
    prefix = "fmi2" if fmi == 2 else "fmi3"
    for h in sorted(headers.glob(f"{prefix}*.h")):
        files.setdefault(h.name, h.read_bytes())
    cc, identity = compiler()
    sources = [f.removeprefix("sources/") for f in build["sources"]]
    objects = list(compile_objects(files, sources, (*OBJECT_FLAGS, "-I", "."), f"the FMU {ident}", "fmu-obj").values())
    blobs = [o.read_bytes() for o in objects]
    key = key_of("fmu-bin", ident, ext, *blobs, identity, *LINK_FLAGS)

    def link_into(tmp: Path) -> None:
        cmd = [*cc, *LINK_FLAGS, "-o", str(tmp / f"{ident}{ext}"), *map(str, objects), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise GeneratedCodeError(f"linking the FMU {ident} failed: {(proc.stderr.strip().splitlines() or ['?'])[0]}")

    entry = cache_entry("fmu-bin", ident, key, link_into)
    return rel, (entry / f"{ident}{ext}").read_bytes()


def archive(files: dict[str, bytes]) -> bytes:
    """The zip file of ``files`` (path in the FMU -> bytes), the same bytes for the same files."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
            zf.writestr(info, files[name])
    return buf.getvalue()
