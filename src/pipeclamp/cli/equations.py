"""``pipeclamp equations``: the paper's equations checked against the derivation (the generated report)."""

from __future__ import annotations

import json
import re

from .common import design_arg, load_design, print_json

NAME = "equations"
#: What the command does (its line in ``pipeclamp --help``).
HELP = "the paper's equations checked against the derivation"


def add_parser(sub) -> None:
    q = sub.add_parser(NAME, help=HELP)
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
        from .output import table1_json

        print_json({**report, "table1": [table1_json(t) for t in report["table1"]]}, indent=2)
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


def _group(text: str, i: int) -> tuple[str, int]:
    """The brace group that opens at ``text[i]`` (its content) and the index after it."""
    depth = 0
    for j in range(i, len(text)):
        depth += {"{": 1, "}": -1}.get(text[j], 0)
        if depth == 0:
            return text[i + 1:j], j + 1
    return text[i + 1:], len(text)


def _plain(text: str) -> str:
    """The report's mathematics (LaTeX, as SymPy prints it) as plain text for the terminal:
    ``\\frac{a}{b}`` -> ``(a)/(b)``, ``\\sin{\\left(x \\right)}`` -> ``sin(x)``, ``\\dot{\\varphi}_1`` ->
    ``phi1dot``, ``x^{2}`` -> ``x^2``."""
    out, i = [], 0
    text = text.replace("$", "").replace("\\left(", "(").replace("\\right)", ")").replace("\\varphi", "phi")
    while i < len(text):
        for cmd in ("\\frac", "\\ddot", "\\dot", "\\sin", "\\cos"):
            if text.startswith(cmd, i):
                j = i + len(cmd)
                if cmd == "\\frac":
                    a, j = _group(text, j)
                    b, j = _group(text, j)
                    out.append(f"{_wrap(_plain(a))}/{_wrap(_plain(b))}")
                elif cmd in ("\\dot", "\\ddot"):
                    a, j = _group(text, j)
                    sub = ""
                    if text.startswith("_", j):
                        sub, j = text[j + 1], j + 2
                    out.append(f"{_plain(a)}{sub}{'dot' if cmd == chr(92) + 'dot' else 'ddot'}")
                else:
                    a, j = _group(text, j) if text.startswith("{", j) else ("", j)
                    out.append(cmd[1:] + _plain(a))
                i = j
                break
        else:
            if text[i] == "^" and text.startswith("{", i + 1):
                a, i = _group(text, i + 1)
                out.append("^" + _wrap(_plain(a)))
            elif text[i] == "_" and i + 1 < len(text) and text[i + 1].isdigit():
                out.append(text[i + 1])
                i += 2
            elif text[i] in "{}":
                i += 1
            else:
                out.append(text[i])
                i += 1
    return "".join(out).replace(" )", ")")


def _wrap(x: str) -> str:
    """``x`` in parentheses unless it is one name or number."""
    return x if re.fullmatch(r"[\w.]+", x.strip()) else f"({x.strip()})"
