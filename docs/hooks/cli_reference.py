"""The command-line reference page, generated at every build from the parsers the command line
itself uses (:func:`pipeclamp.cli.build_parser`), so that it is never out of date."""

from __future__ import annotations

import argparse


def _escape(text: str) -> str:
    return text.replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;").replace("\n", " ")


def _option(action: argparse.Action) -> str:
    if not action.option_strings:
        return f"`{action.metavar or action.dest}`"
    meta = ""
    if action.nargs != 0:
        meta = " " + (action.metavar if isinstance(action.metavar, str) else action.dest.upper())
    return ", ".join(f"`{o}{meta}`" for o in action.option_strings)


def _section(parser: argparse.ArgumentParser, title: str, level: int = 2) -> list[str]:
    fmt = parser._get_formatter()
    usage = parser.format_usage().strip().removeprefix("usage: ")
    lines = [f"{'#' * level} `{title}`", "", _escape(parser.description or ""), "", "```text", usage, "```", "",
             "| argument | what, unit, default |", "|---|---|"]
    subs = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction) or action.help == argparse.SUPPRESS:
            continue
        if isinstance(action, argparse._SubParsersAction):
            subs.append(action)
            continue
        lines.append(f"| {_option(action)} | {_escape(fmt._expand_help(action) if action.help else '')} |")
    lines.append("")
    for action in subs:
        for name, sub in action.choices.items():
            lines += _section(sub, f"{title} {name}", level + 1)
    return lines


def markdown() -> str:
    """The page: every command's usage and arguments, from its parser."""
    from pipeclamp.cli import COMMANDS, build_parser
    from pipeclamp.cli.common import EXIT_HELP

    top = build_parser()
    [sub] = [a for a in top._actions if isinstance(a, argparse._SubParsersAction)]
    lines = ["# Command-line reference", "",
             "Generated at each build of this site from the parsers of `pipeclamp` itself "
             "(`pipeclamp.cli.build_parser`): what `pipeclamp COMMAND --help` prints, as tables. The hand is "
             "positional in every command; options are never abbreviated. Conventions: "
             "[Conventions](../conventions.md).", "",
             "| command | what it does |", "|---|---|"]
    for cmd in COMMANDS:
        anchor = "pipeclamp-" + cmd.NAME
        lines.append(f"| [`{cmd.NAME}`](#{anchor}) | {_escape(cmd.HELP)} |")
    lines += ["", "Exit statuses (every command):", "", "```text", EXIT_HELP.strip(), "```", ""]
    for cmd in COMMANDS:
        lines += _section(sub.choices[cmd.NAME], f"pipeclamp {cmd.NAME}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown())
