"""What every command of the command line shares: the parser class, common options, exit statuses."""

from __future__ import annotations

import argparse

#: Exit statuses of every command (documented in the README and in ``pipeclamp --help``).
EXIT_OK = 0
EXIT_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_SOLVER = 4


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line with exit status 2 (no usage dump)."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def design_arg(p) -> None:
    p.add_argument("--design", metavar="FILE", help="design file (TOML); default: the embedded reference design")


#: The help text of every command's --moment (its sign is the paper's, Eq. 9).
MOMENT_HELP = ("moment M on each arm, N*m (default 0): as in the paper's Eq. 9 a generalized force -M on phi1, so "
               "M > 0 turns the arm toward decreasing phi1; in the reference hands phi1 falls as s grows, so there "
               "M > 0 assists the extension (the closing) and M < 0 resists it, as a pipe's reaction does")


def pipe_arg(p, what: str) -> None:
    p.add_argument("--pipe", metavar="SIZE",
                   help=f"a pipe in the claws: a catalogue name (2-3/8in ... 6-5/8in, e.g. 5in) or an outside diameter "
                        f"in m; {what}")
