"""The documentation site: `mkdocs build --strict` (no broken link, no missing reference, every
generated page made), and its main pages opened in a real browser (headless Chromium), which must
show them without a console error, with every image loaded and the equations typeset."""

from __future__ import annotations

import functools
import importlib.util
import os
import shutil
import subprocess
import sys
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "docs" / "hooks"))

DOCS_PACKAGES = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python", "nbconvert", "mathjax")
MISSING = [m for m in DOCS_PACKAGES if importlib.util.find_spec(m.split(".")[0]) is None
           or importlib.util.find_spec(m) is None]
needs_docs = pytest.mark.skipif(bool(MISSING), reason=f"the docs extra is not installed (pip install -e \".[docs]\"): "
                                                      f"missing {', '.join(MISSING)}")
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
#: The pages opened in the browser: the home page, one of each kind (task, model with equations,
#: generated references, the API from docstrings, a notebook with figures).
MAIN_PAGES = ("", "getting-started/", "tasks/evaluate/", "tasks/pipe/", "models/derivation/", "models/dynamics/",
              "conventions/", "reference/cli/", "reference/design-file/", "reference/api/", "notebooks/",
              "notebooks/02_paper_figures/", "speed/")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    p = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)], cwd=ROOT,
                       capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-4000:]
    return out


@needs_docs
@pytest.mark.slow
def test_site_builds_strict_with_its_generated_pages(site):
    for page in MAIN_PAGES:
        assert (site / page / "index.html").is_file(), page
    cli = (site / "reference" / "cli" / "index.html").read_text()
    from pipeclamp.cli import COMMANDS, build_parser

    parser = build_parser()
    for cmd in COMMANDS:  # every command and every option of its parser is on the page
        assert f"pipeclamp {cmd.NAME}" in cli
        sub = next(a for a in parser._actions if hasattr(a, "choices") and isinstance(a.choices, dict)).choices[cmd.NAME]
        for action in sub._actions:
            for opt in action.option_strings:
                assert opt in cli, (cmd.NAME, opt)
    ref = (site / "reference" / "design-file" / "index.html").read_text()
    from design_reference import fields  # noqa: E402  (docs/hooks, on the path while the site builds)

    for row in fields():  # every field the parser takes is on the page, in its table's section
        table, _, key = row["field"].rpartition(".")
        assert f"<code>{key}</code>" in ref or row["table"] or key == "l1", row["field"]
    for table in ("[hydraulics]", "[hands.NAME.valve]", "[hands.NAME.claw]", "[contact]"):
        assert f"<code>{table}</code>" in ref, table
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        assert (site / "notebooks" / nb.stem / "index.html").is_file(), nb.name


@pytest.fixture(scope="module")
def served(site):
    handler = functools.partial(_QuietHandler, directory=str(site))
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


class _QuietHandler(SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@needs_docs
@pytest.mark.skipif(importlib.util.find_spec("playwright") is None, reason="playwright (the docs extra) not installed")
@pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no Chromium (Debian: apt-get install chromium)")
@pytest.mark.slow
def test_main_pages_show_in_a_browser_without_errors(served):
    from playwright.sync_api import sync_playwright

    problems = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page()
        where = {"url": ""}
        page.on("console", lambda m: m.type == "error" and problems.append(f"{where['url']}: console: {m.text}"))
        page.on("pageerror", lambda e: problems.append(f"{where['url']}: script error: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"{where['url']}: failed to load {r.url}"))
        page.on("response", lambda r: r.status >= 400 and problems.append(f"{where['url']}: {r.status} {r.url}"))
        for path in MAIN_PAGES:
            where["url"] = served + path
            # every request of the page done before the next navigation (which would abort one in flight,
            # such as the search index worker)
            page.goto(served + path, wait_until="networkidle")
            assert page.title(), path
            images = page.eval_on_selector_all("img", "els => els.map(e => [e.src, e.complete, e.naturalWidth])")
            for src, complete, width in images:
                if not (complete and width > 0):
                    problems.append(f"{path}: image {src} does not show")
            if path.startswith("notebooks/0"):
                assert images, f"{path}: a notebook of figures shows none"
            if path in ("models/derivation/", "models/dynamics/"):  # the equations typeset by MathJax
                page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
                page.evaluate("() => MathJax.startup.promise")
                assert page.locator("mjx-container svg").count() > 10, path
                assert page.locator("mjx-merror, [data-mjx-error]").count() == 0, f"{path}: a TeX error"
        browser.close()
    assert not problems, "\n".join(problems)
