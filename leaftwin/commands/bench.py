"""`leaftwin bench`: the main job, the retrieval benchmark of the paper's trial protocol.

    leaftwin bench --config PRESET|FILE --trials N --seed S --out DIR [--workers K]
                   [--approach METHOD] [--ray ADDRESS]
                   [--rerun | --rerun-save FILE.rrd] [--resume | --force]

Prints the tables in the paper's layout (Tables 3.3-3.9) with the dissertation's values beside
ours and writes the same numbers to DIR/results.json, with the figures as DIR/*.png. Each
trial's record goes to DIR/trials.jsonl as it ends; SIGINT or SIGTERM stops the run with
the finished trials kept, and `--resume` runs only the missing ones. A folder that holds an
earlier run is refused unless `--resume` or `--force` (start over) says what to do with it.
`--faults SPEC` (over the preset's `[faults]`) injects faults into the twin's drivers; the
results then count them by kind and what came of them (`benchmarks.retrieval.faults`).
"""

from __future__ import annotations

import argparse
import dataclasses
import shlex
import sys
from functools import partial
from pathlib import Path

from leaftwin.arguments import non_negative_int, positive_int

# control.sequencer.config.APPROACHES, spelled out: importing the sequencer loads MuJoCo
APPROACHES = ("paper", "second_look", "servo")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `bench` subcommand."""
    parser = subparsers.add_parser("bench", help="run the retrieval benchmark (the main job)")
    parser.add_argument("--config", default="indoor_pneumatic",
                        help="preset name in configs/ or a path to a TOML file")
    parser.add_argument("--trials", type=positive_int, help="override the preset's trials")
    parser.add_argument("--seed", type=non_negative_int, help="override the preset's seed")
    parser.add_argument("--out", type=Path, default=Path("out/bench"), help="output folder")
    parser.add_argument("--workers", type=positive_int,
                        help="trials run at once in separate processes")
    parser.add_argument("--approach", choices=APPROACHES,
                        help="the retrieval method (override the preset's [bench.sequencer] "
                             "approach): the paper's open-loop line, a second look at the "
                             "offset pose, or visual servoing on the approach")
    parser.add_argument("--faults", metavar="SPEC",
                        help="inject faults into the twin's drivers, rates per opportunity: "
                             "serial_corrupt=0.01,serial_drop=0.01,link_loss=0.002,"
                             "frame_drop=0.05,black_frame=0.02,arm_fault=0.01,"
                             "firmware_reboot=0.005,sim_diverge=1e-5 (over the preset's "
                             "[faults])")
    parser.add_argument("--ray", metavar="ADDRESS",
                        help="run the trials as Ray tasks ('auto': the running cluster or a "
                             "new local instance)")
    viewer = parser.add_mutually_exclusive_group()
    viewer.add_argument("--rerun", action="store_true", help="spawn the Rerun viewer")
    viewer.add_argument("--rerun-save", type=Path, metavar="FILE.rrd",
                        help="write a Rerun recording")
    earlier = parser.add_mutually_exclusive_group()
    earlier.add_argument("--resume", action="store_true",
                         help="run only the trials missing from DIR/trials.jsonl (the same "
                              "config and seed)")
    earlier.add_argument("--force", action="store_true",
                         help="start over in a folder that holds an earlier run")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Checks the preset and the outputs, runs the trials, prints and writes the results."""
    from leaftwin.config import load_preset
    from leaftwin.outputs import Results, output_dir, output_file

    preset = load_preset(args.config)
    out = output_dir(args.out)
    results_file = Results(out / "results.json")
    rrd = output_file(args.rerun_save, (".rrd",)) if args.rerun_save else None
    config = _config(preset, args)
    if (args.rerun or rrd) and (config.ray or config.bench.workers > 1):
        raise ValueError("--rerun and --rerun-save record in this process: "
                         "run without --workers and --ray")
    from benchmarks.longrun.stop import caught, check, stop_signals

    journal = _journal(config, out, args)
    print(_plan(config, journal, preset.name), file=sys.stderr, flush=True)
    with stop_signals():
        try:
            _bench(config, journal, results_file, out, rrd, args.rerun)
            check()  # a signal whose exception a library swallowed: the run still says so
        except BaseException:
            stop = caught()  # the signal's exception, or what a library made of it
            if stop is None:
                raise
            print(f"leaftwin bench: interrupted by {stop.name} with {len(journal.records)} "
                  f"of {config.bench.trials} trials done (kept in {journal.path}); resume "
                  f"with: {_resume_command(args)}", file=sys.stderr)
            return stop.exit_code
        finally:
            journal.close()
    return 0


def _plan(config, journal, preset: str) -> str:
    """What the run will do, said before it starts (trials, where, method, the time)."""
    from benchmarks.retrieval.estimate import estimates
    from benchmarks.retrieval.progress import plan_line

    bench = config.bench
    return plan_line(bench.trials, estimates(config, journal.missing()), bench.workers,
                     config.ray, preset, bench.sequencer.approach)


def _bench(config, journal, results_file, out: Path, rrd: Path | None, spawn: bool) -> None:
    """Runs the trials missing from the journal, prints and writes the results and figures."""
    from benchmarks.retrieval import figures, format_results
    from benchmarks.retrieval import run as run_bench
    from benchmarks.retrieval.faults import fault_summary, fault_table
    from leaftwin.outputs import atomic_path

    run_journaled = partial(run_bench, journal=journal)
    if rrd is not None:
        with atomic_path(rrd) as tmp:
            results, picture = _run_viewed(config, run_journaled, save=tmp)
    else:
        results, picture = _run_viewed(config, run_journaled, spawn=spawn)

    def write_figures() -> list[str]:
        out.mkdir(parents=True, exist_ok=True)
        return figures.write_all(results, picture, out) + ([str(rrd)] if rrd else [])

    text = format_results(results)
    faults = fault_summary(results["per_trial"])
    if faults is not None:
        results["faults"] = faults
        text += "\n\n" + fault_table(faults)
    results_file.publish(results, text + "\n", also=write_figures)


def _journal(config, out: Path, args: argparse.Namespace):
    """The run's journal in `out`: a fresh one, or the earlier run's to resume (checked).

    Raises:
        ValueError: `out` holds an earlier run and neither --resume nor --force was given, or
            its journal does not match this run or has a bad line (named).
    """
    from benchmarks.retrieval.journal import FILE, TrialJournal

    results, trials = out / "results.json", out / FILE
    earlier = [p.name for p in (results, trials) if p.exists()]
    if earlier and not (args.resume or args.force):
        raise ValueError(f"{out} holds an earlier run ({', '.join(earlier)}): --resume to "
                         "continue it, --force to start over")
    if args.resume and results.exists() and not trials.exists():
        raise ValueError(f"{out}: no {FILE} to resume from (only results.json); --force to "
                         "start over")
    if args.force:
        results.unlink(missing_ok=True)
    journal = TrialJournal(config, out, resume=args.resume)
    if args.resume:
        print(f"resuming {journal.path}: {len(journal.records)} of {config.bench.trials} "
              f"trials done, {len(journal.missing())} to run", file=sys.stderr)
    return journal


def _resume_command(args: argparse.Namespace) -> str:
    """The command line that continues this run."""
    words = ["leaftwin", "bench", "--config", str(args.config)]
    for flag, value in (("--trials", args.trials), ("--seed", args.seed),
                        ("--workers", args.workers), ("--ray", args.ray),
                        ("--faults", args.faults)):
        if value is not None:
            words += [flag, str(value)]
    return shlex.join([*words, "--out", str(args.out), "--resume"])


def _config(preset, args: argparse.Namespace):
    from benchmarks.retrieval import RetrievalConfig
    from sim.fault_config import FaultConfig

    bench = preset.bench
    overrides = {k: v for k, v in (("trials", args.trials), ("seed", args.seed),
                                   ("workers", args.workers)) if v is not None}
    if args.approach is not None:
        overrides["sequencer"] = dataclasses.replace(bench.sequencer, approach=args.approach)
    faults = FaultConfig.parse(args.faults, preset.faults) if args.faults else preset.faults
    return RetrievalConfig(**{**preset.components(), "faults": faults}, name=preset.name,
                           bench=dataclasses.replace(bench, **overrides), ray=args.ray or "")


def _run_viewed(config, run_bench, spawn: bool = False, save: Path | None = None):
    if not (spawn or save):
        return run_bench(config)
    from leaftwin.viewer import RerunViewer

    with RerunViewer(spawn=spawn, save=save) as viewer:
        return run_bench(config, [viewer])
