"""The `leaftwin` command line: discovers the subcommands in `leaftwin.commands` and runs one."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

import leaftwin.commands
from sim.system_libs import MissingSystemLibrary, explain_load_error


def build_parser() -> argparse.ArgumentParser:
    """Returns the top-level parser with every discovered subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="leaftwin", description="Digital twin of a robotic avocado-leaf sampler."
    )
    parser.add_argument("--version", action="version", version=leaftwin.__version__)
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(leaftwin.commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"leaftwin.commands.{info.name}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parses `argv` and runs the chosen subcommand; returns its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError, MissingSystemLibrary) as error:
        print(f"leaftwin {args.command}: error: {error}", file=sys.stderr)
        return 2
    except (ImportError, OSError) as error:
        explained = explain_load_error(error)
        if explained is None:
            raise
        print(f"leaftwin {args.command}: error: {explained}", file=sys.stderr)
        return 2
