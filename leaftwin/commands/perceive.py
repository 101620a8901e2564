"""Leaf perception commands: `perceive` on recordings, `perceive-eval` and `perception-speed`.

`perceive-eval` and `perception-speed` score and time the detectors on twin frames. `perceive`
reads recorded clouds (PLY/PCD) and RealSense recordings (.bag, .db3) and writes the detections
as JSON and PNG overlays. Every command checks its inputs and outputs before any work, and
writes each file atomically, so a bad argument writes nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from leaftwin.arguments import positive_float, positive_int
from leaftwin.outputs import OutputError, output_dir, output_file, write_json, write_png

DETECTORS = ("cloud", "classical", "published")
HINTS = {"millimetres": "pass --scale 0.001 to read it in metres",
         "outside_cut": "pass --distance (camera to canopy) or --max-distance to move the "
                        "background cut",
         "behind": "pass --frame opengl (y up, z toward the viewer) or --frame auto"}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the `perceive-eval`, `perceive` and `perception-speed` subcommands."""
    ev = subparsers.add_parser("perceive-eval", help="score a leaf detector on twin frames")
    ev.add_argument("--setting", choices=("indoor", "field"), default="indoor")
    ev.add_argument("--frames", type=positive_int, default=20, help="number of random wrist views")
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--detector", choices=(*DETECTORS, "all"), default="cloud",
                    help="'all' scores every detector on the same views")
    ev.add_argument("--distance", type=float, nargs=2, metavar=("NEAR", "FAR"),
                    help="camera-to-canopy band [m]; default 0.2-0.3 indoors, 0.2-0.5 in the "
                    "field; 0.5 1.6 for the outdoor clouds of Table 3.1")
    ev.add_argument("--search", action="store_true",
                    help="also search eps x MinPoints per distance band")
    ev.add_argument("--search-frames", type=positive_int, default=6,
                    help="views per band in the search")
    ev.add_argument("--cut-margin", type=float, default=0.010,
                    help="the planner's cut past the blade base [m] (the presets' 0.010)")
    ev.add_argument("--calibrate", action="store_true",
                    help="also fit the detections' confidence on these views")
    ev.add_argument("--json", type=Path, required=True, help="output JSON path")
    ev.set_defaults(func=run_eval)
    _register_perceive(subparsers)
    sp = subparsers.add_parser("perception-speed", help="time the leaf detector on twin frames")
    sp.add_argument("--frames", type=positive_int, default=8, help="twin views to time")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--repeats", type=positive_int, default=3, help="runs per frame (best counts)")
    sp.add_argument("--published-frames", type=positive_int, default=3,
                    help="frames the published order is timed on")
    sp.add_argument("--json", type=Path, default=Path("out/perception/speed.json"),
                    help="output JSON path")
    sp.add_argument("--no-worst-case", action="store_true",
                    help="skip the worst inputs of the fit and split stage")
    sp.add_argument("--data", type=Path, default=None,
                    help="real sets whose lettuce frames join the worst cases (default: "
                    "../shared/data beside the repo, when there)")
    sp.set_defaults(func=run_speed)
    rd = subparsers.add_parser("real-data", help="the leaf detector on the real recordings in "
                               "../shared/data, against their labels")
    rd.add_argument("--data", type=Path, default=None,
                    help="folder of the four sets (default: ../shared/data beside the repo)")
    rd.add_argument("--json", type=Path, default=Path("out/real_data.json"),
                    help="output JSON path")
    rd.add_argument("--out", type=Path, default=Path("out/real_data"),
                    help="folder for the PNG overlays")
    rd.set_defaults(func=run_real_data)


def _register_perceive(subparsers: argparse._SubParsersAction) -> None:
    """Adds `perceive`."""
    pc = subparsers.add_parser("perceive", help="detect leaves in recorded clouds, recordings "
                               "or depth and colour images")
    pc.add_argument("files", nargs="*", type=Path,
                    help=".ply, .pcd, text clouds (.txt, .xyz, ...), .bag or .db3 files")
    pc.add_argument("--detector", choices=DETECTORS, default="cloud")
    pc.add_argument("--crop", default="avocado",
                    help="leaf priors: avocado (default), lettuce, maize, or typical leaf sizes "
                    "W1-W2xL1-L2 in mm (width x length, e.g. 24-86x54-150)")
    pc.add_argument("--distance", type=positive_float, default=None,
                    help="camera-to-canopy distance [m] the preset is chosen for")
    pc.add_argument("--frame", choices=("auto", "opencv", "opengl", "scan"), default="auto",
                    help="axes of a cloud file: opencv (x right, y down, z forward), opengl "
                    "(y up, z toward the viewer: RealSense Viewer), scan (object scan, z up); "
                    "auto detects them")
    pc.add_argument("--bgr", action="store_true", help="colours are stored blue first")
    pc.add_argument("--out", type=Path, default=Path("out/perceive"), help="output folder")
    pc.add_argument("--max-frames", type=positive_int, default=None,
                    help="frames per recording")
    pc.add_argument("--every", type=positive_int, default=1, help="keep one recorded frame in N")
    pc.add_argument("--max-distance", type=positive_float, default=None,
                    help="background cut [m] (default: the preset's, 0.75 near)")
    pc.add_argument("--scale", type=positive_float, default=1.0,
                    help="metres per unit of a cloud file's coordinates (0.001 for mm)")
    pc.add_argument("--depth", type=Path, nargs="+", default=None,
                    help="depth images (16-bit PNG) registered to --rgb")
    pc.add_argument("--rgb", type=Path, nargs="+", default=None, help="colour images")
    pc.add_argument("--intrinsics", default=None, help="fx,fy,cx,cy of the images [px]")
    pc.add_argument("--depth-scale", type=positive_float, default=0.001,
                    help="metres per depth unit (default 0.001: millimetres)")
    pc.set_defaults(func=run_perceive)


def check_file_output(path: Path, flag: str) -> Path:
    """`leaftwin.outputs.output_file`, its message naming the option."""
    try:
        return output_file(path)
    except OutputError as error:
        raise OutputError(f"{flag} {error}") from None


def check_folder_output(path: Path, flag: str) -> Path:
    """`leaftwin.outputs.output_dir`, its message naming the option."""
    try:
        return output_dir(path)
    except OutputError as error:
        raise OutputError(f"{flag} {error}") from None


def run_eval(args: argparse.Namespace) -> int:
    """Renders the views, scores the detector, prints the tables and writes them as JSON."""
    from benchmarks.perception.evaluate import EvalConfig, format_result, run

    distance = tuple(args.distance) if args.distance else None
    config = EvalConfig(setting=args.setting, frames=args.frames, seed=args.seed,
                        detector=args.detector, distance=distance, search=args.search,
                        search_frames=args.search_frames, cut_margin=args.cut_margin,
                        calibrate=args.calibrate)
    check_file_output(args.json, "--json")
    print(_plan(config), file=sys.stderr)
    result = run(config)
    print(format_result(result))
    write_json(args.json, result)
    return 0


def _plan(config) -> str:
    """What `perceive-eval` will do, said before it starts (the search takes minutes)."""
    from benchmarks.perception.evaluate import SEARCH_BANDS, SEARCH_EPS, SEARCH_MIN_POINTS
    from benchmarks.retrieval.words import plural

    line = (f"perceive-eval: {plural(config.frames, 'view')} of the {config.setting} twin, "
            f"{config.detector} detector")
    if config.search:
        line += (f"; then an eps x MinPoints search ({len(SEARCH_EPS)} x "
                 f"{len(SEARCH_MIN_POINTS)} settings) on {plural(config.search_frames, 'view')} "
                 f"in each of {len(SEARCH_BANDS)} distance bands: several minutes a view")
    return line


def one_thread() -> None:
    """Holds the numeric libraries to one thread, as the speed goals are set."""
    for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(variable, "1")  # one core; Open3D reads it when it first loads
    import cv2

    cv2.setNumThreads(1)


def run_real_data(args: argparse.Namespace) -> int:
    """Runs the detector on every real set, prints the scores and writes them as JSON."""
    one_thread()
    from benchmarks.perception.real_data import DEFAULT_DATA, RealDataConfig, format_result, run

    config = RealDataConfig(data=args.data or DEFAULT_DATA, out=args.out)
    check_file_output(args.json, "--json")
    check_folder_output(args.out, "--out")
    result = run(config)
    print(format_result(result))
    write_json(args.json, result)
    return 0


def run_speed(args: argparse.Namespace) -> int:
    """Times the detector on twin frames, prints the report and writes it as JSON."""
    one_thread()
    from benchmarks.perception.real_data import DEFAULT_DATA
    from benchmarks.perception.speed import SpeedConfig, format_report, run

    data = args.data or (DEFAULT_DATA if DEFAULT_DATA.is_dir() else None)
    config = SpeedConfig(frames=args.frames, seed=args.seed, repeats=args.repeats,
                         published_frames=args.published_frames,
                         worst_case=not args.no_worst_case, data=data)
    check_file_output(args.json, "--json")
    result = run(config)
    print(format_report(result))
    write_json(args.json, result)
    return 0


def output_names(paths: list[Path]) -> list[str]:
    """A distinct output name per input: its stem, or more of its path where stems clash.

    `good.ply good.pcd` give `good_ply`, `good_pcd`; `a/cloud.ply b/cloud.ply` give `a_cloud`,
    `b_cloud`. The same file given twice is an error.
    """
    full = [p.resolve() for p in paths]
    for i, path in enumerate(full):
        if path in full[:i]:
            raise ValueError(f"{paths[i]}: given twice")
    names = [p.stem for p in full]
    for name in sorted(set(names)):
        group = [i for i, n in enumerate(names) if n == name]
        if len(group) < 2:
            continue
        suffix = len({full[i].suffix.lower() for i in group}) > 1
        for depth in range(1, max(len(full[i].parts) for i in group) + 1):
            tails = [_tail(full[i], depth, suffix) for i in group]
            if len(set(tails)) == len(tails):
                break
        for i, tail in zip(group, tails, strict=True):
            names[i] = tail
    return [n if names.count(n) == 1 else f"{n}_{k}" for k, n in enumerate(names)]


def _tail(path: Path, depth: int, suffix: bool) -> str:
    """The stem after `depth - 1` parent folders, joined by "_", with the suffix if asked."""
    parents = list(path.parent.parts[1:])[-(depth - 1):] if depth > 1 else []
    stem = f"{path.stem}_{path.suffix.lstrip('.').lower()}" if suffix else path.stem
    return "_".join([*parents, stem])


def _detect(name: str, frame, config) -> tuple[list, dict]:
    """Runs detector `name` on an input frame; returns its leaves and its trace as JSON."""
    from perception.leaf import ClassicalConfig, detect_leaves_classical, detect_leaves_traced
    from perception.leaf.paper.published import detect_leaves_published

    if name == "cloud":
        trace = detect_leaves_traced(frame.points, frame.colors, config)
        return trace.detections, {"seconds": trace.seconds, "capped": trace.capped,
                                  "chosen": trace.settings}
    if name == "published":
        return detect_leaves_published(frame.points, frame.colors, config), {}
    rgbd = frame.rgbd
    classical = ClassicalConfig(cut=config.cut, color=config.color)
    return detect_leaves_classical(rgbd.depth, rgbd.rgb, rgbd.K, classical), {}


def _warn(path: Path, frame, config, said: set[str]) -> list[dict]:
    """Prints each new warning about a frame once per file; returns them all as JSON."""
    from perception.leaf.readers.sanity import cloud_warnings

    out = []
    for warning in cloud_warnings(frame.points, frame.colors, config.cut):
        hint = HINTS.get(warning.code, "")
        out.append({"code": warning.code, "text": warning.text, "hint": hint})
        if warning.code not in said:
            said.add(warning.code)
            print(f"{path}: warning: {warning.text}" + (f"; {hint}" if hint else ""),
                  file=sys.stderr)
    return out


def _config(args: argparse.Namespace, frame):
    """The detector config for a frame: the crop preset, the cut as asked or as a scan needs."""
    from dataclasses import replace

    from perception.leaf import DetectorConfig
    from perception.leaf.readers.recordings import fit_cut

    config = DetectorConfig.for_crop(args.crop, args.distance)
    if args.max_distance is not None:
        return config.with_(cut=replace(config.cut, max_distance=args.max_distance)), []
    return fit_cut(config, frame)


def _frames(source, args: argparse.Namespace):
    """The input frames of one source: a file, or (depth, colour) image pairs."""
    from perception.leaf.readers.images import parse_intrinsics
    from perception.leaf.readers.recordings import ReadOptions, read_frames, read_pairs

    if source == "images":
        return read_pairs(args.depth, args.rgb, parse_intrinsics(args.intrinsics),
                          args.depth_scale, args.bgr)
    options = ReadOptions(scale=args.scale, frame=args.frame, bgr=args.bgr,
                          max_frames=args.max_frames, every=args.every)
    return read_frames(source, options)


def perceive_source(source, name: str, args: argparse.Namespace) -> dict:
    """Detects leaves in every frame of one source, writes its overlays; returns its JSON."""
    from perception.leaf.scoring.overlay import draw_detections, render_cloud

    records: list[dict] = []
    said: set[str] = set()
    for frame in _frames(source, args):
        config, notes = _config(args, frame)
        warnings = _warn(Path(str(source)), frame, config, said)
        found, trace = _detect(args.detector, frame, config)
        if frame.rgbd is None:
            K, image = render_cloud(frame.points, frame.colors)
        else:
            K, image = frame.rgbd.K, frame.rgbd.rgb
        many = frame.rgbd is not None or source == "images"
        png = args.out / (f"{name}_{frame.index:04d}.png" if many else f"{name}.png")
        write_png(png, draw_detections(image, found, K))
        records.append({"frame": frame.index, "stamp": frame.stamp, "points": len(frame.points),
                        "overlay": str(png), "notes": [*frame.notes, *notes],
                        "warnings": warnings, "trace": trace, "settings": config.describe(),
                        "T_camera_file": frame.choice.T_camera_file.tolist()
                        if frame.choice is not None else None,
                        "leaves": [d.to_dict() for d in found]})
        for note in (*frame.notes, *notes):
            print(f"{source} frame {frame.index}: {note}")
        nearest = f", nearest {found[0].distance:.3f} m" if found else ""
        capped = f" (capped: {trace['capped']})" if trace.get("capped") else ""
        print(f"{source} frame {frame.index}: {len(found)} leaves{nearest}{capped}")
    return {"source": str(source) if source != "images" else [str(p) for p in args.depth],
            "detector": args.detector, "crop": args.crop, "frames": records}


def _check_arguments(args: argparse.Namespace) -> None:
    """Raises ValueError for arguments that do not go together, or inputs that are broken."""
    from perception.leaf import DetectorConfig
    from perception.leaf.readers.images import parse_intrinsics
    from perception.leaf.readers.recordings import check_input, check_pairs, is_cloud

    DetectorConfig.for_crop(args.crop, args.distance)  # an unknown crop lists the valid ones
    if not args.files and args.depth is None:
        raise ValueError("give files to read, or --depth images (with --intrinsics)")
    if (args.rgb is not None or args.intrinsics is not None) and args.depth is None:
        raise ValueError("--rgb and --intrinsics go with --depth images")
    if args.depth is not None:
        if args.intrinsics is None:
            raise ValueError("--depth images need --intrinsics fx,fy,cx,cy")
        parse_intrinsics(args.intrinsics)
        check_pairs(args.depth, args.rgb)
    for path in args.files:
        check_input(path)
        if args.detector == "classical" and is_cloud(path):
            raise ValueError(f"{path}: the classical detector needs an RGB-D image; give a "
                             ".bag or .db3 recording or --depth/--rgb images, or use "
                             "--detector cloud")
    if args.detector == "classical" and args.depth is not None and args.rgb is None:
        raise ValueError("the classical detector needs --rgb images beside --depth")
    if args.max_distance is not None and args.max_distance <= 0.1:
        raise ValueError(f"--max-distance {args.max_distance}: must be above the 0.1 m near cut")


def run_perceive(args: argparse.Namespace) -> int:
    """Detects leaves in every frame of every source; writes <name>.json and PNG overlays."""
    from perception.leaf.readers.recordings import is_cloud

    _check_arguments(args)
    sources = list(args.files) + (["images"] if args.depth is not None else [])
    paths = list(args.files) + ([args.depth[0]] if args.depth is not None else [])
    names = output_names(paths)
    check_folder_output(args.out, "--out")
    for source, name in zip(sources, names, strict=True):
        check_file_output(args.out / f"{name}.json", "--out")
        if source != "images" and is_cloud(source):
            check_file_output(args.out / f"{name}.png", "--out")
    for source, name in zip(sources, names, strict=True):
        result = perceive_source(source, name, args)
        write_json(args.out / f"{name}.json", result)
        print(f"{source}: {len(result['frames'])} frame(s) -> {args.out / (name + '.json')}")
    return 0
