"""The `leaftwin` command line: discovers the subcommands in `leaftwin.commands` and runs one.

The command modules import nothing heavy at module level (no MuJoCo, Open3D or PyTorch), so
`leaftwin --help` and every `leaftwin infant` command work where the twin cannot run. A user
mistake (a bad argument, config, input file or output path, a missing device or library) is
reported as one line naming what is wrong, with exit code 2, never as a traceback; an
argument mistake too (`leaftwin bench: error: argument --trials: expected an integer, got
'x' (see leaftwin bench --help)`), without argparse's usage block before it.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
import typing
from collections.abc import Sequence

import leaftwin
import leaftwin.commands
from leaftwin.errors import RigError


class Parser(argparse.ArgumentParser):
    """A parser whose usage mistakes are one line on stderr and exit code 2.

    Its subcommands' parsers are of the same class (argparse makes them with the parent's).
    """

    def error(self, message: str) -> typing.NoReturn:
        """Prints `PROG: error: MESSAGE (see PROG --help)` as one line and exits with 2."""
        message = " ".join(message.split())  # one line, whatever the message held
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Returns the top-level parser with every discovered subcommand registered."""
    parser = Parser(
        prog="leaftwin", description="Digital twin of a robotic avocado-leaf sampler.")
    parser.add_argument("--version", action="version", version=leaftwin.__version__)
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(leaftwin.commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"leaftwin.commands.{info.name}")
        module.register(subparsers)
    describe(parser)
    return parser


class DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows each option's default where it has one (not the None of an unset override)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default in (None, False) or action.default is argparse.SUPPRESS:
            return action.help
        return super()._get_help_string(action)


def describe(parser: argparse.ArgumentParser) -> None:
    """Gives every subcommand its one-line help as its description and shows every default.

    Each `--help` then opens with what the command does and lists each option's default
    (options without a help text get one that names it), recursively for nested commands.
    """
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        helps = {choice.dest: choice.help for choice in action._choices_actions}
        for name, sub in action.choices.items():
            sub.description = sub.description or helps.get(name)
            if sub.formatter_class in (argparse.HelpFormatter,
                                       argparse.ArgumentDefaultsHelpFormatter):
                sub.formatter_class = DefaultsFormatter
            for option in sub._actions:
                shows = option.option_strings and option.default not in (
                    None, False, argparse.SUPPRESS)
                if shows and not option.help:
                    option.help = "default: %(default)s"
            describe(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Parses `argv` and runs the chosen subcommand; returns its exit code."""
    from sim.sensors.gl import prefer_headless
    from sim.system_libs import MissingSystemLibrary, explain_load_error

    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # named by the command they were given to, not by `leaftwin`
        _chosen(parser, args).error(f"unrecognized arguments: {' '.join(extra)}")
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    prefer_headless()
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError, MissingSystemLibrary, RigError) as error:
        return _fail(args.command, str(error))
    except (ImportError, OSError) as error:
        explained = explain_load_error(error)
        if explained is None:
            raise
        return _fail(args.command, explained)
    except KeyboardInterrupt:
        print(f"leaftwin {args.command}: interrupted", file=sys.stderr)
        return 130


def _chosen(parser: argparse.ArgumentParser,
            args: argparse.Namespace) -> argparse.ArgumentParser:
    """The parser of the (sub)command `args` chose, nested commands followed down."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            name = getattr(args, action.dest, None)
            if name in action.choices:
                return _chosen(action.choices[name], args)
    return parser


def _fail(command: str, message: str) -> int:
    print(f"leaftwin {command}: error: {message}", file=sys.stderr)
    return 2
