"""The point-cloud leaf detector, in the fast order.

Cut by distance, voxels, colour, one neighbour search, outliers, DBSCAN, whorl splitting, blade
fits, leaf filters, nearest first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.blade import fit_blade, leaf_filter
from perception.leaf.config import DetectorConfig
from perception.leaf.pose import BladeFit
from perception.leaf.segment import dbscan
from perception.leaf.stages import (
    check_cloud,
    color_classes,
    distance_mask,
    outlier_mask,
    radius_graph,
    voxel_downsample,
)
from perception.leaf.types import LeafDetection, sort_nearest_first
from perception.leaf.whorl import Part, split_cluster

# Filters a merged whorl fails; a cluster with too few points is not split.
SPLIT_R = None
_SPLITTABLE = ("length", "width", "thickness", "volume", "ratio", "fill")


@dataclass
class Trace:
    """A detector run: its detections, seconds per stage [s] and points or items after each."""

    detections: list[LeafDetection] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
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
    keep = distance_mask(pts, config)
    pts, rgb = pts[keep], (rgb[keep] if rgb is not None else None)
    trace.lap("cut", len(pts))
    pts, rgb = voxel_downsample(pts, rgb, config.voxel_size)
    trace.lap("voxel", len(pts))
    off_color = np.zeros((0, 3))
    if rgb is not None and config.use_color:
        green, discoloured = color_classes(rgb, config)
        pts, off_color = pts[green], pts[discoloured]
    trace.lap("color", len(pts))
    graph = radius_graph(pts, config.eps)
    trace.lap("neighbours", len(graph.pairs))
    inlier = outlier_mask(pts, graph, config)
    pts, graph = pts[inlier], graph.subgraph(inlier)
    trace.lap("outliers", len(pts))
    labels = dbscan(graph, config.eps, config.min_points)
    trace.lap("dbscan", int(labels.max(initial=-1)) + 1)
    wood = cKDTree(off_color) if len(off_color) else None
    leaves = _leaves(pts, graph, labels, off_color, wood, config)
    trace.lap("fit", len(leaves))
    trace.detections = sort_nearest_first(leaves)
    trace.lap("sort", len(leaves))
    return trace


def _leaves(pts, graph, labels, off_color, wood, config) -> list[LeafDetection]:
    """Fits every cluster, splits merged whorls, keeps what passes the leaf filters."""
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(int(labels.max(initial=-1)) + 2))
    out: list[LeafDetection] = []
    for k in range(len(bounds) - 1):
        members = order[bounds[k]:bounds[k + 1]]
        if len(members) < config.min_cluster_points:
            continue
        cluster = pts[members]
        fit = fit_blade(cluster, config, wood=wood)
        whole = fit if fit is not None and not leaf_filter(fit, config) else None
        if not config.split_whorls or (whole is not None and _one_surface(whole, config)):
            parts = [Part(whole, np.arange(len(cluster)))] if whole is not None else []
        else:
            sub = graph.subgraph(labels == k) if config.split_radius <= config.eps else None
            parts = split_cluster(cluster, whole, config, sub, wood)
        for part in parts:
            split = len(part.index) < len(cluster)
            out += _accept(part.fit, cluster[part.index], off_color, config, split)
    return out


def _one_surface(fit: BladeFit, config: DetectorConfig) -> bool:
    """True when a leaf-shaped cluster lies on one smooth surface, so it is not split.

    The allowance grows with the D435i's axial noise, σ_z ∝ z², beyond 0.4 m.
    """
    depth = float(fit.position[2])
    return fit.residual <= config.split_residual * max(1.0, (depth / 0.4) ** 2)


def _discoloured_share(fit: BladeFit, off_color: np.ndarray) -> float:
    """Discoloured points inside the blade's box per blade point [-]."""
    if len(off_color) == 0:
        return 0.0
    local = (off_color - fit.position) @ fit.rotation
    half = np.array([fit.dimensions[0], fit.dimensions[1], max(fit.dimensions[2], 0.01)]) / 2
    inside = np.all(np.abs(local) <= half, axis=1)
    return float(inside.sum()) / max(fit.n_points, 1)


def _accept(fit: BladeFit, part, off_color, config, split: bool) -> list[LeafDetection]:
    """The detection of a blade that passed the filters, unless its box is discoloured."""
    if _discoloured_share(fit, off_color) > config.max_discoloured_share:
        return []
    return [LeafDetection(position=fit.position, rotation=fit.rotation,
                          dimensions=fit.dimensions, stem=fit.stem, tip=fit.tip,
                          n_points=fit.n_points, score=fit.score, split=split, points=part)]
