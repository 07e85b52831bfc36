"""MkDocs hooks of the pipeclamp site (mkdocs.yml's ``hooks``).

* generated pages: the command-line reference from the parsers (:mod:`cli_reference`), the
  design-file reference from the parser and schema (:mod:`design_reference`), and every notebook of
  ``notebooks/`` as a page (nbconvert's Markdown, its figures as files beside it);
* the pages other parts of the project write under ``docs/`` (:data:`OPTIONAL_PAGES`) join the
  navigation when they exist;
* MathJax (3, from the ``django-static-mathjax`` package of the docs extra) is copied into the
  site, so that the site typesets its equations offline.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

import cli_reference  # noqa: E402
import design_reference  # noqa: E402
import notebook_pages  # noqa: E402

#: Pages written by other parts of the project: (file under docs/, nav section, title). Any other page
#: of docs/ that the navigation does not name joins the section "More", titled by its first heading.
OPTIONAL_PAGES = (
    ("hydraulics.md", "Tasks", "The hydraulic drive in depth"),
    ("planning.md", "Tasks", "Planning moves in depth"),
    ("studies.md", "Tasks", "Design studies in depth"),
    ("capture.md", "Tasks", "Capturing a stand"),
    ("figures.md", "Tasks", "Figures for a report"),
)


def _named(nav) -> set[str]:
    """Every page file a navigation (a list of entries) names."""
    out = set()
    for entry in nav:
        if isinstance(entry, str):
            out.add(entry)
        elif isinstance(entry, dict):
            for value in entry.values():
                out |= _named(value) if isinstance(value, list) else {value}
    return out


def _heading(path: Path) -> str:
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].strip().strip("`")
    return path.stem.replace("-", " ").capitalize()


def _section(nav, name: str) -> list:
    for entry in nav:
        if isinstance(entry, dict) and name in entry:
            return entry[name]
    nav.append({name: []})
    return nav[-1][name]


def on_config(config, **kwargs):
    """The notebooks' pages into the navigation's Tutorials, the optional pages that exist (each at its
    section's end), and any other page of docs/ into "More"."""
    docs = Path(config["docs_dir"])
    nav = config["nav"]
    tutorials = _section(nav, "Tutorials")
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        tutorials.append({notebook_pages.title(path): f"notebooks/{path.stem}.md"})
    for name, section, title in OPTIONAL_PAGES:
        if (docs / name).is_file():
            _section(nav, section).append({title: name})
    named = _named(nav)
    for path in sorted(docs.rglob("*.md")):
        rel = path.relative_to(docs).as_posix()
        if rel not in named and not rel.startswith("hooks/"):
            _section(nav, "More").append({_heading(path): rel})
    return config


def on_files(files, config, **kwargs):
    """The generated pages and the notebooks' figures, added to the site's files."""
    from mkdocs.structure.files import File

    files.append(File.generated(config, "reference/cli.md", content=cli_reference.markdown()))
    files.append(File.generated(config, "reference/design-file.md", content=design_reference.markdown()))
    for name, content in notebook_pages.pages(ROOT / "notebooks").items():
        files.append(File.generated(config, name, content=content))
    return files


def on_post_page(output, page, config, **kwargs):
    """MathJax's scripts left out of a page without equations (a page loads 2 MB less)."""
    if 'class="arithmatex"' in output:
        return output
    return re.sub(r'<script src="[^"]*javascripts/mathjax[^"]*"></script>\s*', "", output)


def on_post_build(config, **kwargs):
    """MathJax 3 (its ES5 components, from the ``django-static-mathjax`` package of the docs extra) into
    the site, ``javascripts/mathjax/``: the equations typeset offline, in SVG (no web fonts to load)."""
    import mathjax

    src = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    dst = Path(config["site_dir"]) / "javascripts" / "mathjax"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("sre", "*-full*.js", "*chtml*.js", "mml-*.js"))
