"""The notebooks of ``notebooks/`` as site pages: nbconvert's Markdown of each committed notebook
(with the outputs it is committed with), its figures as files beside the page."""

from __future__ import annotations

from pathlib import Path


def title(path: Path) -> str:
    """A notebook's title: its first Markdown heading, or its file name."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return path.stem


def pages(folder: Path) -> dict[str, str | bytes]:
    """Site path -> content: ``notebooks/NAME.md`` per notebook, its figures
    ``notebooks/NAME_files/...``, and ``notebooks/index.md`` listing them."""
    import nbformat
    from nbconvert import MarkdownExporter

    out: dict[str, str | bytes] = {}
    index = ["# Tutorials", "",
             "Each tutorial is a Jupyter notebook in `notebooks/`, shown here with the outputs it is committed "
             "with (the tests execute every notebook; `python notebooks/execute.py --update` runs them again "
             "and stores their outputs). Open one in Jupyter to change it and run it yourself.", ""]
    exporter = MarkdownExporter()
    for path in sorted(folder.glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        body, resources = exporter.from_notebook_node(
            nb, resources={"output_files_dir": f"{path.stem}_files", "unique_key": path.stem})
        source = f"*The notebook `notebooks/{path.name}`, with its committed outputs.*\n\n"
        out[f"notebooks/{path.stem}.md"] = _first_heading_first(body, source)
        for name, data in resources.get("outputs", {}).items():
            out[f"notebooks/{name}"] = data
        index.append(f"- [{title(path)}]({path.stem}.md) (`{path.name}`)")
    out["notebooks/index.md"] = "\n".join(index) + "\n"
    return out


def _first_heading_first(body: str, note: str) -> str:
    """The page with ``note`` after its first heading (the page's title)."""
    lines = body.lstrip().splitlines(keepends=True)
    if lines and lines[0].startswith("# "):
        return lines[0] + "\n" + note + "".join(lines[1:])
    return note + body
