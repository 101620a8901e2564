"""`leaftwin perceive-eval` scores a leaf detector on twin frames; `leaftwin perceive` runs one.

`perceive` reads recorded clouds (PLY/PCD) and RealSense recordings (.bag, .db3) and writes the
detections as JSON and PNG overlays.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

DETECTORS = ("cloud", "classical", "published")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `perceive-eval` and `perceive` subcommands."""
    ev = subparsers.add_parser("perceive-eval", help="score a leaf detector on twin frames")
    ev.add_argument("--setting", choices=("indoor", "field"), default="indoor")
    ev.add_argument("--frames", type=int, default=20, help="number of random wrist views")
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--detector", choices=(*DETECTORS, "all"), default="cloud",
                    help="'all' scores every detector on the same views")
    ev.add_argument("--distance", type=float, nargs=2, metavar=("NEAR", "FAR"),
                    help="camera-to-canopy band [m]; default 0.2-0.3 indoors, 0.2-0.5 in the "
                    "field; 0.5 1.6 for the outdoor clouds of Table 3.1")
    ev.add_argument("--search", action="store_true",
                    help="also search eps x MinPoints per distance band")
    ev.add_argument("--search-frames", type=int, default=6, help="views per band in the search")
    ev.add_argument("--json", type=Path, required=True, help="output JSON path")
    ev.set_defaults(func=run_eval)
    pc = subparsers.add_parser("perceive", help="detect leaves in recorded clouds or bags")
    pc.add_argument("files", nargs="+", type=Path, help=".ply, .pcd, .bag or .db3 files")
    pc.add_argument("--detector", choices=DETECTORS, default="cloud")
    pc.add_argument("--out", type=Path, default=Path("out/perceive"), help="output folder")
    pc.add_argument("--max-frames", type=int, default=None, help="frames per recording")
    pc.add_argument("--every", type=int, default=1, help="keep one recorded frame in N")
    pc.add_argument("--max-distance", type=float, default=None,
                    help="background cut [m] (default 0.75)")
    pc.set_defaults(func=run_perceive)


def run_eval(args: argparse.Namespace) -> int:
    """Renders the views, scores the detector, prints the tables and writes them as JSON."""
    from benchmarks.perception_eval import run

    if args.frames < 1:
        raise ValueError("--frames must be >= 1")
    result, text = run(args.setting, args.frames, args.seed, args.detector, args.distance,
                       args.search, search_frames=args.search_frames)
    print(text)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))
    return 0


def _detect(name: str, points, colors, frame, max_distance):
    """Runs detector `name` on a cloud (and its frame, for the classical one)."""
    from perception.leaf import (
        ClassicalConfig,
        DetectorConfig,
        detect_leaves,
        detect_leaves_classical,
    )
    from perception.leaf.published import detect_leaves_published

    config = DetectorConfig() if max_distance is None else DetectorConfig(
        max_distance=max_distance)
    if name == "cloud":
        return detect_leaves(points, colors, config)
    if name == "published":
        return detect_leaves_published(points, colors, config)
    if frame is None:
        raise ValueError("the classical detector needs an RGB-D image: pass a .bag or .db3")
    classical = ClassicalConfig(max_depth=config.max_distance)
    return detect_leaves_classical(frame.depth, frame.rgb, frame.K, classical)


def _frames(path: Path, args: argparse.Namespace):
    """(index, stamp, points, colors, frame or None, K, image or None) of each input frame."""
    from perception.leaf.io import (
        BAG_SUFFIXES,
        CLOUD_SUFFIXES,
        depth_to_cloud,
        read_bag,
        read_cloud,
    )

    suffix = path.suffix.lower()
    if suffix in CLOUD_SUFFIXES:
        points, colors = read_cloud(path)
        yield 0, None, points, colors, None, None, None
    elif suffix in BAG_SUFFIXES:
        for k, frame in enumerate(read_bag(path, args.max_frames, args.every)):
            points, colors = depth_to_cloud(frame.depth, frame.rgb, frame.K)
            yield k, frame.stamp, points, colors, frame, frame.K, frame.rgb
    else:
        raise ValueError(f"{path.name}: expected one of {', '.join(CLOUD_SUFFIXES + BAG_SUFFIXES)}")


def run_perceive(args: argparse.Namespace) -> int:
    """Detects leaves in every frame of every file; writes <name>.json and PNG overlays."""
    import cv2

    from perception.leaf.overlay import D435_SIZE, draw_detections, fit_intrinsics, splat

    args.out.mkdir(parents=True, exist_ok=True)
    for path in args.files:
        records = []
        for k, stamp, points, colors, frame, K, image in _frames(path, args):
            found = _detect(args.detector, points, colors, frame, args.max_distance)
            if image is None:
                K = fit_intrinsics(points, D435_SIZE)
                image = splat(points, colors, K, D435_SIZE)
            png = args.out / (f"{path.stem}.png" if frame is None else f"{path.stem}_{k:04d}.png")
            cv2.imwrite(str(png), draw_detections(image, found, K)[..., ::-1])
            records.append({"frame": k, "stamp": stamp, "points": int(len(points)),
                            "overlay": str(png), "leaves": [d.to_dict() for d in found]})
            nearest = f", nearest {found[0].distance:.3f} m" if found else ""
            print(f"{path.name} frame {k}: {len(found)} leaves{nearest}")
        out = {"file": str(path), "detector": args.detector, "frames": records}
        (args.out / f"{path.stem}.json").write_text(json.dumps(out, indent=2))
    return 0

