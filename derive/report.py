"""The equation report: ``generated/equations.json`` and ``generated/equations.md``.

The JSON is what ``pipeclamp equations --json`` prints; the Markdown (with
LaTeX) is rendered from ``templates/equations.md.j2``.
"""

from __future__ import annotations

import copy
import json
import os

from pipeclamp.table1 import check_design

from . import DERIVE_VERSION
from .artifacts import tool_versions
from .paper_notes import DPS, fill_design_notes
from .writers import DesignText, environment

def build_report(design, paper, loops) -> dict:
    """The report as a JSON-ready dict: every equation's verdict, and the Table 1 check.

    ``paper``: the paper check's artifact (:class:`.artifacts.PaperArtifact`, its design-independent
    findings), ``loops``: the loop types' artifacts by name (the state functions of the design's
    notes)."""
    data = paper.data
    equations = copy.deepcopy(data["equations"])

    def state(hand):
        art = loops[hand.loop.name]
        return art.function(art.entry["file"]), art.entry["params"]

    fill_design_notes(equations, paper.hooks(), design, state)
    for d in equations:
        d["anchor"] = "eq-" + d["key"]
    return {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "sympy": tool_versions()[0],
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


def write_reports(design, out, paper, loops) -> dict:
    """Write ``equations.json`` and ``equations.md`` into the folder ``out``; return the report
    (``paper``, ``loops``: as :func:`build_report`)."""
    report = build_report(design, paper, loops)
    out.write("equations.json", (json.dumps(report, indent=2) + "\n").encode())
    out.write("equations.md", render_markdown(report).encode())
    return report
