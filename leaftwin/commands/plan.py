"""`leaftwin plan-bench`: the approach planner's speed and reliability on reachable leaf poses."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `plan-bench` subcommand."""
    parser = subparsers.add_parser(
        "plan-bench", help="benchmark the approach planner against a plain DLS IK")
    parser.add_argument("--n", type=int, default=200, help="number of leaf poses")
    parser.add_argument("--seed", type=int, default=0, help="seeds the tree and the leaf poses")
    parser.add_argument("--json", type=Path, help="write the report to this JSON file")
    parser.add_argument("--ee", choices=("electrical", "pneumatic"), default="electrical",
                        help="end-effector on the arm")
    parser.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Runs the benchmark, prints the report (and extra figures) and writes the JSON."""
    from benchmarks import plan_bench

    report, extra = plan_bench.run(args.n, args.seed, args.ee)
    print(json.dumps(report, indent=2))
    print("extra:", json.dumps(extra))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
