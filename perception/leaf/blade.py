"""Fits one cluster as a leaf blade (pose, size, stem, tip) and judges it by the leaf filters."""

from __future__ import annotations

import numpy as np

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


def _trim_petiole(points: np.ndarray, config: DetectorConfig) -> tuple[np.ndarray, np.ndarray]:
    """Blade points without a petiole stalk, and the stalk's centroid (empty if none) [m]."""
    centroid, axes = principal_axes(points)
    local = (points - centroid) @ axes
    end, cut = petiole_run(local[:, 0], local[:, 1], config)
    if end == 0:
        return points, np.zeros(0)
    stalk = local[:, 0] < cut if end < 0 else local[:, 0] > cut
    if (~stalk).sum() < 10:
        return points, np.zeros(0)
    return points[~stalk], points[stalk].mean(axis=0)


def _stem_evidence(
    local: np.ndarray, length: float, petiole_u: float | None, hub_u: float | None
) -> float:
    """Signed evidence that the stem lies at low u: petiole, whorl hub, then width profile."""
    evidence = 0.8 * float(np.clip(width_cue(local[:, 0], local[:, 1]) / 0.7, -1.0, 1.0))
    if petiole_u is not None:
        evidence += -2.0 * np.sign(petiole_u)
    if hub_u is not None:
        evidence += -1.2 * float(np.clip(hub_u / (0.25 * length), -1.0, 1.0))
    return evidence


def _orient(normal: np.ndarray, midrib: np.ndarray, center: np.ndarray, upward: float,
            config: DetectorConfig) -> np.ndarray:
    """(3, 3) right-handed frame [midrib, across, normal] with the configured normal side."""
    normal = normal - midrib * (normal @ midrib)
    normal /= np.linalg.norm(normal)
    use_fold = config.normal_sign == "fold" and abs(upward) > _FOLD_EVIDENCE
    flip = upward < 0 if use_fold else normal @ center > 0
    if flip:
        normal = -normal
    return np.column_stack([midrib, np.cross(normal, midrib), normal])


def fit_blade(
    points: np.ndarray, config: DetectorConfig, hub: np.ndarray | None = None
) -> BladeFit | None:
    """Fits a leaf blade to one cluster.

    Args:
        points: (N, 3) the cluster, camera frame [m].
        config: the petiole width and the normal side.
        hub: (3,) centre of the whorl the cluster was split from, or None [m].

    Returns:
        The blade, or None when the cluster is too small or degenerate to fit.
    """
    if len(points) < 10:
        return None
    blade, stalk = _trim_petiole(points, config)
    centroid, axes = align_midrib(blade)
    local = (blade - centroid) @ axes
    length = float(np.ptp(local[:, 0]))
    if length <= 0 or np.ptp(local[:, 1]) <= 0:
        return None
    petiole_u = float((stalk - centroid) @ axes[:, 0]) if stalk.size else None
    hub_u = float((hub - centroid) @ axes[:, 0]) if hub is not None else None
    evidence = _stem_evidence(local, length, petiole_u, hub_u)
    if evidence < 0:
        axes = axes * np.array([-1.0, -1.0, 1.0])
        local = local * np.array([-1.0, -1.0, 1.0])
    return _blade_from_local(blade, centroid, axes, local, evidence, config)


def _blade_from_local(blade, centroid, axes, local, evidence, config) -> BladeFit:
    """Reads centre, stem, tip and frame off the surface fitted in blade coordinates."""
    u, v, h = local[:, 0], local[:, 1], local[:, 2]
    coef = fit_surface(u, v, h)
    _, middle = profile(u, v, 20)
    v0 = float(np.nanmedian(middle[3:-3])) if np.isfinite(middle[3:-3]).any() else 0.0
    u_stem, u_tip = float(u.min()), float(u.max())
    u_mid = 0.5 * (u_stem + u_tip)
    to_cam = lambda p: centroid + axes @ p  # noqa: E731
    center, stem, tip = (to_cam(surface_point(coef, x, v0)) for x in (u_mid, u_stem, u_tip))
    midrib = (tip - stem) / max(np.linalg.norm(tip - stem), 1e-9)
    normal = axes @ surface_normal(coef, u_mid, v0)
    width = float(np.percentile(v, 99.5) - np.percentile(v, 0.5))
    half_l = 0.5 * (u_tip - u_stem)
    upward = (coef[5] * (0.5 * width) ** 2 - coef[3] * half_l**2) * np.sign(normal @ axes[:, 2])
    rotation = _orient(normal, midrib, center, float(upward), config)
    thickness = float(np.percentile(h, 99) - np.percentile(h, 1))
    return BladeFit(
        position=center, rotation=rotation,
        dimensions=(float(np.linalg.norm(tip - stem)), width, thickness),
        stem=stem, tip=tip, n_points=len(blade), score=float(min(abs(evidence) / 2.0, 1.0)),
        fill=fill_ratio(u, v),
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
