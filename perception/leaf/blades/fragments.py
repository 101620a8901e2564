"""Fragments of one leaf rejoined: two blades on one surface with a nearer leaf between them.

A leaf crossed by a nearer one is seen as two (or more) clusters, one each side of the occluder;
each fits as a blade of its own and the leaf is reported twice, each time too short. Two blades
are one leaf when the gap between their nearest points is short, a nearer surface covers that
gap in the image, their surfaces agree (normals and each centre's offset from the other's
plane), and the union refits as one blade that passes the leaf filters. The thresholds were
chosen on the twin's indoor views of seed 1 (`leaftwin perceive-eval --setting indoor --frames
40 --seed 1`): among the pairs of detections they accept, 143 were fragments of one leaf and
12 of two leaves, before the refit's filters; seed 0 is left for the benchmark.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.blades.fit import fit_blade, leaf_filter
from perception.leaf.blades.partial import ZBuffer
from perception.leaf.config import DetectorConfig
from perception.leaf.types import LeafDetection

MAX_GAP = 0.025  # [m] nearest points of the two fragments at most this far apart
MAX_CENTRES = 0.2  # [m] centres farther apart than this are never one leaf (avocado <= 150 mm)
COVERED = 0.75  # share of the gap's samples behind a nearer surface
NEARER = 0.01  # [m] a surface this much nearer than the gap covers it
MAX_ANGLE = 30.0  # [deg] largest angle between the fragments' normals
MAX_OFFSET = 0.008  # [m] largest offset of either centre from the other's plane
SAMPLES = np.linspace(0.15, 0.85, 8)  # along the gap, its ends (the fragments' rims) left out


def _gap(a: LeafDetection, b: LeafDetection, tree: cKDTree) -> tuple[float, np.ndarray]:
    """The shortest distance between two blades' points [m] and (S, 3) samples along it."""
    d, idx = tree.query(b.points, distance_upper_bound=MAX_GAP)
    m = int(np.argmin(d))
    if not np.isfinite(d[m]):
        return np.inf, np.zeros((0, 3))
    pa, pb = a.points[idx[m]], b.points[m]
    return float(d[m]), pa + SAMPLES[:, None] * (pb - pa)


def _covered(samples: np.ndarray, zbuffer: ZBuffer) -> bool:
    """Whether a nearer surface hides the gap through `samples` (camera frame) [m]."""
    near = zbuffer.at(samples[:, :2] / samples[:, 2:3]) < samples[:, 2] - NEARER
    return bool(near.mean() >= COVERED)


def _one_surface(a: LeafDetection, b: LeafDetection) -> bool:
    """Whether two blades' normals and planes agree."""
    na, nb = a.rotation[:, 2], b.rotation[:, 2]
    angle = np.degrees(np.arccos(min(1.0, abs(float(na @ nb)))))
    offset = max(abs(float((b.position - a.position) @ na)),
                 abs(float((a.position - b.position) @ nb)))
    return angle <= MAX_ANGLE and offset <= MAX_OFFSET


def fragment_pairs(detections: list[LeafDetection], zbuffer: ZBuffer) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, that look like fragments of one leaf, shortest gap first."""
    centres = np.array([d.position for d in detections]).reshape(-1, 3)
    reach = np.array([np.linalg.norm(d.points - d.position, axis=1).max() for d in detections])
    trees: dict[int, cKDTree] = {}
    found = []
    for i, j in cKDTree(centres).query_pairs(MAX_CENTRES, output_type="ndarray"):
        a, b = detections[i], detections[j]
        near = np.linalg.norm(centres[i] - centres[j]) <= reach[i] + reach[j] + MAX_GAP
        if not near or not _one_surface(a, b):  # no two points within MAX_GAP, or two surfaces
            continue
        tree = trees.setdefault(int(i), cKDTree(a.points))
        gap, samples = _gap(a, b, tree)
        if gap <= MAX_GAP and _covered(samples, zbuffer):
            found.append((gap, int(min(i, j)), int(max(i, j))))
    return [(i, j) for _, i, j in sorted(found)]


def _joined(parts: list[LeafDetection], config: DetectorConfig,
            wood: cKDTree | None) -> LeafDetection | None:
    """The one blade of several fragments, or None when the union is no single leaf."""
    points = np.concatenate([p.points for p in parts])
    fit = fit_blade(points, config, wood=wood)
    if fit is None or leaf_filter(fit, config) != "":
        return None
    return LeafDetection(position=fit.position, rotation=fit.rotation, dimensions=fit.dimensions,
                         stem=fit.stem, tip=fit.tip, n_points=fit.n_points, score=fit.score,
                         split=any(p.split for p in parts), points=points,
                         flags=tuple(sorted({f for p in parts for f in p.flags})))


def rejoin_fragments(detections: list[LeafDetection], zbuffer: ZBuffer, config: DetectorConfig,
                     wood: cKDTree | None = None) -> list[LeafDetection]:
    """The detections with the fragments of each leaf joined into one blade.

    Args:
        detections: blades carrying their points, camera frame.
        zbuffer: the nearest depth of every point of the frame, any colour.
        config: the detector's leaf filters (the union must pass them).
        wood: KD-tree of the bark-coloured points for the union's stem, or None.

    Returns:
        The blades that joined nothing as they were, then the joined ones.
    """
    if len(detections) < 2 or any(len(d.points) == 0 for d in detections):
        return detections
    group = list(range(len(detections)))  # each blade's group: the smallest index in it
    joined: dict[int, LeafDetection] = {}
    for i, j in fragment_pairs(detections, zbuffer):
        gi, gj = group[i], group[j]
        if gi == gj:
            continue
        members = [k for k, g in enumerate(group) if g in (gi, gj)]
        union = _joined([detections[k] for k in members], config, wood)
        if union is None:
            continue
        root = min(gi, gj)
        for k in members:
            group[k] = root
        joined.pop(max(gi, gj), None)
        joined[root] = union
    size = np.bincount(group, minlength=len(detections))
    kept = [d for k, d in enumerate(detections) if size[group[k]] == 1]
    return kept + list(joined.values())
