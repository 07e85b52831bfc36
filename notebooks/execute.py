"""Execute the notebooks with a Jupyter kernel (figures inline) and write them with their outputs.

    python notebooks/execute.py                 # every notebook here, executed into copies (a temporary folder)
    python notebooks/execute.py --out DIR       # the copies into DIR
    python notebooks/execute.py --update        # the committed notebooks updated in place
    python notebooks/execute.py FILE ... [--update]   # some of them

Each notebook runs in a temporary working folder, so nothing is written into notebooks/. The
outputs are made byte-stable: execution counts numbered in order, no timing metadata, memory
addresses (``0x7f...``) replaced by ``0x...``, so that executing an unchanged notebook again
changes no byte. The tests (tests/test_notebooks.py) execute them the same way and fail on any error.
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
#: Seconds a cell may take.
CELL_TIMEOUT = 600
_ADDRESS = re.compile(r"\b0x[0-9a-fA-F]{6,}\b")
#: The temporary file a kernel names a cell by in a warning (``/tmp/ipykernel_123/456.py``).
_CELL_FILE = re.compile(r"/\S*/ipykernel_\d+/\d+\.py")


def execute(path: Path, cwd: Path | None = None) -> nbformat.NotebookNode:
    """The notebook at ``path`` executed in ``cwd`` (default: a new temporary folder), its outputs
    normalized (:func:`normalize`)."""
    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", record_timing=False,
                                resources={"metadata": {"path": str(cwd or tmp)}})
        client.execute()
    return normalize(nb)


def normalize(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Outputs that do not change from run to run: no timing or widget metadata, execution counts
    1, 2, ... in order, memory addresses hidden, consecutive pieces of one stream joined (how the
    kernel splits a cell's printing into messages depends on timing)."""
    nb.metadata.pop("widgets", None)
    count = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        count += 1
        cell.execution_count = count
        cell.metadata.pop("execution", None)
        cell.outputs = join_streams(cell.outputs)
        for out in cell.outputs:
            if "execution_count" in out:
                out["execution_count"] = count
            if "text" in out:
                out["text"] = _stable(out["text"])
            for mime, value in out.get("data", {}).items():
                if mime.startswith("text/") and isinstance(value, str):
                    out["data"][mime] = _stable(value)
    return nb


def join_streams(outputs: list) -> list:
    """The outputs with each run of consecutive stream outputs of one name (stdout, stderr) as one."""
    joined: list = []
    for out in outputs:
        prev = joined[-1] if joined else None
        if (out.get("output_type") == "stream" and prev is not None and prev.get("output_type") == "stream"
                and prev.get("name") == out.get("name")):
            prev["text"] = prev["text"] + out["text"]
        else:
            joined.append(out)
    return joined


def _stable(text: str) -> str:
    return _CELL_FILE.sub("<cell>", _ADDRESS.sub("0x...", text))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description="Execute the notebooks and write them with their outputs.")
    ap.add_argument("files", nargs="*", type=Path, help="notebooks (default: every notebook in notebooks/)")
    ap.add_argument("--update", action="store_true", help="write the outputs into the notebooks themselves")
    ap.add_argument("--out", type=Path, help="folder for the executed copies (default: a new temporary folder)")
    args = ap.parse_args(argv)
    if args.update and args.out:
        ap.error("--update writes in place: give --update or --out, not both")
    paths = args.files or sorted(HERE.glob("*.ipynb"))
    out = None if args.update else (args.out or Path(tempfile.mkdtemp(prefix="pipeclamp-notebooks-")))
    if out:
        out.mkdir(parents=True, exist_ok=True)
    for path in paths:
        nb = execute(path)
        target = path if args.update else out / path.name
        nbformat.write(nb, target)
        print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
