"""Strap leaves (maize, grasses, seedlings): each branch that leaves a plant's main axis.

`perception.leaf.split.branches` cuts a plant into branches; here each leaf branch is measured along
its own length (`fit_strap`), so an arched or twisted strap leaf is one leaf of its true length
rather than leaf-sized pieces, and the main axis (stalk, stem) is never a leaf.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.config import DetectorConfig
from perception.leaf.split.branches import BUMP_RADII, Branches, follow_branches
from perception.leaf.types import LeafDetection


@dataclass(frozen=True)
class StrapFit:
    """A strap leaf measured along its branch, camera frame [m].

    Attributes:
        position: (3,) centre of the middle cross-section.
        rotation: (3, 3) columns: midrib direction at the middle (stem to tip), across, normal
            (toward the camera).
        length: geodesic length from the base of the branch to its tip [m].
        width: median cross-section width [m].
        thickness: twice the RMS distance of the middle cross-section from its plane [m].
        stem: (3,) centre of the branch's first cross-section.  tip: (3,) of its last.
    """

    position: np.ndarray
    rotation: np.ndarray
    length: float
    width: float
    thickness: float
    stem: np.ndarray
    tip: np.ndarray


def fit_strap(points: np.ndarray, distance: np.ndarray, band_width: float) -> StrapFit | None:
    """Measures one strap leaf from its points and their geodesic distances from the base.

    Args:
        points: (M, 3) the leaf's points [m].
        distance: (M,) their geodesic distance from the plant's base [m].
        band_width: width of the cross-sections along the distance [m].

    Returns:
        The fit, or None for a branch shorter than three cross-sections.
    """
    low, high = np.percentile(distance, [2.0, 98.0])
    bands = np.floor((distance - low) / band_width).astype(np.int64)
    n = int(np.floor((high - low) / band_width)) + 1
    if n < 3:
        return None
    centres = [points[bands == b].mean(axis=0) if (bands == b).any() else None for b in range(n)]
    radii = [np.linalg.norm(points[bands == b] - c, axis=1).max() for b, c in
             enumerate(centres) if c is not None and (bands == b).sum() >= 3]
    mid = n // 2
    near = [c for c in centres[max(mid - 2, 0):mid + 3] if c is not None]
    midrib = near[-1] - near[0]
    midrib /= max(float(np.linalg.norm(midrib)), 1e-12)
    middle = points[np.abs(bands - mid) <= 1]
    local = middle - middle.mean(axis=0)
    local -= np.outer(local @ midrib, midrib)
    across = np.linalg.eigh(local.T @ local)[1][:, -1]
    normal = np.cross(midrib, across)
    if normal @ middle.mean(axis=0) > 0:  # toward the camera
        normal, across = -normal, -across
    thickness = 2.0 * float(np.sqrt(np.mean((local @ normal) ** 2)))
    stem = next(c for c in centres if c is not None)
    tip = next(c for c in reversed(centres) if c is not None)
    return StrapFit(position=middle.mean(axis=0), rotation=np.column_stack([midrib, across,
                                                                            normal]),
                    length=float(high - low), width=2.0 * float(np.median(radii)),
                    thickness=thickness, stem=stem, tip=tip)


def strap_filter(fit: StrapFit, n_points: int, config: DetectorConfig) -> str:
    """Why a strap branch is no leaf ("" when it is one, "oversize" when only too large)."""
    prior = config.leaf
    if n_points < config.min_cluster_points:
        return "points"
    if fit.length < prior.length[0] or fit.width < prior.width[0]:
        return "small"
    if not prior.ratio[0] <= fit.length / max(fit.width, 1e-9) <= prior.ratio[1]:
        return "ratio"
    if fit.width > prior.width[1]:
        return "width"  # leaves side by side, not one strap
    if fit.length > prior.length[1]:
        return "oversize"
    return ""


def strap_leaves(points: np.ndarray, pairs: np.ndarray,
                 config: DetectorConfig) -> list[LeafDetection]:
    """The strap leaves of one cluster, a plant or a lone leaf (see the module docstring).

    Args:
        points: (N, 3) the cluster, camera frame (`config.plant_down` says where the plant's
            base lies) [m].
        pairs: (E, 2) its radius graph, edges no longer than `config.eps`.
        config: the branch sizes (`min_cluster_points`, the prior's shortest leaf) and the
            leaf filters.
    """
    band = BAND_PER_EPS * config.eps
    branches = follow_branches(points, pairs, band, config.min_cluster_points,
                               MIN_BRANCH * config.leaf.length[0], config.plant_down)
    leaf = branches.leaves(points)
    axis = np.flatnonzero(leaf < 0)
    axis_tree = cKDTree(points[axis]) if len(axis) else None
    out = []
    for k in range(int(leaf.max(initial=-1)) + 1):
        index = np.flatnonzero(leaf == k)
        if axis_tree is not None and _on_axis(points, index, branches, axis, axis_tree):
            continue
        fit = fit_strap(points[index], branches.distance[index], band)
        why = strap_filter(fit, len(index), config) if fit is not None else "short"
        if fit is None or (why and not (why == "oversize" and config.leaf.oversize
                                        in ("keep", "flag"))):
            continue
        flags = ("larger than the prior",) if why and config.leaf.oversize == "flag" else ()
        out.append(LeafDetection(position=fit.position, rotation=fit.rotation,
                                 dimensions=(fit.length, fit.width, fit.thickness),
                                 stem=fit.stem, tip=fit.tip, n_points=len(index),
                                 score=STRAP_SCORE, split=bool(leaf.max() > 0),
                                 points=points[index], flags=flags))
    return out


def _on_axis(points: np.ndarray, index: np.ndarray, branches: Branches, axis: np.ndarray,
             axis_tree: cKDTree) -> bool:
    """True for a branch that never gets BUMP_RADII axis radii away from the axis.

    A leaf sheath or a bump wraps the stalk: long along its surface, never far from it.
    """
    reach = float(axis_tree.query(points[index])[0].max())
    base = index[branches.distance[index] <= np.percentile(branches.distance[index], 10)]
    _, nearest = axis_tree.query(points[base])
    return reach < BUMP_RADII * float(np.median(branches.radius[axis[nearest]]))


BAND_PER_EPS = 1.2  # geodesic bands a little wider than the graph's longest edge
MIN_BRANCH = 0.8  # a branch shorter than this share of the shortest leaf is a bump
STRAP_SCORE = 0.8  # the base end of a branch is its stem unless the plant's base was missed
