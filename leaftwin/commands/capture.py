"""`leaftwin capture-cut` and `capture-pictures`: trials scored from the physics, pictures.

With `--json PATH`, each finished scene of `capture-cut` goes to PATH's journal
(`PATH.journal.jsonl`, beside it) as it ends; SIGINT or SIGTERM stops the run with the
finished scenes kept, `--resume` goes on from them, and the journal is removed once the report
is written. A journal left by an unfinished run needs `--resume` or `--force` (start over).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from control.robot.assets import END_EFFECTORS
from leaftwin.arguments import non_negative_int, positive_float, positive_int

SETTINGS = ("indoor", "field")  # as `sim.config.SETTINGS` (not imported: it loads the robot)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `capture-cut` subcommand."""
    parser = subparsers.add_parser(
        "capture-cut", help="approach, close and drop on ground-truth leaves: outcomes, causes, "
                            "stem lengths, speed")
    parser.add_argument("--ee", choices=END_EFFECTORS, default="electrical")
    parser.add_argument("--trials", type=positive_int, default=50,
                        help="trials, one viable (planned) leaf each")
    parser.add_argument("--seed", type=non_negative_int, default=0,
                        help="the run's seed (scene k draws from its trial k streams)")
    parser.add_argument("--setting", choices=SETTINGS, default="indoor")
    parser.add_argument("--trials-per-scene", "--attempts-per-scene", dest="attempts_per_scene",
                        metavar="N",
                        type=positive_int, default=5,
                        help="trials in a row on one tree before the next is grown")
    parser.add_argument("--drop", type=positive_float, default=0.3,
                        help="time the tool stays after the cut [s]")
    parser.add_argument("--config", help="preset (name in configs/ or TOML path) whose "
                                         "[physics] and [planner] sections are used")
    parser.add_argument("--faults", metavar="SPEC",
                        help="inject faults into each scene's drivers, rates per opportunity, "
                             "as `leaftwin bench --faults` (over the preset's [faults]); a "
                             "fault the drivers raise ends its scene")
    parser.add_argument("--json", type=Path, help="write the report to this JSON file")
    earlier = parser.add_mutually_exclusive_group()
    earlier.add_argument("--resume", action="store_true",
                         help="go on from the scenes an interrupted run kept beside --json")
    earlier.add_argument("--force", action="store_true",
                         help="start over where an interrupted run left its scenes")
    parser.set_defaults(func=run)
    pictures = subparsers.add_parser(
        "capture-pictures", help="PNGs of a leaf inside each tool and a severed leaf falling")
    pictures.add_argument("--out", type=Path, default=Path("docs"), help="output folder")
    pictures.set_defaults(func=run_pictures)


def run(args: argparse.Namespace) -> int:
    """Checks the inputs and the output path, runs the trials, prints and writes the report."""
    from leaftwin.outputs import Results

    results = Results(args.json)
    from benchmarks.capture import cut as capture_cut
    from benchmarks.longrun.stop import caught, check, stop_signals
    from leaftwin.config import Preset, load_preset
    from sim.fault_config import FaultConfig

    preset = load_preset(args.config) if args.config else Preset()
    faults = FaultConfig.parse(args.faults, preset.faults) if args.faults else preset.faults
    config = capture_cut.CaptureCutConfig(
        ee=args.ee, trials=args.trials, seed=args.seed, setting=args.setting,
        attempts_per_scene=args.attempts_per_scene, drop=args.drop, physics=preset.physics,
        planner=preset.planner, faults=faults)
    journal = _journal(config, results.path, args)
    with stop_signals():
        try:
            report = capture_cut.run(config, journal=journal)
            check()
        except BaseException:
            stop = caught()
            if stop is None:
                raise
            journal.close()
            kept = (f"{len(journal.kept)} scene(s) kept in {journal.path}; resume with: "
                    f"{_resume_command(args)}" if journal.path else
                    "nothing kept (--json PATH keeps the finished scenes)")
            print(f"leaftwin capture-cut: interrupted by {stop.name}; {kept}", file=sys.stderr)
            return stop.exit_code
    results.publish(report, capture_cut.format_report(report))
    journal.finish()
    return 0


def _journal(config, json_path: Path | None, args: argparse.Namespace):
    """The run's scene journal beside the report (in memory without --json), checked.

    Raises:
        ValueError: an unfinished run's journal is there and neither --resume nor --force was
            given, or it does not match this run or has a bad line (named).
    """
    from benchmarks.capture.journal import scene_journal

    if json_path is None:
        if args.resume:
            raise ValueError("--resume goes on from the journal beside --json PATH: give it")
        return scene_journal(config)
    path = json_path.with_suffix(".journal.jsonl")
    if path.exists() and not (args.resume or args.force):
        raise ValueError(f"{path} holds an unfinished run's scenes: --resume to continue it, "
                         "--force to start over")
    return scene_journal(config, path, resume=args.resume)


def _resume_command(args: argparse.Namespace) -> str:
    """The command line that continues this run."""
    words = ["leaftwin", "capture-cut", "--ee", args.ee, "--trials", str(args.trials),
             "--seed", str(args.seed), "--setting", args.setting, "--trials-per-scene",
             str(args.attempts_per_scene), "--drop", str(args.drop)]
    if args.config:
        words += ["--config", str(args.config)]
    if args.faults:
        words += ["--faults", args.faults]
    return shlex.join([*words, "--json", str(args.json), "--resume"])


def run_pictures(args: argparse.Namespace) -> int:
    """Renders the pictures headless and writes them as PNGs into `--out`."""
    from leaftwin.outputs import output_dir, write_json, write_png

    out = output_dir(args.out)
    from benchmarks.capture import pictures

    written = {f"captured_{ee}": str(write_png(out / f"capture_{ee}.png",
                                               pictures.captured(ee)))
               for ee in ("electrical", "pneumatic")}
    written["severed_falling"] = str(write_png(out / "capture_severed_falling.png",
                                               pictures.falling("electrical")))
    print(write_json(out / "capture_pictures.json", written).read_text())
    return 0
