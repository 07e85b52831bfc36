"""An FMU's binary for this platform, and the FMU archive.

The binary is compiled with the system compiler (``$CC``, default ``cc``: C99, ``-O2``, a shared
library whose only exported symbols are the FMI functions) from the FMU's own ``sources/``, with
the FMI headers of the FMPy package (``fmpy/c-code``: the standard's headers, as an importer
provides them), and linked with the math library. It is kept in a cache entry keyed by every
source and header byte, the compiler and the flags (:mod:`pipeclamp.cache`). The archive is a zip
file whose bytes depend only on its files (fixed time stamps, sorted names).
"""

from __future__ import annotations

import io
import platform
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from ..cache import entry as cache_entry
from ..cache import key_of
from ..compiled import compiler
from ..errors import GeneratedCodeError, InputError

#: Flags of the FMU's shared library.
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden")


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
    """(the binary's path in the FMU, its bytes) for the sources in ``folder`` (``build``: fmu-build.json)."""
    headers = fmi_headers()
    fmi, ident = int(build["fmi"]), str(build["model_identifier"])
    sub, ext = platform_folder(fmi)
    rel = f"binaries/{sub}/{ident}{ext}"
    sources = {f: (folder / f).read_bytes() for f in build["files"] if f.startswith("sources/")}
    prefix = "fmi2" if fmi == 2 else "fmi3"
    header_bytes = {h.name: h.read_bytes() for h in sorted(headers.glob(f"{prefix}*.h"))}
    cc, identity = compiler()
    key = key_of("fmu-bin", ident, *[x for f in sorted(sources) for x in (f, sources[f])],
                 *[x for h in sorted(header_bytes) for x in (h, header_bytes[h])], identity, *FLAGS)

    def build_into(tmp: Path) -> None:
        with tempfile.TemporaryDirectory(prefix="pipeclamp-fmu-src-") as work:
            w = Path(work)
            for f, data in {**sources, **{f"include/{h}": d for h, d in header_bytes.items()}}.items():
                (w / f).parent.mkdir(parents=True, exist_ok=True)
                (w / f).write_bytes(data)
            cmd = [*cc, *FLAGS, "-I", "sources", "-I", "include", "-o", str(tmp / f"{ident}{ext}"), *build["sources"], "-lm"]
            proc = subprocess.run(cmd, cwd=w, capture_output=True, text=True)
        if proc.returncode != 0:
            raise GeneratedCodeError(f"compiling the FMU {ident} failed: {(proc.stderr.strip().splitlines() or ['?'])[0]}")

    entry = cache_entry("fmu-bin", ident, key, build_into)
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
