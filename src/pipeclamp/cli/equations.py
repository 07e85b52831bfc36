"""``pipeclamp equations``: the paper's equations checked against the derivation (the generated report)."""

from __future__ import annotations

import json

from ..design import load_design
from .common import design_arg, print_json

NAME = "equations"


def add_parser(sub) -> None:
    q = sub.add_parser(NAME, help="the paper's equations checked against the derivation")
    q.add_argument("--json", action="store_true", help="print the whole report as JSON")
    design_arg(q)


def run(args) -> int:
    from importlib import resources

    generated = resources.files("pipeclamp.generated")
    report = json.loads(generated.joinpath("equations.json").read_text())
    if args.design:
        from ..table1 import check_design

        design = load_design(args.design)
        report["table1"] = [c.as_dict() for c in check_design(design)]
        report["table1_design"] = design.source
    if args.json:
        print_json(report, indent=2)
        return 0
    print(f"The paper's equations, checked ({report['generator']}); full report: {generated.joinpath('equations.md')}")
    width = max(len(e["equation"]) for e in report["equations"])
    for e in report["equations"]:
        print(f"  {e['equation']:<{width}}  {e['verdict']:<31} {e['method']}")
        if e["verdict"] == "differs":
            for d in e["differences"]:
                print(f"      - {_plain(d)}")
    print("Table 1 (extend against retract stroke):")
    for t in report["table1"]:
        print(f"  {t['hand']:<12} {t['statement']}")
    return 0


def _plain(text: str) -> str:
    """Strip the LaTeX dollar signs for the terminal."""
    return text.replace("$", "")
