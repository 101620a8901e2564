"""The point-cloud leaf detector, in the fast order.

Cut by distance, voxels, colour, one neighbour search, outliers, DBSCAN, blade fits, whorl
splitting (every merged cluster of the frame at once), leaf filters, fragments of one leaf
rejoined, petioles, partial leaves, confidence, nearest first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.blades.confidence import with_confidence
from perception.leaf.blades.fragments import rejoin_fragments
from perception.leaf.blades.partial import ZBuffer, mark_partial
from perception.leaf.blades.petiole import attach_petioles
from perception.leaf.cloud.clusters import cluster_leaves
from perception.leaf.cloud.segment import dbscan
from perception.leaf.cloud.stages import (
    check_cloud,
    distance_mask,
    outlier_mask,
    radius_graph,
    voxel_downsample,
)
from perception.leaf.config import DetectorConfig
from perception.leaf.foreground import classify_colors
from perception.leaf.types import LeafDetection, sort_nearest_first


@dataclass
class Trace:
    """A detector run: its detections, seconds per stage [s] and points or items after each.

    `capped` says what the work limits cut short (see `DetectorConfig.max_points` and
    `split_budget`), `settings` what the run chose for itself (the voxel it used, the colour
    filter's hue limit).
    """

    detections: list[LeafDetection] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    capped: dict[str, int] = field(default_factory=dict)
    settings: dict[str, float] = field(default_factory=dict)
    _last: float = field(default_factory=time.perf_counter, repr=False)

    def lap(self, stage: str, count: int) -> None:
        """Records the time since the previous lap under `stage`, and the count after it."""
        now = time.perf_counter()
        self.seconds[stage] = self.seconds.get(stage, 0.0) + now - self._last
        self.counts[stage] = int(count)
        self._last = now


def detect_leaves(
    points: np.ndarray, colors: np.ndarray | None = None, config: DetectorConfig | None = None
) -> list[LeafDetection]:
    """Detects leaves and their 6D pose in a point cloud.

    Args:
        points: (N, 3) points, camera frame (x right, y down, z forward) [m]; NaN/inf rows and
            zero-depth rows are dropped.
        colors: (N, 3) uint8 RGB of the points, or None to skip the colour filter.
        config: detector parameters; None uses `DetectorConfig()`.

    Returns:
        The leaves, nearest first.

    Raises:
        ValueError: on malformed inputs (shapes, dtypes, colours of the wrong length) or config.
    """
    return detect_leaves_traced(points, colors, config).detections


def detect_leaves_traced(
    points: np.ndarray, colors: np.ndarray | None = None, config: DetectorConfig | None = None
) -> Trace:
    """`detect_leaves` that also returns the time and the point count of every stage."""
    config = DetectorConfig() if config is None else config
    if not isinstance(config, DetectorConfig):
        raise ValueError(f"config must be a DetectorConfig; got {type(config).__name__}")
    trace = Trace()
    pts, rgb = check_cloud(points, colors)
    keep = np.flatnonzero(distance_mask(pts, config.cut))  # indices gather faster than a mask
    pts, rgb = pts[keep], (rgb[keep] if rgb is not None else None)
    trace.lap("cut", len(pts))
    pts, rgb = _downsample(pts, rgb, config, trace)
    trace.lap("voxel", len(pts))
    scene = pts  # every colour: the occluders of partial leaves
    off_color = np.zeros((0, 3))
    if rgb is not None and config.use_color:
        classes = classify_colors(rgb, config.color)
        pts, off_color = pts[classes.green], pts[classes.discoloured]
        trace.settings["green_floor_deg"] = classes.green_floor
    trace.lap("color", len(pts))
    graph = radius_graph(pts, config.eps)
    trace.lap("neighbours", len(graph.pairs))
    inlier = outlier_mask(pts, graph, config)
    leafy = pts  # every leaf-coloured point, the petioles' too (too thin to be inliers)
    pts, graph = pts[inlier], graph.subgraph(inlier)
    trace.lap("outliers", len(pts))
    labels = dbscan(graph, config.eps, config.min_points)
    trace.lap("dbscan", int(labels.max(initial=-1)) + 1)
    wood = cKDTree(off_color) if len(off_color) else None
    leaves = cluster_leaves(pts, graph, labels, off_color, wood, config, trace.capped)
    trace.lap("fit", len(leaves))
    if config.rejoin and config.splitter == "whorl":
        if len(leaves) > 1:
            zbuffer = ZBuffer.of(scene, _cell(scene, trace.settings["voxel_m"]))
            leaves = rejoin_fragments(leaves, zbuffer, config, wood)
        trace.lap("rejoin", len(leaves))
    # Without colour the twigs are among the points, and a twig is no petiole.
    if config.petioles and config.splitter == "whorl" and rgb is not None and config.use_color:
        leaves = attach_petioles(leaves, leafy, config.cut_margin)
        trace.lap("petiole", sum(d.petiole_points > 0 for d in leaves))
    if config.partial and config.splitter == "whorl" and leaves:
        leaves = mark_partial(leaves, scene, _cell(scene, trace.settings["voxel_m"]),
                              config.leaf.smallest)
        trace.lap("partial", sum(d.partial for d in leaves))
        leaves = with_confidence(leaves, config.leaf)
    trace.detections = sort_nearest_first(leaves)
    trace.lap("sort", len(leaves))
    return trace


def _downsample(points: np.ndarray, colors: np.ndarray | None, config: DetectorConfig,
                trace: Trace) -> tuple[np.ndarray, np.ndarray | None]:
    """Voxel downsampling, with voxels grown until at most `config.max_points` remain."""
    voxel = config.voxel_size
    points_out, colors_out = voxel_downsample(points, colors, voxel)
    before = len(points)
    for _ in range(6):
        if len(points_out) <= config.max_points:
            break
        trace.capped["points over max_points"] = len(points)
        # A surface's voxel count falls with the voxel's area; voxels finer than the points'
        # spacing change nothing, so double them until they bite.
        bit = before >= 1.3 * len(points_out)
        grow = float(np.sqrt(len(points_out) / config.max_points)) * 1.05
        voxel = (voxel if voxel > 0 else VOXEL_FLOOR) * (max(grow, 1.1) if bit else
                                                         max(grow, 2.0))
        before = len(points_out)
        points_out, colors_out = voxel_downsample(points, colors, voxel)
    trace.settings["voxel_m"] = voxel
    return points_out, colors_out


def _cell(points: np.ndarray, voxel: float) -> float:
    """A z-buffer cell of about 1.5 voxels at the cloud's median depth [-] (normalised)."""
    return 1.5 * max(voxel, VOXEL_FLOOR) / max(float(np.median(points[:, 2])), 1e-3)


VOXEL_FLOOR = 0.002  # [m] the first voxel tried when a preset keeps every point
