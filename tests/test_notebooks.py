"""The notebooks (the tutorials) run under a real Jupyter kernel, and are committed with their outputs:
executed again, they give the outputs they are committed with."""

import copy
import importlib.util

import nbformat
import pytest

from conftest import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
_spec = importlib.util.spec_from_file_location("execute_notebooks", ROOT / "notebooks" / "execute.py")
execute_notebooks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(execute_notebooks)
#: The topics there must be a notebook of (its file name ends in ``_TOPIC``).
TOPICS = ("derivation", "figures", "geometry_change", "drive", "pipe", "optimal", "study", "fmu")
UPDATE = "run `python notebooks/execute.py --update` and commit the result"


def test_there_is_a_notebook_for_every_topic():
    assert len(NOTEBOOKS) >= 8
    stems = [p.stem for p in NOTEBOOKS]
    for topic in TOPICS:
        assert any(s.endswith(topic) for s in stems), topic


def _text_outputs(nb) -> list:
    """Every code cell's outputs other than figures (those change with matplotlib's version), the
    pieces of one stream joined (the kernel splits printing into messages as timing has it)."""
    out = []
    for cell in nb.cells:
        if cell.cell_type == "code":
            for o in execute_notebooks.join_streams(copy.deepcopy(cell.outputs)):
                data = {k: v for k, v in o.get("data", {}).items() if not k.startswith("image/")}
                out.append((o.output_type, o.get("name"), o.get("text"), data))
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_its_outputs(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.execution_count for c in code), UPDATE
    assert all(o.output_type != "error" for c in code for o in c.outputs)
    assert "matplotlib.use(" not in "".join(c.source for c in code)  # figures inline, not an Agg backend
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# ")  # its title
    last = nb.cells[-1]
    assert last.cell_type == "markdown" and last.source.startswith("## Try next"), "end with the one thing to try next"
    normalized = nbformat.writes(execute_notebooks.normalize(nbformat.read(path, as_version=4)))
    assert normalized.rstrip("\n") == path.read_text().rstrip("\n"), \
        f"not normalized: {UPDATE}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
@pytest.mark.slow
def test_notebook_runs_in_a_kernel(path, tmp_path):
    before = sorted(p.name for p in (ROOT / "notebooks").iterdir())
    nb = execute_notebooks.execute(path, cwd=tmp_path)  # raises CellExecutionError on any error
    assert sorted(p.name for p in (ROOT / "notebooks").iterdir()) == before  # nothing written beside them
    figures = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    if not path.stem.endswith("derivation"):
        assert figures >= 1
    assert _text_outputs(nb) == _text_outputs(nbformat.read(path, as_version=4)), \
        f"the committed outputs are not what the notebook gives now: {UPDATE}"


def test_the_derivation_prints_the_papers_symbols():
    nb = nbformat.read(next(p for p in NOTEBOOKS if p.stem.endswith("derivation")), as_version=4)
    latex = [o["data"]["text/latex"] for c in nb.cells if c.cell_type == "code" for o in c.outputs
             if "text/latex" in o.get("data", {})]
    assert len(latex) >= 8  # one equation an output, each on its own line
    text = "\n".join(latex)
    for symbol in ("l_{1}", r"\phi_{1}", r"\dot{s}", r"\dot{\phi}_1"):
        assert symbol in text, symbol
    for internal in ("design", "phi1d", "sd ", "sdot"):
        assert internal not in text, internal
