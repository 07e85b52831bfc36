"""Command line of the derivation: ``python -m pipeclamp_derive``.

* ``all [--design FILE] [--out DIR] [--force] [--fresh]``: regenerate the whole generated tree (a
  tree already up to date is left as it is, in one line; ``--fresh`` derives every artifact anew);
* ``codegen [--design FILE] --out DIR [--force]``: the C library sources of a design;
* ``codegen-hand --out DIR``: the same for one hand given as JSON on standard input;
* ``codegen-loop --name NAME --out DIR``: the parametric C of one loop type (table as JSON on stdin);
* ``loop --name NAME --out DIR``: derive one loop type whose table (JSON) is on
  standard input; the runtime calls this to derive a design's own loop type;
* ``fmu --fmi 2|3 --kind me|cs|both --drive valve|force --out DIR``: the sources of a hand's FMU
  (all but its binary, which ``pipeclamp fmu`` compiles); on standard input JSON with the hand as
  a design file of its own (``design``), its ``hand`` name and ``hand_digest``, the design's
  ``source`` name and ``digest``, and the ``start`` state.

Every output folder is an :class:`pipeclamp.outdir.OutputFolder`: files pipeclamp did not write
are refused (``--force``: left alone). Errors print one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from pipeclamp.errors import PipeclampError, internal_error_line


def _out(p, default=None, help_text="output folder"):
    p.add_argument("--out", default=default, required=default is None, help=help_text)
    p.add_argument("--force", action="store_true", help="write beside files pipeclamp did not write (never over them)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pipeclamp_derive")
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("all", help="regenerate the whole generated tree")
    a.add_argument("--design", help="design file (TOML); default: the embedded reference design")
    _out(a, "generated", "output folder (default: ./generated)")
    a.add_argument("--fresh", action="store_true",
                   help="derive everything anew: no artifact from the cache or the packaged tree, none kept")
    cg = sub.add_parser("codegen", help="write the C library sources of a design")
    cg.add_argument("--design", help="design file (TOML); default: the embedded reference design")
    _out(cg)
    ch = sub.add_parser("codegen-hand", help="write the C library sources of one hand (Hand.to_json() on stdin)")
    _out(ch)
    cl = sub.add_parser("codegen-loop", help="write the parametric C of one loop type (its table as JSON on stdin)")
    cl.add_argument("--name", required=True)
    _out(cl)
    lp = sub.add_parser("loop", help="derive one loop type (its table as JSON on stdin)")
    lp.add_argument("--name", required=True)
    _out(lp)
    fm = sub.add_parser("fmu", help="write the sources of a hand's FMU (the hand and its start state as JSON on stdin)")
    fm.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    fm.add_argument("--kind", choices=("me", "cs", "both"), default="both")
    fm.add_argument("--drive", choices=("valve", "force"), default="valve")
    _out(fm)
    args = ap.parse_args(argv)
    try:
        from pipeclamp.outdir import OutputFolder

        if args.cmd in ("all", "codegen"):
            from pipeclamp.design import load_design

            design = load_design(args.design)  # before the folder is touched
        if args.cmd == "all" and args.fresh:
            from . import artifacts

            artifacts.derive_fresh()
        elif args.cmd == "all":
            from .tree import up_to_date

            if up_to_date(args.out, design):
                print(f"pipeclamp: {args.out} is up to date (design {design.source}, digest {design.digest}): nothing to derive")
                return 0
        with OutputFolder(args.out, force=args.force) as out:
            if args.cmd == "all":
                from .build import generate

                files = generate(design, out)
            elif args.cmd == "codegen":
                from .codegen import write_c

                files = write_c(design, out)
            elif args.cmd == "codegen-hand":
                from pipeclamp.design import hand_from_json

                from .codegen import write_c_hands

                files = write_c_hands([hand_from_json(sys.stdin.read())], out, "<hand>", "")
            elif args.cmd == "codegen-loop":
                from pipeclamp.loop import check_name, parse_loop

                from .codegen import write_c_hands

                spec = parse_loop(check_name(args.name, "loops"), json.loads(sys.stdin.read()))
                files = write_c_hands([], out, f"<loop {spec.name}>", spec.digest, loops=[spec])
            elif args.cmd == "fmu":
                from .codegen_fmu import write_fmu_request

                files = write_fmu_request(json.loads(sys.stdin.read()), out, args.fmi, args.kind, args.drive)
            else:
                from pipeclamp.loop import check_name, parse_loop

                from .artifacts import loop_artifact
                from .generate import write_casadi

                spec = parse_loop(check_name(args.name, "loops"), json.loads(sys.stdin.read()))
                write_casadi([loop_artifact(spec)], out)
                files = sorted(out.written)
        if args.cmd in ("all", "codegen"):
            for f in files:
                print(out.path / f)
    except PipeclampError as exc:
        print(f"pipeclamp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pipeclamp: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
        if os.environ.get("PIPECLAMP_DEBUG"):
            raise
        print(internal_error_line(exc, " in the derivation"), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
