"""Execute the notebooks with a Jupyter kernel and store their outputs in them (figures inline).

    python notebooks/execute.py            # every notebook here, in place
    python notebooks/execute.py FILE ...   # some of them

Each notebook runs in a temporary working folder, so nothing is written into notebooks/; the
tests (tests/test_notebooks.py) execute them the same way and fail on any error.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
#: Seconds a cell may take.
CELL_TIMEOUT = 600


def execute(path: Path, cwd: Path | None = None) -> nbformat.NotebookNode:
    """The notebook at ``path`` executed in ``cwd`` (default: a new temporary folder)."""
    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                resources={"metadata": {"path": str(cwd or tmp)}})
        client.execute()
    return nb


def main(argv: list[str]) -> int:
    paths = [Path(a) for a in argv] or sorted(HERE.glob("*.ipynb"))
    for path in paths:
        nb = execute(path)
        nb.metadata.pop("widgets", None)
        nbformat.write(nb, path)
        print(f"executed {path.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
