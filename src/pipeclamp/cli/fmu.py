"""``pipeclamp fmu``: a hand as a Functional Mock-up Unit (FMI 2 or 3) that any FMI tool can run."""

from __future__ import annotations

from .common import check_rules, design_arg, load_design, print_json

NAME = "fmu"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('write a hand as an FMU (FMI 2 or 3; Model Exchange, Co-Simulation or both): model description, '
        'C sources, documentation and a binary for this platform')
#: Every option applies in every combination.
RULES = ()


def add_parser(sub) -> None:
    f = sub.add_parser(NAME, help=HELP)
    f.add_argument("hand", help="hand name")
    f.add_argument("--out", metavar="FILE.fmu", required=True,
                   help="the FMU file to write (a name ending in .fmu; written aside and renamed into place)")
    f.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version, 2 (default) or 3")
    f.add_argument("--kind", choices=("me", "cs", "both"), default="both",
                   help="interfaces: me (Model Exchange), cs (Co-Simulation) or both (default)")
    f.add_argument("--drive", choices=("valve", "force"), default="valve",
                   help="valve (default): the hydraulic drive, inputs u (valve command, 1) and moment (N*m per arm); "
                        "force: the equivalent model, inputs force (cylinder force, N) and moment (N*m per arm)")
    f.add_argument("--pipe", metavar="SIZE", default=None,
                   help="a pipe the claws press on (a catalogue size such as 5in, or an outside diameter, m): the "
                        "FMU's outputs gain clamp_force (N) and contact (1 touching, else 0)")
    design_arg(f)
    f.add_argument("--json", action="store_true",
                   help="print what was written as one JSON object (the file, its interfaces, size_bytes, the seconds "
                        "each stage took); the 'wrote' line then goes to standard error")


def run(args) -> int:
    from ..fmu import export_fmu

    check_rules(args, RULES)
    design = load_design(args.design)
    pipe = args.pipe
    if pipe is not None:
        try:
            pipe = float(pipe)
        except ValueError:
            pass  # a catalogue name
    result = export_fmu(design.hand(args.hand), args.out, args.fmi, args.kind, args.drive, design, pipe=pipe)
    from .output import fmu_json, wrote

    if args.json:
        print_json(fmu_json(result, args.hand))
    wrote(result.describe(), args)
    return 0
