"""`leaftwin bench`: the main job of `make bench` on an embedded default config.

Until the retrieval benchmark lands this is the twin's speed benchmark plus a snapshot of the
wrist camera's view; the figures go to `--out DIR/sim_speed.json` and are printed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `bench` subcommand."""
    parser = subparsers.add_parser("bench", help="run the main benchmark job")
    parser.add_argument("--config", default="indoor_electrical",
                        help="preset name in configs/ or a TOML path")
    parser.add_argument("--out", type=Path, default=Path("out/bench"), help="output directory")
    parser.add_argument("--seed", type=int, help="override the config's [bench] seed")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Runs the speed benchmark and saves a snapshot; writes JSON beside the printed table."""
    from benchmarks import sim_speed
    from leaftwin.config import load_config, scene_config
    from sim.scene import build_scene
    from sim.snapshot import take_snapshot

    raw = load_config(args.config)
    seed = args.seed if args.seed is not None else int(raw.get("bench", {}).get("seed", 0))
    args.out.mkdir(parents=True, exist_ok=True)
    report = sim_speed.run(seed=seed)
    sim_speed.print_report(report)
    report["snapshot"] = take_snapshot(build_scene(scene_config(raw), seed),
                                       args.out / "snapshot.npz", noise_seed=seed)
    (args.out / "sim_speed.json").write_text(json.dumps(report, indent=2))
    print(f"snapshot: {report['snapshot']['png']}")
    return 0
