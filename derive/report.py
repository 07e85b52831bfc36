"""The equation report: ``generated/equations.json`` and ``generated/equations.md``.

The JSON is what ``pipeclamp equations --json`` prints; the Markdown (with
LaTeX) is rendered from ``templates/equations.md.j2``.
"""

from __future__ import annotations

import json
import os

import sympy as sp

from pipeclamp.outdir import OutputFolder
from pipeclamp.table1 import check_design

from . import DERIVE_VERSION
from .checks import DPS
from .paper_check import check_all
from .writers import DesignText, environment


def build_report(design) -> dict:
    """The report as a JSON-ready dict: every equation's verdict, and the Table 1 check."""
    findings = check_all(design)
    equations = []
    for f in findings:
        d = f.as_dict()
        d["anchor"] = "eq-" + f.key
        equations.append(d)
    return {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "sympy": sp.__version__,
        "design": {"source": os.path.basename(design.source), "digest": design.digest},
        "paper": "Yan, Wang, Gong: Kinematic and Dynamic Analysis of Clamping Manipulator for Drill Pipe Racking System",
        "dps": DPS,
        "equations": equations,
        "table1": [c.as_dict() for c in check_design(design)],
    }


def render_markdown(report: dict) -> str:
    """The Markdown report; the design's name goes through the Markdown writer."""
    env = environment(strict=False, trim=False)
    design = {**report["design"], "source": DesignText(report["design"]["source"])}
    return env.get_template("equations.md.j2").render(**{**report, "design": design})


def write_reports(design, out: OutputFolder) -> dict:
    """Write ``equations.json`` and ``equations.md`` into the folder ``out``; return the report."""
    report = build_report(design)
    out.write("equations.json", (json.dumps(report, indent=2) + "\n").encode())
    out.write("equations.md", render_markdown(report).encode())
    return report
