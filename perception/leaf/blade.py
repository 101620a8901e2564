"""Fits one cluster as a leaf blade (pose, size, stem, tip) and judges it by the leaf filters."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.config import DetectorConfig
from perception.leaf.pose import (
    BladeFit,
    align_midrib,
    fill_ratio,
    fit_surface,
    petiole_run,
    principal_axes,
    profile,
    surface_normal,
    surface_point,
    width_cue,
)

_FOLD_EVIDENCE = 0.0008  # [m] fold rise plus droop fall that decides the upper side
_WOOD_REACH = 0.06  # [m] bark farther than this from both ends says nothing


def _trim_petiole(
    points: np.ndarray, config: DetectorConfig
) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """Cuts a petiole stalk off a cluster.

    Returns:
        The blade points, the stalk's centroid (empty if none) [m], and the points' principal
        frame (centroid, axes, local points) when nothing was cut, for reuse.
    """
    centroid, axes = principal_axes(points)
    local = (points - centroid) @ axes
    end, cut = petiole_run(local[:, 0], local[:, 1], config)
    stalk = (local[:, 0] < cut if end < 0 else local[:, 0] > cut) if end else None
    if stalk is None or (~stalk).sum() < 10:
        return points, np.zeros(0), (centroid, axes, local)
    return points[~stalk], points[stalk].mean(axis=0), None


def _wood_cue(blade: np.ndarray, u: np.ndarray, wood: cKDTree | None) -> float:
    """Evidence that the stem is at low u: that end is nearer the branch's bark [-1, 1]."""
    if wood is None or wood.n == 0:
        return 0.0
    reach = np.ptp(u) * 0.15
    near_low, _ = wood.query(blade[u <= u.min() + reach], distance_upper_bound=_WOOD_REACH)
    near_high, _ = wood.query(blade[u >= u.max() - reach], distance_upper_bound=_WOOD_REACH)
    low, high = min(near_low.min(), _WOOD_REACH), min(near_high.min(), _WOOD_REACH)
    return float(np.clip((high - low) / 0.03, -1.0, 1.0))


def _stem_evidence(blade, local, width, length, petiole_u, hub_u, wood) -> float:
    """Signed evidence that the stem lies at low u.

    Cues, weighted by how often each was right on the twin: a petiole stalk at one end, the
    end nearer the bark of the branch, the side toward a whorl's hub, and the width profile.
    """
    evidence = 0.8 * float(np.clip(width_cue(width) / 0.7, -1.0, 1.0))
    evidence += 1.0 * _wood_cue(blade, local[:, 0], wood)
    if petiole_u is not None:
        evidence += -1.5 * np.sign(petiole_u)
    if hub_u is not None:
        evidence += -1.2 * float(np.clip(hub_u / (0.25 * length), -1.0, 1.0))
    return float(evidence)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow on single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _orient(normal: np.ndarray, midrib: np.ndarray, center: np.ndarray, upward: float,
            config: DetectorConfig) -> np.ndarray:
    """(3, 3) right-handed frame [midrib, across, normal] with the configured normal side."""
    normal = normal - midrib * (normal @ midrib)
    normal /= np.linalg.norm(normal)
    use_fold = config.normal_sign == "fold" and abs(upward) > _FOLD_EVIDENCE
    flip = upward < 0 if use_fold else normal @ center > 0
    if flip:
        normal = -normal
    return np.column_stack([midrib, _cross(normal, midrib), normal])


def fit_blade(
    points: np.ndarray, config: DetectorConfig, hub: np.ndarray | None = None,
    wood: cKDTree | None = None,
) -> BladeFit | None:
    """Fits a leaf blade to one cluster.

    Args:
        points: (N, 3) the cluster, camera frame [m].
        config: the petiole width and the normal side.
        hub: (3,) centre of the whorl the cluster was split from, or None [m].
        wood: KD-tree of the bark-coloured points (the branches), or None.

    Returns:
        The blade, or None when the cluster is too small or degenerate to fit.
    """
    if len(points) < 10:
        return None
    blade, stalk, frame = _trim_petiole(points, config)
    centroid, axes, local = align_midrib(blade, frame)
    length = float(np.ptp(local[:, 0]))
    if length <= 0 or np.ptp(local[:, 1]) <= 0:
        return None
    width, middle = profile(local[:, 0], local[:, 1], 20)
    petiole_u = float((stalk - centroid) @ axes[:, 0]) if stalk.size else None
    hub_u = float((hub - centroid) @ axes[:, 0]) if hub is not None else None
    evidence = _stem_evidence(blade, local, width, length, petiole_u, hub_u, wood)
    core = middle[3:-3][np.isfinite(middle[3:-3])]
    v0 = float(np.median(core)) if len(core) else 0.0
    if evidence < 0:  # half a turn about the normal puts the stem at low u
        axes = axes * np.array([-1.0, -1.0, 1.0])
        local = local * np.array([-1.0, -1.0, 1.0])
        v0 = -v0
    return _blade_from_local(blade, centroid, axes, local, v0, evidence, config)


def _blade_from_local(blade, centroid, axes, local, v0, evidence, config) -> BladeFit:
    """Reads centre, stem, tip and frame off the surface fitted in blade coordinates."""
    u, v, h = local[:, 0], local[:, 1], local[:, 2]
    coef, residual = fit_surface(u, v, h)
    u_stem, u_tip = float(u.min()), float(u.max())
    u_mid = 0.5 * (u_stem + u_tip)
    keys = np.stack([surface_point(coef, x, v0) for x in (u_mid, u_stem, u_tip)])
    center, stem, tip = centroid + keys @ axes.T
    midrib = (tip - stem) / max(float(np.linalg.norm(tip - stem)), 1e-9)
    normal = axes @ surface_normal(coef, u_mid, v0)
    v_lo, v_hi = np.percentile(v, [0.5, 99.5])
    h_lo, h_hi = np.percentile(h, [1.0, 99.0])
    width = float(v_hi - v_lo)
    half_l = 0.5 * (u_tip - u_stem)
    upward = (coef[5] * (0.5 * width) ** 2 - coef[3] * half_l**2) * np.sign(normal @ axes[:, 2])
    return BladeFit(
        position=center, rotation=_orient(normal, midrib, center, float(upward), config),
        dimensions=(float(np.linalg.norm(tip - stem)), width, float(h_hi - h_lo)),
        stem=stem, tip=tip, n_points=len(blade), score=float(min(abs(evidence) / 2.0, 1.0)),
        fill=fill_ratio(u, v), residual=residual,
    )


def leaf_filter(fit: BladeFit, config: DetectorConfig) -> str:
    """Why a fitted cluster is not a leaf, or "" when it passes every filter.

    The filters of the seed: number of points, box volume and leaf ratio, plus the blade's
    length, width, thickness and fill.
    """
    length, width, thickness = fit.dimensions
    checks = (
        (fit.n_points >= config.min_cluster_points, "points"),
        (config.length[0] <= length <= config.length[1], "length"),
        (config.width[0] <= width <= config.width[1], "width"),
        (thickness <= config.max_thickness, "thickness"),
        (config.volume[0] <= length * width * thickness <= config.volume[1], "volume"),
        (config.ratio[0] <= length / max(width, 1e-9) <= config.ratio[1], "ratio"),
        (fit.fill >= config.min_fill, "fill"),
    )
    return next((reason for ok, reason in checks if not ok), "")
