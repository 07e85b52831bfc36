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
