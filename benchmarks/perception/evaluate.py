"""Leaf detectors against the twin's ground truth, on frames from random wrist views.

Each view puts the D435i at a random pose looking at the canopy's outer leaves from a distance
drawn in the band (paper: 0.2-0.3 m indoors, 0.2-0.5 m for field sampling, 0.5-1.6 m for the
outdoor clouds of Table 3.1), renders depth, colour and segmentation with the D435i noise, and
scores the detector's leaves against the leaves the segmentation shows. `run(EvalConfig)`
returns a JSON-ready dict; `leaftwin perceive-eval` parses the arguments, prints and writes it.

    python -m benchmarks.perception.evaluate --setting indoor --frames 20 --seed 0 \
        --json out/pe.json
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from benchmarks.retrieval.words import plural
from control.approach import PlanConfig
from control.geometry import invert, look_at
from control.sequencer.queueing import build_queue
from control.streams import Streams
from perception.leaf import ClassicalConfig, DetectorConfig, LeafDetection, detect_leaves
from perception.leaf.blades.confidence import FEATURES, feature_rows, probabilities
from perception.leaf.config import farthest_cut
from perception.leaf.readers.clouds import deproject
from perception.leaf.scoring.calibration import (
    expected_calibration_error,
    fit_logistic,
    reliability,
)
from perception.leaf.scoring.cutter import CutterGeometry
from perception.leaf.scoring.metrics import (
    FrameScore,
    TruthLeaf,
    detection_labels,
    score_frame,
    touching_leaves,
)
from perception.leaf.scoring.report import format_report, summarize

BANDS = {"indoor": (0.2, 0.3), "field": (0.2, 0.5)}
DETECTORS = ("cloud", "classical", "published")
FRAMES_PER_TREE = 4
FARTHEST = farthest_cut()  # [m] views beyond the farthest preset's cut hold no leaf to score
CUT_MARGIN = 0.010  # [m] the presets' [planner] cut_margin (configs/*.toml)


@dataclass(frozen=True)
class EvalConfig:
    """What `run` evaluates.

    Attributes:
        setting: "indoor" or "field" tree.
        frames: random wrist views to render [-].
        seed: seeds the trees, the views and the sensor noise.
        detector: one of DETECTORS, or "all" for each of them on the same views.
        distance: (near, far) camera-to-canopy band [m]; None takes the setting's (BANDS).
        search: also search eps x MinPoints per distance band (SEARCH_BANDS).
        search_frames: views per band in the search [-].
        cut_margin: the planner's cut past the blade base [m], for the candidates and the
            cutter's figures.
        calibrate: also fit the confidence's weights on these views (`calibration`).
    """

    setting: str = "indoor"
    frames: int = 20
    seed: int = 0
    detector: str = "cloud"
    distance: tuple[float, float] | None = None
    search: bool = False
    search_frames: int = 6
    cut_margin: float = CUT_MARGIN
    calibrate: bool = False

    def __post_init__(self) -> None:
        if self.setting not in BANDS:
            raise ValueError(f"setting must be one of {', '.join(BANDS)}; got {self.setting!r}")
        if self.detector not in (*DETECTORS, "all"):
            raise ValueError(f"detector must be one of {', '.join(DETECTORS)}, all; got "
                             f"{self.detector!r}")
        for name in ("frames", "search_frames"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1; got {getattr(self, name)}")
        if self.distance is not None:
            check_band(self.distance)
        if not (math.isfinite(self.cut_margin) and self.cut_margin >= 0):
            raise ValueError(f"cut margin must be a finite length >= 0 [m]; got {self.cut_margin}")

    @property
    def band(self) -> tuple[float, float]:
        """The camera-to-canopy band of the views [m]."""
        return tuple(self.distance) if self.distance else BANDS[self.setting]  # type: ignore


def check_band(band: tuple[float, float]) -> None:
    """Raises ValueError unless 0 < near < far <= FARTHEST [m], naming the typed values."""
    near, far = (float(v) for v in band)
    where = f"distance {near:g} {far:g}"
    if not (math.isfinite(near) and math.isfinite(far)) or near <= 0:
        raise ValueError(f"{where}: NEAR must be a finite distance > 0 [m]")
    if near >= far:
        raise ValueError(f"{where}: NEAR must be below FAR [m]")
    if far > FARTHEST:
        raise ValueError(f"{where}: FAR must be at most {FARTHEST:g} m, the farthest detector "
                         "preset's background cut; views beyond it hold no leaf to score")


def _bar(iterable, total: int, what: str):
    """A progress bar on stderr, off when stderr is not a terminal."""
    return tqdm(iterable, total=total, desc=what, file=sys.stderr, disable=None, leave=False)


Queue = Callable[[list[LeafDetection]], list[bool]]


@dataclass(frozen=True)
class TwinView:
    """One rendered view with its ground truth, camera frame (x right, y down, z forward).

    `queue` says which of a list of detections the sequencer would queue from this view (the
    arm's workspace, `control.sequencer.queueing`), `cutter` is the tool's opening and cut.
    """

    points: np.ndarray  # (N, 3) [m]
    colors: np.ndarray  # (N, 3) uint8
    depth: np.ndarray  # (H, W) [m]
    rgb: np.ndarray  # (H, W, 3) uint8
    K: np.ndarray  # (3, 3) [px]
    labels: np.ndarray  # (H, W) leaf id per pixel, -1 for anything else
    truths: dict[int, TruthLeaf]
    distance: float  # camera to the aimed-at leaf [m]
    queue: Queue | None = None
    cutter: CutterGeometry | None = None


def random_camera_pose(scene, rng: np.random.Generator, distance: float) -> np.ndarray:
    """A wrist pose `distance` [m] from a leaf of the canopy's outer shell, facing it."""
    truths = scene.leaves.ground_truth(scene.data)
    axis_origin = scene.T_world_tree[:3, 3]
    centers = np.array([t.center for t in truths])
    radial = centers[:, :2] - axis_origin[:2]
    r = np.linalg.norm(radial, axis=1)
    outer = np.flatnonzero(r >= np.quantile(r, 0.6))
    target = centers[rng.choice(outer)]
    azimuth = np.arctan2(*(target[:2] - axis_origin[:2])[::-1]) + rng.uniform(-0.6, 0.6)
    elevation = rng.uniform(-0.2, 0.7)  # mostly from above, as the 45°-pitched wrist camera
    out = np.array([np.cos(azimuth) * np.cos(elevation), np.sin(azimuth) * np.cos(elevation),
                    np.sin(elevation)])
    aim = target + rng.normal(0.0, 0.02, 3)
    return look_at(aim + distance * out, aim, rng.uniform(-0.2, 0.2))


def _truths(scene, T_world_camera: np.ndarray, labels, depth, segmentation, K) -> dict:
    """Ground-truth leaves seen in a view, in its camera frame."""
    T_cw = np.linalg.inv(T_world_camera)
    R, t = T_cw[:3, :3], T_cw[:3, 3]
    seen = np.unique(labels[labels >= 0])
    visible = scene.leaves.visible_fraction(segmentation, K, T_world_camera, scene.data, seen)
    branch = np.array([leaf.branch for leaf in scene.tree.leaves])
    touching = touching_leaves(labels, depth, branch)
    all_truths = scene.leaves.ground_truth(scene.data)
    out = {}
    for leaf, vis in zip(seen, visible, strict=True):
        g = all_truths[leaf]
        out[int(leaf)] = TruthLeaf(
            index=int(leaf), center=R @ g.center + t, rotation=R @ g.R, stem=R @ g.blade_base + t,
            tip=R @ g.tip + t, length=g.length, width=g.width, color_class=g.color_class,
            visible=float(vis), touching=int(leaf) in touching,
            petiole_base=R @ g.petiole_base + t)
    return out


def render_view(scene, camera, T_world_camera: np.ndarray, distance: float,
                planner=None, cut_margin: float = CUT_MARGIN) -> TwinView:
    """Renders one view and its ground truth; with the tree's planner, its queue and cutter."""
    labeled = camera.capture_from(T_world_camera, with_rgb=True)
    frame = labeled.frame
    points, pixels = deproject(frame.depth, frame.K)
    seg = labeled.segmentation
    leaf_of_geom = scene.leaves.leaf_of_geom
    labels = np.where(seg >= 0, leaf_of_geom[np.clip(seg, 0, None)], -1)
    truths = _truths(scene, T_world_camera, labels, frame.depth, seg, frame.K)
    colors = frame.rgb.reshape(-1, 3)[pixels]
    queue = cutter = None
    if planner is not None:
        queue = candidate_queue(planner, invert(scene.T_world_base()) @ T_world_camera)
        chamber = scene.physics.tool.chamber
        cutter = CutterGeometry(cut_margin, chamber.half_x, chamber.half_y)
    return TwinView(points, colors, frame.depth, frame.rgb, frame.K, labels, truths, distance,
                    queue, cutter)


def candidate_queue(planner, T_base_camera: np.ndarray) -> Queue:
    """Which detections of a capture at `T_base_camera` the sequencer would queue as candidates.

    The sequencer's own filter (`control.sequencer.queueing.build_queue`, every detection).
    """
    def queue(detections: list[LeafDetection]) -> list[bool]:
        attempts = build_queue(detections, T_base_camera, planner, capture=0)
        chosen = {id(a.detection) for a in attempts if a.candidate}
        return [id(d) in chosen for d in detections]
    return queue


def twin_views(setting: str, n_frames: int, seed: int | Streams,
               band: tuple[float, float], cut_margin: float = CUT_MARGIN) -> Iterator[TwinView]:
    """`n_frames` views, a new tree every FRAMES_PER_TREE, all drawn from `seed`'s streams.

    Tree j is the rig of the streams' trial j (its scene and its camera's depth noise); the
    views' distances and poses come from the stream `views`. The rig's planner cuts
    `cut_margin` [m] past the blade base.
    """
    from sim.config import SceneConfig
    from sim.drivers import twin_rig
    from sim.twin_config import TwinConfig

    streams = Streams(seed)
    rng = streams.rng("views")
    twin = TwinConfig(scene=SceneConfig(setting=setting),
                      planner=PlanConfig(cut_margin=cut_margin))
    scene = camera = planner = None
    for k in range(n_frames):
        if k % FRAMES_PER_TREE == 0:
            rig = twin_rig(twin, streams.trial(k // FRAMES_PER_TREE))
            scene, camera, planner = rig.truth, rig.camera, rig.planner
        distance = float(rng.uniform(*band))
        yield render_view(scene, camera, random_camera_pose(scene, rng, distance), distance,
                          planner, cut_margin)


def detector(name: str, config: DetectorConfig | None) -> Callable[[TwinView], list]:
    """The detector `name` as a function of a view."""
    if name == "cloud":
        return lambda v: detect_leaves(v.points, v.colors, config)
    if name == "published":
        from perception.leaf.paper.published import detect_leaves_published

        return lambda v: detect_leaves_published(v.points, v.colors, config)
    if name == "classical":
        from perception.leaf.paper.classical import detect_leaves_classical

        classical = ClassicalConfig(cut=config.cut) if config else None
        return lambda v: detect_leaves_classical(v.depth, v.rgb, v.K, classical)
    raise ValueError(f"unknown detector {name!r}; choose one of {', '.join(DETECTORS)}")


def score_view(view: TwinView, detections: list[LeafDetection], max_distance: float) -> FrameScore:
    """Scores one view's detections against its ground truth."""
    labels = detection_labels(detections, view.labels, view.K)
    queued = view.queue(detections) if view.queue is not None else None
    return score_frame(detections, labels, view.truths, max_distance=max_distance,
                       geometry=view.cutter, candidates=queued)


def evaluate(views: list[TwinView], name: str, config: DetectorConfig | None = None,
             progress: str | None = None, calibrate: bool = False) -> dict:
    """Runs a detector on the views; returns the summary with the median time per frame [s].

    Views with a cutter also give every matched detection's cutter row, with its frame's index,
    and, with `calibrate`, the confidence's weights fitted on every detection's outcome.
    `progress` names a progress bar on stderr (None: no bar).
    """
    scores, seconds, features = [], [], []
    for view in (_bar(views, len(views), progress) if progress else views):
        cfg = config or DetectorConfig.for_distance(view.distance)
        run = detector(name, cfg)
        start = time.perf_counter()
        detections = run(view)
        seconds.append(time.perf_counter() - start)
        scores.append(score_view(view, detections, cfg.cut.max_distance))
        if calibrate:
            features.append(feature_rows(detections, cfg.leaf))
    summary = summarize(scores)
    if calibrate and "cutter" in summary:
        summary["calibration"] = calibration(features, scores)
    summary["median_seconds"] = float(np.median(seconds)) if seconds else None
    if "cutter" in summary:
        summary["cutter_detections"] = [{"frame": k, **row} for k, s in enumerate(scores)
                                        for row in s.cutter]
    return summary


def calibration(features: list[np.ndarray], scores: list[FrameScore]) -> dict:
    """The confidence's weights fitted on every detection's features and outcome.

    Returns:
        weights by feature name, the detections they were fitted on, and the reliability table
        of the fitted model on those same detections.
    """
    X = np.concatenate(features)
    y = np.array([o["usable"] for s in scores for o in s.outcomes])
    weights = fit_logistic(X, y)
    table = reliability(probabilities(X, weights), y)
    return {"weights": dict(zip(FEATURES, (float(w) for w in weights), strict=True)),
            "detections": len(y), "usable": float(y.mean()) if len(y) else None,
            "reliability": table, "calibration_error": expected_calibration_error(table)}


SEARCH_BANDS = ((0.2, 0.3), (0.3, 0.5), (0.5, 1.0), (1.0, 1.6))
SEARCH_EPS = (0.004, 0.006, 0.009, 0.012, 0.016, 0.022)
SEARCH_MIN_POINTS = (3, 4, 6, 8, 12)


def parameter_search(views_by_band: dict[tuple[float, float], list[TwinView]]) -> list[dict]:
    """Detection rate and false positives over eps × MinPoints, per distance band.

    The rest of each band's preset stays; outlier_radius follows eps (one neighbour search).
    """
    rows = []
    grid = [(band, eps, m) for band in views_by_band for eps in SEARCH_EPS
            for m in SEARCH_MIN_POINTS]
    for band, eps, min_points in _bar(grid, len(grid), "eps x MinPoints search"):
        views = views_by_band[band]
        base = DetectorConfig.for_distance(float(np.mean(band)))
        cfg = base.with_(eps=eps, min_points=min_points,
                         outlier_radius=min(base.outlier_radius, eps),
                         split_radius=max(base.split_radius, eps))
        s = evaluate(views, "cloud", cfg)
        rows.append({"band": list(band), "eps": eps, "min_points": min_points,
                     "detection_rate": s["detection_rate"],
                     "false_positive_rate": s["false_positive_rate"],
                     "median_seconds": s["median_seconds"]})
    return rows


def format_search(rows: list[dict]) -> str:
    """The search as one table per band: detection rate / FP rate per eps × MinPoints."""
    lines = []
    for band in sorted({tuple(r["band"]) for r in rows}):
        mine = [r for r in rows if tuple(r["band"]) == band]
        lines.append(f"band {band[0]:.1f}-{band[1]:.1f} m: detection / false positives")
        lines.append("eps [mm] \\ MinPoints" + "".join(f"{m:>13}" for m in SEARCH_MIN_POINTS))
        for eps in SEARCH_EPS:
            cells = [r for r in mine if r["eps"] == eps]
            text = "".join(f"{_cell(r):>13}" for r in cells)
            lines.append(f"{eps * 1000:>20.0f}{text}")
        best = best_row(mine)
        lines.append(f"best (most found, within {TIE:.0%}, at most {MAX_FP:.0%} false "
                     f"positives, smallest eps): eps {best['eps'] * 1000:.0f} mm, MinPoints "
                     f"{best['min_points']} ({_cell(best)}, {1000 * best['median_seconds']:.0f} "
                     "ms per frame)")
        lines.append("")
    return "\n".join(lines)


MAX_FP = 0.10  # the target's false-positive share


TIE = 0.01  # detection rates this close count as equal (a few views per band)


def best_row(rows: list[dict]) -> dict:
    """The search row that finds most leaves with at most MAX_FP false positives.

    Rows within TIE of the most found count as ties; of those the smallest eps wins (the
    neighbour search grows with eps²), then the fewest false positives.
    """
    ok = [r for r in rows if (r["false_positive_rate"] or 0.0) <= MAX_FP] or rows
    top = max(r["detection_rate"] or 0.0 for r in ok)
    ties = [r for r in ok if (r["detection_rate"] or 0.0) >= top - TIE - 1e-9]
    return min(ties, key=lambda r: (r["eps"], r["false_positive_rate"] or 0.0,
                                    -(r["detection_rate"] or 0.0)))


def _cell(row: dict) -> str:
    det, fp = row["detection_rate"], row["false_positive_rate"]
    if det is None:
        return "n/a"
    return f"{100 * det:.0f}/{100 * (fp or 0):.0f}%"


def run(config: EvalConfig, detector_config: DetectorConfig | None = None) -> dict:
    """The evaluation behind `leaftwin perceive-eval`.

    Args:
        config: what to evaluate.
        detector_config: one detector config for every view; None takes the preset for each
            view's distance (`DetectorConfig.for_distance`).

    Returns:
        JSON-ready: the config; "all" and "candidates", the first detector's cutter figures
        for every matched detection and for those the sequencer would queue (see
        `perception.leaf.scoring.cutter.summarize_cutter`); "summary" (the first detector's,
        with each matched detection's cutter row in "cutter_detections") and "summaries" by
        detector; and "search" rows when asked for.

    Raises:
        ValueError: when no view holds an eligible leaf (nothing to score).
    """
    band = config.band
    views = list(_bar(twin_views(config.setting, config.frames, config.seed, band,
                                 config.cut_margin), config.frames, "rendering views"))
    names = DETECTORS if config.detector == "all" else (config.detector,)
    summaries = {each: evaluate(views, each, detector_config, progress=f"{each} detector",
                                calibrate=config.calibrate and each == "cloud")
                 for each in names}
    if not summaries[names[0]]["eligible"]:
        raise ValueError(f"distance {band[0]:g} {band[1]:g}: no view holds a leaf inside the "
                         "detector's cut; nothing to score")
    first = summaries[names[0]]
    result = {"setting": config.setting, "detector": config.detector, "frames": config.frames,
              "seed": config.seed, "band": list(band), "cut_margin": config.cut_margin,
              **first.get("cutter", {}), "summary": first, "summaries": summaries}
    if "calibration" in first:
        result["calibration"] = first["calibration"]
    if config.search:
        per_band = {b: list(twin_views(config.setting, config.search_frames,
                                         Streams(config.seed).child("search"), b))
                    for b in _bar(SEARCH_BANDS, len(SEARCH_BANDS), "search views")}
        result["search"] = parameter_search(per_band)
        result["search_frames"] = config.search_frames
    return result


def format_result(result: dict) -> str:
    """The printed text of a `run` result: one report per detector, then the search."""
    setting, band = result["setting"], result["band"]
    theirs = "indoor" if setting == "indoor" else "outdoor"
    texts = [f"perceive-eval: {name} detector, {setting}, {plural(result['frames'], 'frame')} at "
             f"{band[0]:.2f}-{band[1]:.2f} m, seed {result['seed']}, median "
             f"{1000 * summary['median_seconds']:.0f} ms per frame\n"
             + format_report(summary, theirs)
             for name, summary in result["summaries"].items()]
    if "calibration" in result:
        c = result["calibration"]
        weights = ", ".join(f"{k} {v:+.3f}" for k, v in c["weights"].items())
        texts.append(f"confidence fitted on {c['detections']} detections ({c['usable']:.1%} "
                     f"usable): {weights}; mean |predicted - observed| "
                     f"{c['calibration_error']:.3f} on them")
    if "search" in result:
        texts.append(f"eps / MinPoints search (cloud detector, "
                     f"{plural(result['search_frames'], 'view')} per band)\n"
                     + format_search(result["search"]))
    return "\n\n".join(texts)


if __name__ == "__main__":
    from leaftwin.cli import main
    raise SystemExit(main(["perceive-eval", *sys.argv[1:]]))
