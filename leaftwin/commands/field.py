"""`leaftwin field` runs the orchard mission in the twin; `leaftwin run` runs it on a driver set.

`leaftwin field --config configs/field.toml --trees N --seed S --out DIR` writes
`DIR/results.json` (visits, return, path length, localisation error, the retrieval's stages,
rates and timing beside the dissertation's) and `DIR/path.png`. `leaftwin run --config ...`
runs the same mission on the twin's drivers, or with `--hardware` on the real robot's, which
are checked at start; Ctrl-C or a driver error stops the arm, the base and the cutter first.

`leaftwin field` keeps each tree's finished retrieval in `DIR/visits.jsonl` as it ends; SIGINT
or SIGTERM stops the mission with them kept, and `--resume` drives the route again, replaying
the kept retrievals instead of running them, to the results of the mission left alone. The
journal is removed once the results are written; one left by an unfinished mission needs
`--resume` or `--force` (start over).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from leaftwin.arguments import non_negative_int, positive_int


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `field` and `run` subcommands."""
    field = subparsers.add_parser("field", help="the orchard mission in the twin")
    _mission_arguments(field, default_config="field")
    field.add_argument("--out", type=Path, required=True, help="output folder")
    field.add_argument("--rerun-save", type=Path, help="also save a Rerun recording (.rrd)")
    field.add_argument("--faults", metavar="SPEC",
                       help="inject faults into the twin's drivers at each tree, rates per "
                            "opportunity, as `leaftwin bench --faults` (over the preset's "
                            "[faults])")
    earlier = field.add_mutually_exclusive_group()
    earlier.add_argument("--resume", action="store_true",
                         help="go on from the trees an interrupted mission kept in DIR")
    earlier.add_argument("--force", action="store_true",
                         help="start over where an interrupted mission left its trees")
    field.set_defaults(func=run_field)
    run = subparsers.add_parser("run", help="the field mission on the twin or the real robot")
    _mission_arguments(run, default_config="field")
    run.add_argument("--hardware", action="store_true",
                     help="use the real drivers (RealSense, Kinova and Husky over rosbridge, "
                          "the serial end-effector) instead of the twin's")
    run.add_argument("--out", type=Path, help="output folder for results.json (twin)")
    run.set_defaults(func=run_mission, rerun_save=None)


def _mission_arguments(parser: argparse.ArgumentParser, default_config: str) -> None:
    parser.add_argument("--config", default=default_config,
                        help="preset name in configs/ or a path to a TOML file")
    parser.add_argument("--trees", type=positive_int, help="sentinel trees to visit")
    parser.add_argument("--seed", type=non_negative_int, help="override the preset's seed")
    parser.add_argument("--leaves", type=positive_int, default=3,
                        help="leaves queued for retrieval at each tree, nearest first")
    parser.add_argument("--confirm", action="store_true",
                        help="wait for the operator at each stop: type p (pick), n (navigate), "
                             "s (skip) and Enter")


def _field_config(args: argparse.Namespace, preset):
    import dataclasses

    from benchmarks.field.config import FieldConfig
    from sim.fault_config import FaultConfig

    spec = getattr(args, "faults", None)
    faults = FaultConfig.parse(spec, preset.faults) if spec else preset.faults
    navigation = preset.navigation
    if args.confirm:
        mission = dataclasses.replace(navigation.mission, confirm_modes=True)
        navigation = dataclasses.replace(navigation, mission=mission)
    return FieldConfig(scene=preset.scene, drivers=preset.drivers, sensors=preset.sensors,
                       orchard=preset.orchard, navigation=navigation, detector=preset.detector,
                       planner=preset.planner, faults=faults,
                       seed=preset.bench.seed if args.seed is None else args.seed,
                       n_trees=args.trees,
                       sequencer=_sequencer(preset, args.leaves))


def _sequencer(preset, leaves: int):
    """The bench's sequencer settings, starting from the scene's pose, `leaves` queued a tree."""
    import dataclasses

    sequencer = preset.bench.sequencer
    return dataclasses.replace(sequencer, max_queue=leaves,
                               start_pose=sequencer.start_pose or preset.scene.start_pose)


def run_field(args: argparse.Namespace) -> int:
    """Checks the preset and outputs, runs the twin's mission, prints and writes the figures."""
    from benchmarks.longrun.stop import caught, check, stop_signals
    from leaftwin.config import load_preset
    from leaftwin.outputs import output_dir, output_file

    preset = load_preset(args.config)
    config = _field_config(args, preset)  # a bad --faults is refused before any output
    out = output_dir(args.out)
    rerun = None if args.rerun_save is None else output_file(args.rerun_save, (".rrd",))
    journal = _journal(config, out, args)
    with stop_signals():
        try:
            code = _twin_mission(config, preset, out, rerun, args.confirm, journal)
            check()
        except BaseException:
            stop = caught()
            if stop is None:
                raise
            journal.close()
            print(f"leaftwin field: interrupted by {stop.name} with {len(journal.kept)} "
                  f"tree visit(s) kept in {journal.path}; resume with: "
                  f"{_resume_command(args)}", file=sys.stderr)
            return stop.exit_code
    journal.finish()
    return code


def _journal(config, out: Path, args: argparse.Namespace):
    """The mission's visit journal in `out`, fresh or resumed (checked).

    Raises:
        ValueError: an unfinished mission's journal is there and neither --resume nor --force
            was given, or it does not match this mission or has a bad line (named).
    """
    from benchmarks.field.journal import visit_journal

    path = out / "visits.jsonl"
    if path.exists() and not (args.resume or args.force):
        raise ValueError(f"{path} holds an unfinished mission's visits: --resume to continue "
                         "it, --force to start over")
    journal = visit_journal(config, path, resume=args.resume)
    if args.resume:
        print(f"resuming {path}: {len(journal.kept)} tree visit(s) kept", file=sys.stderr)
    return journal


def _resume_command(args: argparse.Namespace) -> str:
    """The command line that continues this mission."""
    words = ["leaftwin", "field", "--config", str(args.config), "--leaves", str(args.leaves)]
    for flag, value in (("--trees", args.trees), ("--seed", args.seed),
                        ("--rerun-save", args.rerun_save), ("--faults", args.faults)):
        if value is not None:
            words += [flag, str(value)]
    words += ["--confirm"] if args.confirm else []
    return shlex.join([*words, "--out", str(args.out), "--resume"])


def _twin_mission(config, preset, out: Path | None, rerun: Path | None, confirm: bool,
                  journal=None) -> int:
    from benchmarks.field.format import format_report
    from benchmarks.field.mission import run
    from benchmarks.field.plot import plot_mission
    from leaftwin.operator import StdinOperator
    from leaftwin.outputs import write_json, write_png

    report = run(config, operator=StdinOperator() if confirm else None, journal=journal)
    report["preset"] = preset.to_dict()
    print(format_report(report))
    if out is not None:
        write_json(out / "results.json", report)
        write_png(out / "path.png", plot_mission(report))
        print(f"wrote {out / 'results.json'} and {out / 'path.png'}")
    if rerun is not None:
        from leaftwin.rerun_field import save_recording

        save_recording(report, rerun)
        print(f"wrote {rerun}")
    return 0


def run_mission(args: argparse.Namespace) -> int:
    """The mission on the twin, or with --hardware on the real robot."""
    from leaftwin.config import load_preset
    from leaftwin.outputs import output_dir

    if args.hardware:
        _check_hardware_preset(args.config)
    preset = load_preset(args.config)
    out = None if args.out is None else output_dir(args.out)
    if not args.hardware:
        return _twin_mission(_field_config(args, preset), preset, out, None, args.confirm)
    from leaftwin.hardware_mission import run_hardware_mission

    return run_hardware_mission(preset, _field_config(args, preset), out, args.confirm)


def _check_hardware_preset(config: str) -> None:
    """Refuses --hardware with a preset that names no robot devices, saying which flag to add."""
    import tomllib

    from leaftwin.config import preset_path

    path = preset_path(config)
    with path.open("rb") as handle:
        sections = tomllib.load(handle)
    if "hardware" not in sections:
        raise ValueError(f"--hardware drives the real robot's devices from a preset's "
                         f"[hardware] section, and {path.name} has none: add --config hardware "
                         "(configs/hardware.toml), or give a TOML of yours with [hardware]")

