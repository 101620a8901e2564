"""`leaftwin infant`: generate, import, train, evaluate, sweep and benchmark reaching recognisers.

Every command that produces results prints them and writes the same numbers as JSON. Bad input
(a data file, a checkpoint, an option, an output path) is reported as `leaftwin infant CMD:
error: ...` with exit code 2 before anything is written. Nothing here imports MuJoCo. One module
per group of commands: `data` (synth, import), `models` (train, evaluate, sweep), `bench`,
`lofo` (leave one generator family out).
"""

from __future__ import annotations

import argparse

from leaftwin.commands.infant import bench, data, lofo, models


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds `infant` with its synth, import, train, evaluate, sweep, bench and lofo commands."""
    parser = subparsers.add_parser("infant", help="infant reaching-action recognition")
    sub = parser.add_subparsers(dest="infant_command", metavar="COMMAND", required=True)
    data.register(sub)
    models.register(sub)
    bench.register(sub)
    lofo.register(sub)
