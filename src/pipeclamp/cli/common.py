"""What every command of the command line shares: the parser, option rules, output, exit statuses."""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys

from ..errors import InputError

#: Exit statuses of every command (documented in docs/conventions.md and in ``pipeclamp --help``).
EXIT_OK = 0
EXIT_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_SOLVER = 4
EXIT_HELP = (
    "exit status: 0 done; 2 bad input (one line on standard error names the option or field and its valid "
    "range); 3 infeasible (the limits cannot make the move: the line says which and where); 4 the solver "
    "failed (the line says why and what to try)"
)

#: The options that name files a command writes (``--out`` a file or a folder): no two may name one file.
OUTPUT_DESTS = ("plot", "csv", "out", "animate")

#: Numbers as option values, negative ones and those in scientific notation included (``-1e5``, ``-inf``),
#: and lists and ranges of numbers that begin with a negative one (``--offset -0.01,0``, ``-0.01:0.01:3,0``).
_NUMBER = r"(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|inf|infinity|nan)"
_NEGATIVE_NUMBER = re.compile(rf"^-{_NUMBER}(?:[,:]-?{_NUMBER})*$", re.I)


class HelpFormatter(argparse.HelpFormatter):
    """Help that shows every option's default (unless its text already says it), units as given."""

    def _get_help_string(self, action):
        text = action.help or ""
        # by identity: a default of 0 or 0.0 is a value to show (``in`` would take it for False)
        if "default" in text or any(action.default is x for x in (None, False, argparse.SUPPRESS)) \
                or not action.option_strings:
            return text
        return f"{text} (default: {action.default})"


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line with exit status 2 (no usage dump).

    Negative numbers are values, also in scientific notation (``--force-min -1e5``); options are
    never abbreviated; the options given on the command line are recorded in ``args.given``; the
    help shows each option's default.
    """

    def __init__(self, *a, **kw):
        kw.setdefault("allow_abbrev", False)
        kw.setdefault("epilog", EXIT_HELP)
        kw.setdefault("formatter_class", HelpFormatter)
        super().__init__(*a, **kw)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)$", message)
        if m:  # a misspelt command or choice: the nearest ones
            near = difflib.get_close_matches(m.group(1), re.findall(r"'([^']*)'", m.group(2)), n=1, cutoff=0.6)
            if near:
                message += f" (did you mean '{near[0]}'?)"
        from ..textsafe import terminal

        self.exit(EXIT_INPUT, terminal(f"{self.prog}: error: {message} (see {self.prog} --help)") + "\n")

    def parse_args(self, args=None, namespace=None):
        """As argparse's, but an argument that no parser takes is refused by the command's own parser,
        naming the nearest option there ("did you mean ...") and that command's ``--help``."""
        ns, extras = self.parse_known_args(args, namespace)
        target = self._command_parser(ns)
        if extras:
            target.error(target._unrecognized(extras))
        outputs = {option(d): getattr(ns, d) for d in OUTPUT_DESTS if isinstance(getattr(ns, d, None), str)}
        if len(outputs) > 1:  # two outputs of one file: one would silently replace the other
            from ..outdir import distinct_outputs

            try:
                distinct_outputs(outputs)
            except InputError as exc:
                target.error(str(exc))
        if hasattr(ns, "hand_option"):  # hand_arg: HAND, or --hand as commands once spelt it
            if ns.hand_option is not None:
                if ns.hand is not None and ns.hand != ns.hand_option:
                    target.error(f"give the hand once: {ns.hand!r} and --hand {ns.hand_option!r}")
                ns.hand = ns.hand_option
            if ns.hand is None:
                ns.hand = ns.hand_default
            if ns.hand is None:
                target.error("the hand is required: give it after the command (master, positioning, adjusting, ...)")
        return ns

    def _command_parser(self, ns) -> "Parser":
        """The parser of the (sub)command that ``ns`` was parsed by: the innermost one."""
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                chosen = action.choices.get(getattr(ns, action.dest, None) or "")
                if isinstance(chosen, Parser):
                    return chosen._command_parser(ns)
        return self

    def _unrecognized(self, extras) -> str:
        tok = str(extras[0])
        if not tok.startswith("-") or _NEGATIVE_NUMBER.match(tok):
            return f"unexpected argument {tok!r}"
        name = tok.split("=", 1)[0]
        options = [o for a in self._actions for o in a.option_strings if o.startswith("--")]
        longer = [o for o in options if o.startswith(name)]  # options are never abbreviated: name them all
        near = longer[:3] if longer else difflib.get_close_matches(name, options, n=1, cutoff=0.6)
        return f"unrecognized option {name}" + (f" (did you mean {' or '.join(near)}?)" if near else "")

    def _get_values(self, action, arg_strings):
        # ``--opt=--``: the value ``--`` itself (argparse would drop it and take an empty list, or
        # nothing at all), checked as any value is: an option of fixed choices refuses it
        if action.option_strings and arg_strings == ["--"] and action.nargs not in (argparse.PARSER, argparse.REMAINDER):
            value = self._get_value(action, "--")
            self._check_value(action, value)
            return value if action.nargs in (None, argparse.OPTIONAL) else [value]
        return super()._get_values(action, arg_strings)

    def parse_known_args(self, args=None, namespace=None):
        args = list(sys.argv[1:] if args is None else args)
        if any(isinstance(a, argparse._SubParsersAction) for a in self._actions) and args \
                and all(str(t).startswith("-") for t in args):  # no command: a misspelt option is the news
            known = {o for a in self._actions for o in a.option_strings}
            odd = [str(t) for t in args if str(t).split("=", 1)[0] not in known]
            if odd:
                self.error(self._unrecognized(odd))
        ns, extras = super().parse_known_args(args, namespace)
        given = set(getattr(ns, "given", ()))
        for action in self._actions:
            for opt in action.option_strings:
                if any(tok == opt or tok.startswith(opt + "=") for tok in args if isinstance(tok, str)):
                    given.add(action.dest)
        ns.given = given
        return ns, extras


def hand_arg(p, help_text: str, default: str | None = None) -> None:
    """The hand as every command takes it: a positional HAND (``default`` where it may be left out,
    else required); ``--hand HAND``, as ``sweep`` and ``sea-state`` once spelt it, is still taken."""
    p.add_argument("hand", nargs="?", help=help_text + (f" (default {default})" if default else ""))
    p.add_argument("--hand", dest="hand_option", metavar="HAND", help="the same as HAND (the old spelling; "
                   "give the hand after the command)")
    p.set_defaults(hand_default=default)


def load_design(path=None):
    """:func:`pipeclamp.design.load_design`, imported when a command runs (not when the parser is built)."""
    from ..design import load_design as load

    return load(path)


def design_arg(p) -> None:
    p.add_argument("--design", metavar="FILE", help="design file (TOML); default: the embedded reference design")


def option(dest: str) -> str:
    """The command-line spelling of an option's ``dest`` (``force_min`` -> ``--force-min``)."""
    return {"s_from": "--from", "s_to": "--to", "valve_command": "--command"}.get(dest, "--" + dest.replace("_", "-"))


def check_rules(args, rules) -> None:
    """Refuse an option given where it does nothing: ``rules`` are (dest, needs(args) -> bool, what it needs)."""
    for dest, needs, what in rules:
        if dest in args.given and not needs(args):
            raise InputError(f"{option(dest)}: only with {what}")


def print_json(obj, indent: int | None = None) -> None:
    """Print ``obj`` as JSON; never ``NaN`` or ``Infinity`` (not JSON): such a result is an error."""
    try:
        text = json.dumps(obj, allow_nan=False, indent=indent)
    except ValueError:
        raise InputError("the result holds a number that is not finite; check the inputs (an input far too large?)") from None
    print(text)


#: The help text of every command's --moment (its sign is the paper's, Eq. 9).
MOMENT_HELP = ("moment M on each arm, N*m (default 0): as in the paper's Eq. 9 a generalized force -M on phi1, so "
               "M > 0 turns the arm toward decreasing phi1; in the reference hands phi1 falls as s grows, so there "
               "M > 0 assists the extension (the closing) and M < 0 resists it, as a pipe's reaction does")


def pipe_arg(p, what: str) -> None:
    p.add_argument("--pipe", metavar="SIZE",
                   help=f"a pipe in the claws: a catalogue name (2-3/8in ... 6-5/8in, e.g. 5in) or an outside diameter "
                        f"in m; {what}")


def figure_arg(p, what: str, option: str = "--plot") -> None:
    """``option FILE`` (a figure of ``what``) and ``--dpi N``."""
    from ..plots import DPI, DPI_RANGE

    p.add_argument(option, metavar="FILE", help=f"write {what} to FILE (.png, .pdf or .svg, by its extension)")
    p.add_argument("--dpi", type=int, default=DPI, metavar="N",
                   help=f"resolution of the figure file, dots per inch ({DPI_RANGE[0]} to {DPI_RANGE[1]}; 300 for a report)")


def check_figure(args, option: str = "--plot") -> None:
    """The figure's file name and resolution, checked before any work."""
    from ..plots import check_dpi, check_plot_path

    path = getattr(args, option.lstrip("-").replace("-", "_"))
    if path is None:
        if "dpi" in args.given:
            raise InputError(f"--dpi: only with {option} FILE")
        return
    check_plot_path(path, option)
    check_dpi(args.dpi)


def study_engine_options(p) -> None:
    """The options of a study run on the sweep's engine that ``sensitivity`` and ``tolerance`` share:
    --pipes, --profile, --points, --scheduler, --workers (as ``sweep`` takes them)."""
    p.add_argument("--pipes", metavar="SIZES", help="pipe sizes for clamp_force (as sweep --pipes)")
    p.add_argument("--profile", choices=("table1", "table1-smooth", "table1-smooth5"),
                   help="the motion profile of peak_force and force (default table1-smooth)")
    p.add_argument("--points", type=int, default=101, metavar="N", help="points of the stroke grid per design (default 101)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on the dask.distributed scheduler at ADDRESS (tcp://HOST:PORT)")
    p.add_argument("--workers", type=int, metavar="N", help="threads of the local scheduler (default: the cores)")
