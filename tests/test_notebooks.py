"""The notebooks (the tutorial) run under a real Jupyter kernel, and are committed with their outputs."""

import importlib.util

import nbformat
import pytest

from conftest import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
_spec = importlib.util.spec_from_file_location("execute_notebooks", ROOT / "notebooks" / "execute.py")
execute_notebooks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(execute_notebooks)


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 3


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_its_outputs(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.execution_count for c in code), "run `python notebooks/execute.py` and commit the result"
    assert all(o.output_type != "error" for c in code for o in c.outputs)
    assert "matplotlib.use(" not in "".join(c.source for c in code)  # figures inline, not an Agg backend


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
@pytest.mark.slow
def test_notebook_runs_in_a_kernel(path, tmp_path):
    before = sorted(p.name for p in (ROOT / "notebooks").iterdir())
    nb = execute_notebooks.execute(path, cwd=tmp_path)  # raises CellExecutionError on any error
    assert sorted(p.name for p in (ROOT / "notebooks").iterdir()) == before  # nothing written beside them
    figures = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    if "figures" in path.name or "geometry" in path.name:
        assert figures >= 1
