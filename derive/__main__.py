"""Command line of the derivation: ``python -m pipeclamp_derive``.

* ``all [--design FILE] [--out DIR]``: regenerate the whole generated tree;
* ``codegen [--design FILE] --out DIR``: the C library sources of a design;
* ``codegen-hand --out DIR``: the same for one hand given as JSON on standard input;
* ``codegen-loop --name NAME --out DIR``: the parametric C of one loop type (table as JSON on stdin);
* ``loop --name NAME --out DIR``: derive one loop type whose table (JSON) is on
  standard input; the runtime calls this to derive a design's own loop type.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeclamp.errors import PipeclampError


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pipeclamp_derive")
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("all", help="regenerate the whole generated tree")
    a.add_argument("--design", help="design file (TOML); default: the embedded reference design")
    a.add_argument("--out", default="generated", help="output folder (default: ./generated)")
    cg = sub.add_parser("codegen", help="write the C library sources of a design")
    cg.add_argument("--design", help="design file (TOML); default: the embedded reference design")
    cg.add_argument("--out", required=True, help="output folder")
    ch = sub.add_parser("codegen-hand", help="write the C library sources of one hand (Hand.to_json() on stdin)")
    ch.add_argument("--out", required=True, help="output folder")
    cl = sub.add_parser("codegen-loop", help="write the parametric C of one loop type (its table as JSON on stdin)")
    cl.add_argument("--name", required=True)
    cl.add_argument("--out", required=True, help="output folder")
    lp = sub.add_parser("loop", help="derive one loop type (its table as JSON on stdin)")
    lp.add_argument("--name", required=True)
    lp.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        if args.cmd == "all":
            from pipeclamp.design import load_design

            from .generate import generate

            for p in generate(load_design(args.design), Path(args.out)):
                print(p)
        elif args.cmd == "codegen":
            from pipeclamp.design import load_design

            from .codegen import write_c

            for p in write_c(load_design(args.design), Path(args.out)):
                print(p)
        elif args.cmd == "codegen-hand":
            from pipeclamp.design import hand_from_json

            from .codegen import write_c_hands

            write_c_hands([hand_from_json(sys.stdin.read())], Path(args.out), "<hand>", "")
        elif args.cmd == "codegen-loop":
            from pipeclamp.loop import parse_loop

            from .codegen import write_c_hands

            spec = parse_loop(args.name, json.loads(sys.stdin.read()))
            write_c_hands([], Path(args.out), f"<loop {spec.name}>", spec.digest, loops=[spec])
        else:
            from pipeclamp.loop import parse_loop

            from .generate import write_loops

            spec = parse_loop(args.name, json.loads(sys.stdin.read()))
            write_loops([spec], Path(args.out))
    except PipeclampError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
