"""Helpers of the hostile-input tests: the corpus, a CLI runner, a TOML writer for fuzzed designs."""

from __future__ import annotations

import datetime
import io
import math
import os
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DESIGNS = HERE / "designs"
EXAMPLE = ROOT / "examples" / "swing_cylinder.toml"


def hostile_design(name: str, folder: Path, marker: Path) -> Path:
    """The corpus design ``name`` written into ``folder``, its payloads aimed at ``marker``."""
    text = (DESIGNS / name).read_text().replace("@MARKER@", str(marker))
    path = folder / name
    path.write_text(text)
    return path


def cli(*args, cwd=None, env=None) -> subprocess.CompletedProcess:
    """``pipeclamp ARGS`` in a new process."""
    full = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=full)


def cli_inline(args) -> tuple[int, str, str]:
    """``pipeclamp ARGS`` in this process: (exit status, stdout, stderr)."""
    from pipeclamp.cli import main

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _key(k: str) -> str:
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return '"' + "".join(c if c not in '"\\' and c.isprintable() else f"\\u{ord(c):04x}" for c in k) + '"'


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + "".join(c if c not in '"\\' and " " <= c <= "~" else f"\\u{ord(c):04x}" if ord(c) < 0x10000
                             else f"\\U{ord(c):08x}" for c in v) + '"'
    if isinstance(v, (datetime.date, datetime.time, datetime.datetime)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(data: dict) -> str:
    """A TOML text of ``data``: top-level tables as [sections], everything under them inline."""
    lines = []
    for k, v in data.items():
        if not isinstance(v, dict):
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        if isinstance(v, dict):
            subs = {kk: vv for kk, vv in v.items() if isinstance(vv, dict)}
            plain = {kk: vv for kk, vv in v.items() if not isinstance(vv, dict)}
            lines.append(f"[{_key(k)}]")
            lines += [f"{_key(kk)} = {_value(vv)}" for kk, vv in plain.items()]
            for kk, vv in subs.items():
                lines.append(f"[{_key(k)}.{_key(kk)}]")
                lines += [f"{_key(a)} = {_value(b)}" for a, b in vv.items()]
    return "\n".join(lines) + "\n"
