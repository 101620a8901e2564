"""The leaf detector on real recordings by other people: the four sets in ../shared/data.

Each set is read as `leaftwin perceive` reads it (no manual conversion) with its crop preset,
and scored against labels: the maize and tomato sets' own per-point labels, and our hand labels
of the visible lettuce blades (benchmarks/perception/labels/lettuce.json). The maize seedlings are
also seen as the wrist camera would see them from four sides (`perception.leaf.readers.views`),
each view scored on the leaves it shows.
`run(RealDataConfig)` returns a JSON-ready dict with, per set, the leaves found, duplicates,
false positives, detections on stalks, time per frame (median and worst) and the settings used,
and draws PNG overlays; `leaftwin real-data` prints and writes it.

    python -m benchmarks.perception.real_data --data ../shared/data --json out/real_data.json
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import cKDTree

from perception.leaf import DetectorConfig, detect_leaves_traced
from perception.leaf.readers.clouds import read_cloud
from perception.leaf.readers.images import parse_intrinsics
from perception.leaf.readers.recordings import (
    InputFrame,
    ReadOptions,
    fit_cut,
    read_frames,
    read_pairs,
)
from perception.leaf.readers.views import side_view
from perception.leaf.scoring.labelled import (
    IGNORE,
    owner_in_image,
    owners_by_points,
    rasterize,
    tally,
)
from perception.leaf.scoring.overlay import draw_detections, render_cloud

LABELS = Path(__file__).resolve().parent / "labels" / "lettuce.json"
# ../shared/data beside the repository; LEAFTWIN_DATA names another folder (a second checkout).
DEFAULT_DATA = Path(os.environ.get("LEAFTWIN_DATA",
                                   Path(__file__).resolve().parents[3] / "shared" / "data"))
SETS = ("lettuce-realsense-ply", "lettuce-d435-rgbd", "maize-polycam", "tomatopgt-seedling")
# The D435's colour stream at 640 x 480 (the depth was aligned to colour; K was not saved).
D435_COLOUR_K = "615,615,320,240"
D435_DISTANCE = 2.1  # [m] the camera above the bed (PROVENANCE.md)
TOMATO_LEAVES = "3-6x9-17"  # cotyledons' typical width x length [mm], as explicit ranges
FIT_LIMIT = 0.3  # [s] the goal for the fit and split stage of a frame
# The seedlings seen from the side by the wrist camera: 0.35 m from the stem, in the near band
# (0.2-0.5 m) the detector's defaults are made for, from four sides.
SIDE_DISTANCE = 0.35  # [m]
SIDE_AZIMUTHS = (0.0, 90.0, 180.0, 270.0)  # [deg] about the scan's vertical axis
SCORES = ("leaves", "found", "duplicates", "false_positives", "on_stalk")
SEEDLING_LEAVES = [1, 2, 3, 4]  # the seedlings' leaf labels (their `_leaf_k.ply` files)


@dataclass(frozen=True)
class RealDataConfig:
    """What `run` measures.

    Attributes:
        data: the folder holding the four sets (absent sets are reported as skipped).
        out: folder for the PNG overlays; None draws none.
    """

    data: Path = DEFAULT_DATA
    out: Path | None = None

    def __post_init__(self) -> None:
        if not Path(self.data).is_dir():
            raise ValueError(f"data {self.data}: no such folder (the sets live in "
                             "../shared/data beside the repository)")


def _detect(frame: InputFrame, config: DetectorConfig) -> tuple[list, dict]:
    """Detections and the timing record of one frame."""
    start, cpu = time.perf_counter(), time.process_time()
    trace = detect_leaves_traced(frame.points, frame.colors, config)
    return trace.detections, {
        "seconds": time.perf_counter() - start, "cpu_seconds": time.process_time() - cpu,
        "fit_seconds": trace.seconds.get("fit", 0.0), "points": len(frame.points),
        "detections": len(trace.detections), "capped": trace.capped, "chosen": trace.settings}


def _times(records: list[dict]) -> dict:
    """Median and worst time per frame [s], of the whole detector and its fit stage."""
    fit = [r["fit_seconds"] for r in records]
    total = [r["seconds"] for r in records]
    return {"frames": len(records), "median_seconds": float(np.median(total)),
            "worst_seconds": float(np.max(total)), "median_fit_seconds": float(np.median(fit)),
            "worst_fit_seconds": float(np.max(fit)),
            "frames_over_limit": int(sum(f > FIT_LIMIT for f in fit))}


def _draw(out: Path | None, name: str, image: np.ndarray, found: list, K: np.ndarray,
          polygons: tuple[np.ndarray, ...] | list[np.ndarray] = ()) -> str | None:
    """Writes an overlay PNG (detections, and label outlines in magenta); returns its path."""
    if out is None:
        return None
    picture = draw_detections(image, found, K)
    for polygon in polygons:
        cv2.polylines(picture, [np.rint(polygon).astype(np.int32)], True, (255, 0, 255), 1)
    path = out / f"{name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, data = cv2.imencode(".png", picture[..., ::-1])
    if not ok:
        raise ValueError(f"{path}: the overlay could not be encoded as PNG")
    partial = path.with_name(f".{path.name}.partial")
    partial.write_bytes(data.tobytes())
    os.replace(partial, path)  # a reader never sees half an overlay
    return str(path)


def _crop_score(found: list, crop: dict, project) -> dict:
    """Detections against one labelled crop; `project` maps (M, 3) points to crop pixels."""
    blades = [np.array(b, float) for b in crop["blades"]]
    ignore = [np.array(b, float) for b in crop["ignore"]]
    width, height = crop["size"]
    labels = rasterize(blades, ignore, (height, width))
    if crop.get("unlabelled") == "ignore":
        labels[labels == -1] = -2
    owners, sizes = [], []
    for det in found:
        owner = owner_in_image(det, project(det.points), labels)
        if owner is not None:
            owners.append(owner)
            sizes.append(det.n_points)
    return {"crop": crop["name"], **tally(owners, sizes, list(range(len(blades)))).to_dict()}


def _image_crop(crop: dict) -> dict:
    """A crop given by an image box, with its polygons in the box's own pixels."""
    x0, y0, x1, y1 = crop["box"]
    shift = np.array([x0, y0], float)
    return {**crop, "size": [x1 - x0, y1 - y0],
            "blades": [(np.array(b, float) - shift).tolist() for b in crop["blades"]],
            "ignore": [(np.array(b, float) - shift).tolist() for b in crop["ignore"]]}


def _rendered(crop: dict):
    """Camera-frame points (M, 3) to the pixels of a crop of the rendered cloud."""
    origin, scale = np.array(crop["origin"], float), float(crop["px_per_unit"])
    return lambda p: (p[:, :2] / p[:, 2:] - origin) * scale


def lettuce_ply(folder: Path, labels: dict, out: Path | None) -> dict:
    """The RealSense Viewer clouds: frame and units detected, colours blue first (--bgr)."""
    config = DetectorConfig.for_crop("lettuce")
    records, crops = [], []
    for path in sorted(folder.glob("*.ply")):
        frame = next(read_frames(path, ReadOptions(bgr=True)))
        found, record = _detect(frame, config)
        K, image = render_cloud(frame.points, frame.colors)
        record.update(file=path.name, notes=list(frame.notes),
                      overlay=_draw(out, f"lettuce-ply_{path.stem}", image, found, K))
        records.append(record)
        if path.name == labels["file"]:
            for crop in labels["crops"]:
                crops.append(_crop_score(found, crop, _rendered(crop)))
    return {"crop": "lettuce", "per_frame": records, "labelled_crops": crops, **_times(records),
            "settings": config.describe()}


def lettuce_d435(folder: Path, labels: dict, out: Path | None) -> dict:
    """The top-down D435 pairs at 2.1 m: K of the colour stream (not saved), depth in mm."""
    config = DetectorConfig.for_crop("lettuce", D435_DISTANCE)
    depths = sorted(folder.glob("depthimg_*.png"))
    rgbs = [folder / d.name.replace("depthimg_", "image_") for d in depths]
    K = parse_intrinsics(D435_COLOUR_K)
    records, crops = [], []
    for depth, frame in zip(depths, read_pairs(depths, rgbs, K, 0.001), strict=True):
        found, record = _detect(frame, config)
        polygons = []
        if depth.name == labels["depth"]:
            for crop in labels["crops"]:
                x0, y0 = crop["box"][:2]
                crops.append(_crop_score(found, _image_crop(crop), lambda p, x0=x0, y0=y0: (
                    (p[:, :2] / p[:, 2:]) * [K[0, 0], K[1, 1]] + K[:2, 2] - [x0, y0])))
                polygons += [np.array(b, float) for b in crop["blades"]]
        assert frame.rgbd is not None
        record.update(file=depth.name, overlay=_draw(out, f"lettuce-d435_{depth.stem[9:]}",
                                                     frame.rgbd.rgb, found, K, polygons))
        records.append(record)
    return {"crop": "lettuce", "distance": D435_DISTANCE, "intrinsics": D435_COLOUR_K,
            "per_frame": records, "labelled_crops": crops, **_times(records),
            "settings": config.describe()}


def _scan(path: Path, points_file: np.ndarray, labels: np.ndarray, leaves: list[int],
          stalk: set[int], config: DetectorConfig, out: Path | None, name: str) -> dict:
    """One labelled scan: detect as perceive does, score each detection by its points' labels."""
    frame = next(read_frames(path))
    assert frame.choice is not None
    config, notes = fit_cut(config, frame)
    found, record = _detect(frame, config)
    owners = owners_by_points(found, frame.choice.apply(points_file), labels)
    score = tally(owners, [d.n_points for d in found], leaves, stalk).to_dict()
    side = _from_the_side(frame.points)
    moved = [replace(d, position=side(d.position[None])[0], stem=side(d.stem[None])[0],
                     tip=side(d.tip[None])[0], points=side(d.points)) for d in found]
    K, image = render_cloud(side(frame.points), frame.colors)
    record.update(file=path.name, notes=[*frame.notes, *notes],
                  overlay=_draw(out, name, image, moved, K))
    return {"record": record, "score": score, "settings": config.describe()}


def _from_the_side(points: np.ndarray):
    """Maps a scan's top-down camera frame to a camera beside it (the overlay's view)."""
    middle = np.median(points, axis=0)
    reach = float(np.ptp(points, axis=0).max())
    R = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # down = deeper
    t = np.array([0.0, -middle[2], middle[1] + 2.0 * reach])  # the object 2 spans away
    return lambda p: p @ R.T + t


def _seedling_labels(folder: Path,
                     plant: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """A seedling's points, labels and colours (None where the scan has none).

    Leaf k's label comes from its `_leaf_k.ply` subset; 0 is the stem.
    """
    points, colors = read_cloud(folder / f"15.2.23_{plant}_labeled.ply")
    labels = np.zeros(len(points), np.int64)
    tree = cKDTree(points)
    for path in sorted(folder.glob(f"15.2.23_{plant}_leaf_*.ply")):
        leaf, _ = read_cloud(path)
        labels[tree.query(leaf)[1]] = int(path.stem.rsplit("_", 1)[1])
    return points, labels, colors


def maize(folder: Path, out: Path | None) -> dict:
    """Seedlings 19 and 20 (4 leaves each) and plant 13 (8 strap leaves and a stalk)."""
    config = DetectorConfig.for_crop("maize")
    plants, sides = {}, {}
    for plant in ("19", "20"):
        points, labels, colors = _seedling_labels(folder, plant)
        plants[f"seedling {plant}"] = _scan(folder / f"15.2.23_{plant}_labeled.ply", points,
                                            labels, SEEDLING_LEAVES, {0}, config, out,
                                            f"maize_seedling_{plant}")
        sides[plant] = side_views(plant, points, labels, colors, config, out)
    table = np.loadtxt(folder / "28.2.23_13_edited_no_rgb_labeled.txt")
    plants["plant 13"] = _scan(folder / "28.2.23_13_edited.txt", table[:, :3],
                               table[:, 3].astype(np.int64), list(range(2, 10)), {1}, config,
                               out, "maize_plant_13")
    seedlings = [plants[f"seedling {p}"]["score"] for p in ("19", "20")]
    records = [p["record"] for p in plants.values()]
    records += [v["record"] for views in sides.values() for v in views]
    return {"crop": "maize", "plants": plants, **_times(records),
            "seedlings": {key: sum(s[key] for s in seedlings) for key in SCORES},
            "side_views": {"distance": SIDE_DISTANCE, "azimuths": list(SIDE_AZIMUTHS),
                           "per_view": {p: views for p, views in sides.items()},
                           "found_from_any_side": sum(_found_from_any(v) for v in sides.values()),
                           **_side_totals([v for views in sides.values() for v in views])}}


def side_views(plant: str, points: np.ndarray, labels: np.ndarray, colors: np.ndarray | None,
               config: DetectorConfig, out: Path | None) -> list[dict]:
    """A seedling seen from `SIDE_AZIMUTHS` at `SIDE_DISTANCE`, each view scored on its own.

    `points`, `labels` and `colors` are its scan's (`_seedling_labels`), `plant` its name.

    A leaf counts in a view when the view sees at least `min_cluster_points` of its points;
    a detection on a leaf seen less than that counts neither way. The camera is level, so the
    plant's base is its lowest point (`plant_down`), as a wrist camera's pose would say.
    """
    config = config.with_(plant_down=(0.0, 1.0, 0.0))  # the view is level: down is +y
    views = []
    for azimuth in SIDE_AZIMUTHS:
        view = side_view(points, azimuth, SIDE_DISTANCE)
        seen = labels[view.index]
        leaves = [k for k in SEEDLING_LEAVES
                  if np.count_nonzero(seen == k) >= config.min_cluster_points]
        seen = np.where((seen > 0) & ~np.isin(seen, leaves), IGNORE, seen)
        rgb = colors[view.index] if colors is not None else None
        found, record = _detect(InputFrame(0, None, view.points, rgb), config)
        score = tally(owners_by_points(found, view.points, seen) if found else [],
                      [d.n_points for d in found], leaves, {0}).to_dict()
        K, image = render_cloud(view.points, rgb)
        record.update(file=f"15.2.23_{plant}_labeled.ply", azimuth=azimuth,
                      overlay=_draw(out, f"maize_seedling_{plant}_side_{azimuth:.0f}", image,
                                    found, K))
        views.append({"azimuth": azimuth, "visible_leaves": leaves, "score": score,
                      "record": record})
    return views


def _found_from_any(views: list[dict]) -> int:
    """The leaves of one plant that at least one of its views found."""
    return len({k for v in views for k, n in v["score"]["per_leaf"].items() if n})


def _side_totals(views: list[dict]) -> dict:
    """The side views' scores summed, and the views that found every leaf they saw."""
    totals = {key: sum(v["score"][key] for v in views) for key in SCORES}
    complete = sum(v["score"]["found"] == v["score"]["leaves"] for v in views)
    return {"views": len(views), "views_complete": complete, **totals}


def tomato(folder: Path, out: Path | None) -> dict:
    """Two scans of one seedling; its cotyledons (1-1.7 cm) lie below the avocado prior."""
    result: dict[str, object] = {}
    for crop in ("avocado", TOMATO_LEAVES):
        config = DetectorConfig.for_crop(crop)
        scans = {}
        for path in sorted(folder.glob("BFS_*_annotated_ext.txt")):
            table = np.loadtxt(path)
            organ, instance = table[:, 6].astype(np.int64), table[:, 7].astype(np.int64)
            labels = np.where(np.isin(organ, (1, 3)), 100 * organ + instance, -1)
            labels = np.where(np.isin(organ, (2, 7, 9)), 900, labels)  # junction, stem, stalk
            leaves = sorted(int(v) for v in np.unique(labels) if 0 <= v < 900)
            tag = "avocado" if crop == "avocado" else "explicit"
            scans[path.stem] = _scan(path, table[:, :3], labels, leaves, {900}, config, out,
                                     f"tomato_{path.stem}_{tag}")
        result[crop] = scans
    records = [s["record"] for scans in result.values() for s in scans.values()]  # type: ignore
    return {"crops": result, **_times(records)}


def run(config: RealDataConfig) -> dict:
    """Every set present under `config.data`; the absent ones say so.

    Raises:
        ValueError: when none of the four sets is there.
    """
    data = Path(config.data)
    labels = json.loads(LABELS.read_text())["sets"]
    runners = {
        "lettuce-realsense-ply": lambda f: lettuce_ply(f, labels["lettuce-realsense-ply"],
                                                       config.out),
        "lettuce-d435-rgbd": lambda f: lettuce_d435(f, labels["lettuce-d435-rgbd"], config.out),
        "maize-polycam": lambda f: maize(f, config.out),
        "tomatopgt-seedling": lambda f: tomato(f, config.out),
    }
    present = [name for name in SETS if (data / name).is_dir()]
    if not present:
        raise ValueError(f"data {data}: holds none of the sets {', '.join(SETS)}")
    result: dict[str, object] = {"data": str(data), "fit_limit_seconds": FIT_LIMIT}
    for name in SETS:
        result[name] = runners[name](data / name) if name in present else {
            "skipped": f"{data / name} is absent"}
    return result


def _score_line(label: str, s: dict) -> str:
    """One scored item as text."""
    p = "n/a" if s["precision"] is None else f"{s['precision']:.2f}"
    r = "n/a" if s["recall"] is None else f"{s['recall']:.2f}"
    return (f"  {label}: {s['leaves']} labelled, found {s['found']}, detections "
            f"{s['detections']}, duplicates {s['duplicates']}, false positives "
            f"{s['false_positives']}, on the stalk {s['on_stalk']}; precision {p}, recall {r}")


def _time_line(name: str, s: dict) -> str:
    """A set's timing as text."""
    return (f"{name}: {s['frames']} frames, {1000 * s['median_seconds']:.0f} ms median, "
            f"{1000 * s['worst_seconds']:.0f} ms worst per frame; fit and split stage "
            f"{1000 * s['median_fit_seconds']:.0f} / {1000 * s['worst_fit_seconds']:.0f} ms, "
            f"{s['frames_over_limit']} frame(s) over {1000 * FIT_LIMIT:.0f} ms")


def _side_lines(side: dict) -> list[str]:
    """The seedlings' side views as text."""
    lines = [f"  seedlings from {len(side['azimuths'])} sides at {side['distance']:.2f} m: "
             f"{side['found']} of {side['leaves']} leaves seen, {side['duplicates']} duplicates, "
             f"{side['false_positives']} false positives, {side['on_stalk']} on the stems; "
             f"{side['views_complete']} of {side['views']} views found every leaf they saw, "
             f"{side['found_from_any_side']} leaves found from at least one side"]
    for plant, views in side["per_view"].items():
        lines.append(f"    seedling {plant}: " + ", ".join(
            f"{v['azimuth']:.0f}° {v['score']['found']}/{v['score']['leaves']}"
            + (f" ({v['score']['duplicates']} dup, {v['score']['on_stalk']} stem)"
               if v['score']['duplicates'] or v['score']['on_stalk'] else "")
            for v in views))
    return lines


def format_result(result: dict) -> str:
    """The printed text of a `run` result."""
    lines = [f"real data in {result['data']}"]
    for name in SETS:
        s = result[name]
        if "skipped" in s:
            lines.append(f"{name}: skipped, {s['skipped']}")
            continue
        lines.append(_time_line(name, s))
        for crop in s.get("labelled_crops", []):
            lines.append(_score_line(f"crop '{crop['crop']}'", crop))
        for plant, p in s.get("plants", {}).items():
            lines.append(_score_line(plant, p["score"]))
        if "seedlings" in s:
            seed = s["seedlings"]
            lines.append(f"  seedlings together: {seed['found']} of {seed['leaves']} leaves, "
                         f"{seed['duplicates']} duplicates, {seed['on_stalk']} on the stems")
        if "side_views" in s:
            lines += _side_lines(s["side_views"])
        for crop, scans in s.get("crops", {}).items():
            for scan, p in scans.items():
                lines.append(_score_line(f"{scan}, crop {crop}", p["score"]))
    return "\n".join(lines)


if __name__ == "__main__":
    from leaftwin.cli import main
    raise SystemExit(main(["real-data", *sys.argv[1:]]))
