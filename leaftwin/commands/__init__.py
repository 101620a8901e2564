"""CLI subcommands: each module defines `register(subparsers)`; `leaftwin.cli` finds them."""
