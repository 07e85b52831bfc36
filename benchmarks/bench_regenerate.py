"""What a geometry change costs, as a user runs it: whole processes, start-up included.

Every run edits the reference design anew (the master hand's l1 moved by a different fraction of a
millimetre, its start angles left to ``branch = "crossed"``), so that no run finds its output up to
date; "warm" means the derived artifacts and compiled objects of earlier runs are in the cache,
"empty" a cache folder of its own. Python writes its byte code as it does by default (a
``PYTHONDONTWRITEBYTECODE`` of the environment is dropped). Figures are the best of several runs
(one run for the slow ones).

* ``pipeclamp --help``; ``pipeclamp eval master --s 0.22`` on the reference design (warm);
* ``pipeclamp derive --design F --out DIR`` after a change of numbers (warm), with nothing to do, and
  the whole tree from nothing (``python -m pipeclamp_derive all --fresh``: every artifact derived);
* a derive of a design with a loop type of its own (``examples/swing_cylinder.toml``): that loop
  type alone is derived;
* ``pipeclamp codegen --design F --out DIR --build`` after a change of numbers (warm);
* the first ``pipeclamp eval`` of a changed geometry: with the parametric library in the cache, and
  with an empty cache (the packaged C compiled first).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "pipeclamp.cli"]
_edits = iter(range(1, 10_000))


def timed(cmd, env) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def edited(folder: Path) -> Path:
    """The reference design with the master's arm l1 a little longer, start angles solved on loading."""
    k = next(_edits)
    text = (ROOT / "src/pipeclamp/data/reference.toml").read_text()
    text = text.replace("l1 = 0.120", f"l1 = {0.120 + 1e-5 * k:.5f}", 1)
    text = text.replace("p1_start = 85.649 ", 'branch = "crossed"  ', 1)
    text = text.replace("p2_start = -17.354 ", "", 1)
    p = folder / f"design-{k}.toml"
    p.write_text(text)
    return p


def best(n: int, make_cmd, env) -> float:
    return min(timed(make_cmd(), env) for _ in range(n))


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        env = {**os.environ, "PIPECLAMP_CACHE": str(t / "cache"), "PIPECLAMP_CACHE_KEY_FILE": str(t / "key")}
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # as a user's Python runs: byte code cached after the first run
        out = t / "gen"
        timed([*CLI, "derive", "--design", str(edited(t)), "--out", str(out)], env)  # warm the cache
        timed([*CLI, "codegen", "--design", str(edited(t)), "--out", str(t / "c"), "--build"], env)
        timed([*CLI, "eval", "master", "--s", "0.22"], env)
        figures = [
            ("pipeclamp --help", best(5, lambda: [*CLI, "--help"], env)),
            ("pipeclamp eval master --s 0.22 (warm)", best(5, lambda: [*CLI, "eval", "master", "--s", "0.22"], env)),
            ("derive after a change of numbers (warm)",
             best(3, lambda: [*CLI, "derive", "--design", str(edited(t)), "--out", str(out)], env)),
        ]
        last = edited(t)
        timed([*CLI, "derive", "--design", str(last), "--out", str(out)], env)
        figures.append(("derive with nothing to do", best(3, lambda: [*CLI, "derive", "--design", str(last), "--out", str(out)], env)))
        figures.append(("codegen --build after a change of numbers (warm)",
                        best(3, lambda: [*CLI, "codegen", "--design", str(edited(t)), "--out", str(t / "c"), "--build"], env)))
        figures.append(("first eval of a changed geometry (parametric library cached)",
                        best(3, lambda: [*CLI, "eval", "master", "--s", "0.22", "--design", str(edited(t))], env)))
        empty = []
        for k in range(2):
            env_k = {**env, "PIPECLAMP_CACHE": str(t / f"empty-{k}")}
            empty.append(timed([*CLI, "eval", "master", "--s", "0.22", "--design", str(edited(t))], env_k))
        figures.append(("first eval of a changed geometry (empty cache)", min(empty)))
        figures.append(("derive of a design with a loop type of its own (that type derived)",
                        timed([*CLI, "derive", "--design", str(ROOT / "examples/swing_cylinder.toml"), "--out", str(t / "own")],
                              env)))
        figures.append(("the whole tree from nothing (derive --fresh, both cores)",
                        timed([sys.executable, "-m", "pipeclamp_derive", "all", "--fresh", "--out", str(t / "fresh")], env)))
    print(f"machine: {os.cpu_count()} cores")
    for label, seconds in figures:
        print(f"{label:<68} {seconds:6.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
