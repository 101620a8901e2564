"""CLI subcommands; each module defines `register(subparsers)` and is discovered by `leaftwin.cli`."""
