"""Times `detect_leaves` on 848 × 480 twin clouds on one core, stage by stage.

Also times the same frames through the published order (Open3D: outlier removal on the full
cloud, then the cut, then DBSCAN) and reports the ratio, and how the time grows with the number
of points (random subsets of each cloud). The dissertation: 5.6 s mean on an i7-10710U.
`run(SpeedConfig)` returns a JSON-ready dict; `leaftwin perception-speed` parses the arguments,
prints and writes it.
For one-thread figures start it with OMP_NUM_THREADS=1 (BLAS reads it when NumPy loads).

    OMP_NUM_THREADS=1 python -m benchmarks.perception.speed --frames 8 --json out/speed.json
"""

from __future__ import annotations

import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.leaf import DetectorConfig, Trace, detect_leaves_traced
from perception.leaf.paper.published import detect_leaves_published

STAGES = ("cut", "voxel", "color", "neighbours", "outliers", "dbscan", "fit", "rejoin", "petiole",
          "partial", "sort")
DISSERTATION_SECONDS = 5.6  # mean per cloud on an i7-10710U
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class SpeedConfig:
    """What `run` times.

    Attributes:
        frames: twin views, half indoors and half in the field [-].
        seed: seeds the views.
        repeats: runs per frame; each frame's best counts [-].
        published_frames: frames the (slow) published order is timed on [-].
        worst_case: also time the worst inputs for the fit and split stage (`worst_cases`).
        data: the real sets' folder (../shared/data); its lettuce frames join the worst cases
            when present.
    """

    frames: int = 8
    seed: int = 0
    repeats: int = 3
    published_frames: int = 3
    worst_case: bool = True
    data: Path | None = None

    def __post_init__(self) -> None:
        for name in ("frames", "repeats", "published_frames"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1; got {getattr(self, name)}")
        if self.published_frames > self.frames:
            raise ValueError(f"published_frames ({self.published_frames}) must be at most "
                             f"frames ({self.frames})")


def frames(n_frames: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """(points, colors, distance) of twin views, half indoors and half in the field."""
    from benchmarks.perception.evaluate import BANDS, twin_views

    out = []
    for setting, count in (("indoor", (n_frames + 1) // 2), ("field", n_frames // 2)):
        for view in twin_views(setting, count, seed, BANDS[setting]):
            out.append((view.points, view.colors, view.distance))
    return out


def _best_of(points: np.ndarray, colors: np.ndarray | None, config: DetectorConfig,
             repeats: int) -> tuple[float, Trace, float]:
    """The fastest of `repeats` runs: wall-clock [s], its trace, and its CPU time [s]."""
    best: tuple[float, Trace, float] | None = None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        trace = detect_leaves_traced(points, colors, config)
        elapsed, used = time.perf_counter() - start, time.process_time() - start_cpu
        if best is None or elapsed < best[0]:
            best = (elapsed, trace, used)
    assert best is not None
    return best


def time_detector(clouds, config: DetectorConfig, repeats: int) -> dict:
    """Median seconds per frame and per stage; each frame's best of `repeats` runs.

    Wall-clock and CPU (process) time are both kept: on a shared machine the CPU time is the
    steadier measure of the detector's own work.
    """
    totals, cpu, points = [], [], []
    stages: dict[str, list[float]] = {s: [] for s in STAGES}
    for pts, rgb, _ in clouds:
        elapsed, trace, used = _best_of(pts, rgb, config, repeats)
        totals.append(elapsed)
        cpu.append(used)
        for stage in STAGES:
            stages[stage].append(trace.seconds.get(stage, 0.0))
        points.append(trace.counts.get("cut", 0))
    return {"median_seconds": float(np.median(totals)), "mean_seconds": float(np.mean(totals)),
            "median_cpu_seconds": float(np.median(cpu)), "max_seconds": float(np.max(totals)),
            "points_in": int(np.median([len(c[0]) for c in clouds])),
            "points_after_cut": int(np.median(points)),
            "stage_median_seconds": {s: float(np.median(v)) for s, v in stages.items()}}


def time_published(clouds, config: DetectorConfig) -> dict:
    """Median seconds per frame of the published order, and per stage."""
    totals = []
    stages: dict[str, list[float]] = {}
    for pts, rgb, _ in clouds:
        seconds: dict[str, float] = {}
        start = time.perf_counter()
        detect_leaves_published(pts, rgb, config, seconds)
        totals.append(time.perf_counter() - start)
        for k, v in seconds.items():
            stages.setdefault(k, []).append(v)
    return {"median_seconds": float(np.median(totals)), "mean_seconds": float(np.mean(totals)),
            "stage_median_seconds": {k: float(np.median(v)) for k, v in stages.items()}}


def growth(clouds, config: DetectorConfig, shares=(0.125, 0.25, 0.5, 1.0), seed: int = 0):
    """Median time against the number of input points, over random subsets of each cloud."""
    rng = np.random.default_rng(seed)
    rows = []
    for share in shares:
        subsets = []
        for pts, rgb, d in clouds:
            keep = np.sort(rng.choice(len(pts), int(share * len(pts)), replace=False))
            subsets.append((pts[keep], rgb[keep], d))
        result = time_detector(subsets, config, repeats=1)
        rows.append({"share": share, "points_in": result["points_in"],
                     "median_seconds": result["median_seconds"]})
    n = np.log([r["points_in"] for r in rows])
    t = np.log([r["median_seconds"] for r in rows])
    exponent = float(np.polyfit(n, t, 1)[0]) if len(rows) > 1 else float("nan")
    return {"rows": rows, "exponent": exponent}


def calibration(repeats: int = 7) -> float:
    """Median seconds of a fixed NumPy/SciPy workload, to compare machines and moments.

    A shared machine's speed drifts; the detector's times scale roughly with this one.
    """
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(0)
    points = rng.uniform(0.0, 0.3, (20000, 3))
    values = rng.random(500000)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        cKDTree(points).query_pairs(0.006, output_type="ndarray")
        np.sort(values)
        np.bincount(rng.integers(0, 1000, 200000), minlength=1000)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def _bumps(size: tuple[int, int], seed: int) -> np.ndarray:
    """A frame-filling bumpy surface at 0.4 m (creases everywhere, one huge cluster) [m]."""
    from perception.leaf.readers.clouds import deproject

    w, h = size
    f = 423.0 * w / 848.0
    K = np.array([[f, 0.0, (w - 1) / 2], [0.0, f, (h - 1) / 2], [0.0, 0.0, 1.0]])
    v, u = np.mgrid[0:h, 0:w] / f
    rng = np.random.default_rng(seed)
    depth = 0.4 + 0.015 * np.sin(u * 70.0) * np.sin(v * 70.0) + rng.normal(0, 0.0008, (h, w))
    return deproject(depth, K)[0]


def worst_cases(clouds, data: Path | None, seed: int) -> dict[str, list]:
    """Inputs that make the fit and split stage work hardest, named, each with its preset.

    Twin frames without colour (every branch a candidate), a frame-filling bumpy surface at
    848 x 480 and 640 x 480 without colour, and, when the real sets are there, the lettuce
    frames at 2.1 m (D435, with and without colour) and 0.5 m (the Viewer's clouds).
    """
    cases: dict[str, list] = {
        "twin frames without colour": [(p, None, DetectorConfig()) for p, _, _ in clouds],
        "bumpy surface 848 x 480, no colour": [(_bumps((848, 480), seed), None,
                                                DetectorConfig())],
        "bumpy surface 640 x 480, no colour": [(_bumps((640, 480), seed), None,
                                                DetectorConfig())],
    }
    if data is not None and (data / "lettuce-d435-rgbd").is_dir():
        from benchmarks.perception.real_data import D435_COLOUR_K, D435_DISTANCE
        from perception.leaf.readers.images import parse_intrinsics
        from perception.leaf.readers.recordings import read_pairs

        folder = data / "lettuce-d435-rgbd"
        depths = sorted(folder.glob("depthimg_*.png"))
        rgbs = [folder / d.name.replace("depthimg_", "image_") for d in depths]
        lettuce = DetectorConfig.for_crop("lettuce", D435_DISTANCE)
        frames_ = list(read_pairs(depths, rgbs, parse_intrinsics(D435_COLOUR_K), 0.001))
        cases["lettuce D435 640 x 480, colour"] = [(f.points, f.colors, lettuce) for f in frames_]
        cases["lettuce D435 640 x 480, no colour"] = [(f.points, None, lettuce) for f in frames_]
    if data is not None and (data / "lettuce-realsense-ply").is_dir():
        from perception.leaf.readers.recordings import ReadOptions, read_frames

        clouds_ = [next(read_frames(path, ReadOptions(bgr=True))) for path in
                   sorted((data / "lettuce-realsense-ply").glob("*.ply"))]
        lettuce = DetectorConfig.for_crop("lettuce")
        cases["lettuce Viewer clouds, colour"] = [(f.points, f.colors, lettuce) for f in clouds_]
        cases["lettuce Viewer clouds, no colour"] = [(f.points, None, lettuce) for f in clouds_]
    return cases


def time_worst(cases: dict[str, list], repeats: int) -> dict[str, dict]:
    """Per case: median and worst fit-stage and total seconds, and what the limits capped."""
    out = {}
    for name, inputs in _bar(cases.items(), len(cases), "worst cases"):
        fit, total, cpu = [], [], []
        capped: dict[str, int] = {}
        for points, colors, config in inputs:
            elapsed, trace, used = _best_of(points, colors, config, repeats)
            fit.append(trace.seconds.get("fit", 0.0))
            total.append(elapsed)
            cpu.append(used)
            for key in trace.capped:
                capped[key] = capped.get(key, 0) + 1
        out[name] = {"frames": len(inputs), "median_fit_seconds": float(np.median(fit)),
                     "worst_fit_seconds": float(np.max(fit)),
                     "median_seconds": float(np.median(total)),
                     "worst_seconds": float(np.max(total)),
                     "worst_cpu_seconds": float(np.max(cpu)), "frames_capped": capped}
    return out


def _bar(iterable, total: int, what: str):
    """A progress bar on stderr, off when stderr is not a terminal."""
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=what, file=sys.stderr, disable=None, leave=False)


def run(config: SpeedConfig) -> dict:
    """The benchmark: results dict (see the module docstring)."""
    clouds = frames(config.frames, config.seed)
    detector = DetectorConfig()
    detect_leaves_traced(*clouds[0][:2], detector)  # warm caches and imports
    fast = time_detector(clouds, detector, config.repeats)
    few = clouds[:config.published_frames]
    fast_few = time_detector(few, detector, repeats=1)
    fast_one = time_detector(few[:1], detector, repeats=1)
    same_voxels = time_published(few, detector)
    as_published = time_published(few[:1], detector.with_(voxel_size=0.0))
    return {
        "machine": {"processor": platform.processor() or platform.machine(),
                    "python": platform.python_version(),
                    "threads": {v: os.environ.get(v, "unset") for v in THREAD_VARIABLES}},
        "frames": len(clouds), "resolution": [848, 480], "detector": fast,
        "growth": growth(clouds, detector, seed=config.seed),
        "published_same_voxels": {**same_voxels, "frames": len(few),
                                  "ratio": same_voxels["median_seconds"]
                                  / fast_few["median_seconds"]},
        "published_no_downsampling": {**as_published, "frames": 1,
                                      "ratio": as_published["median_seconds"]
                                      / fast_one["median_seconds"]},
        "dissertation_mean_seconds": DISSERTATION_SECONDS,
        "calibration_seconds": calibration(),
        "worst_case": (time_worst(worst_cases(clouds, config.data, config.seed),
                                  config.repeats) if config.worst_case else None),
    }


def _threads(threads: dict[str, str]) -> str:
    """"one thread" when OMP_NUM_THREADS is 1, else what it was."""
    omp = threads.get("OMP_NUM_THREADS", "unset")
    return "one thread" if omp == "1" else f"OMP_NUM_THREADS {omp}"


def _worst_lines(worst: dict[str, dict]) -> list[str]:
    """The worst cases as text."""
    lines = ["worst cases for the fit and split stage (goal: at most 300 ms per frame):"]
    for name, w in worst.items():
        capped = ", ".join(f"{k} in {v}" for k, v in w["frames_capped"].items()) or "nothing"
        lines.append(f"  {name} ({w['frames']} frames): fit and split median "
                     f"{1000 * w['median_fit_seconds']:.0f} ms, worst "
                     f"{1000 * w['worst_fit_seconds']:.0f} ms; whole frame worst "
                     f"{1000 * w['worst_seconds']:.0f} ms; capped: {capped}")
    return lines


def format_report(result: dict) -> str:
    """The benchmark as text."""
    det = result["detector"]
    lines = [
        f"detect_leaves on {result['frames']} twin frames (848 x 480, "
        f"{_threads(result['machine']['threads'])}, {result['machine']['processor']}): median "
        f"{1000 * det['median_seconds']:.1f} ms, "
        f"mean {1000 * det['mean_seconds']:.1f} ms, max {1000 * det['max_seconds']:.1f} ms, "
        f"median CPU time {1000 * det['median_cpu_seconds']:.1f} ms "
        f"(dissertation: {result['dissertation_mean_seconds']:.1f} s mean)",
        f"points in {det['points_in']}, after the cut {det['points_after_cut']} (medians)",
        f"calibration workload {1000 * result['calibration_seconds']:.1f} ms (to compare "
        "machines: times scale with it)",
        "stage medians [ms]: " + ", ".join(
            f"{k} {1000 * v:.1f}" for k, v in det["stage_median_seconds"].items()),
        "growth with the number of points: " + ", ".join(
            f"{r['points_in']} pts {1000 * r['median_seconds']:.1f} ms"
            for r in result["growth"]["rows"])
        + f"; time ~ N^{result['growth']['exponent']:.2f}",
    ]
    for key, label in (("published_same_voxels", "published order, same voxels"),
                       ("published_no_downsampling", "published order, no downsampling")):
        pub = result[key]
        stages = ", ".join(f"{k} {1000 * v:.0f}" for k, v in pub["stage_median_seconds"].items())
        lines.append(f"{label} ({pub['frames']} frames): median "
                     f"{1000 * pub['median_seconds']:.0f} ms = {pub['ratio']:.1f} x "
                     f"detect_leaves [ms: {stages}]")
    if result.get("worst_case"):
        lines += _worst_lines(result["worst_case"])
    return "\n".join(lines)


if __name__ == "__main__":
    from leaftwin.cli import main
    raise SystemExit(main(["perception-speed", *sys.argv[1:]]))
