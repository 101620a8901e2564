"""A plant cut into its branches by following the geodesic distance from the plant's base.

A maize plant or a seedling is one connected cloud: a stalk or stem with leaves leaving it. The
geodesic distance from the base (the point farthest from a camera above the plant, the lowest
for a level camera beside it: `DetectorConfig.plant_down`), cut into
bands, splits the cloud where it branches: each band's connected pieces are the nodes of a tree
(a Reeb graph of the distance). Where a node has two or more large branches, each starts a new
segment; a segment with no branch of its own is a leaf candidate (leaves do not branch), the
segments between branchings are the stalk. A strap leaf is never cut because it is long or
arched: it is one branch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from perception.leaf.cloud.segment import components


@dataclass(frozen=True)
class Branches:
    """A plant cut into branches along the geodesic distance from its base.

    Attributes:
        segment: (N,) segment of each point, -1 where the base cannot reach it.
        parent: (S,) the segment each segment branches from, -1 for the base's.
        roundness: (S,) median share of directions around the axis that each segment's
            cross-sections cover (`node_roundness`): 1 for a tube, about 1/3 for a strip.
        distance: (N,) geodesic distance of each point from the base [m] (inf: unreached).
        band: (N,) distance band of each point, -1 where unreached [-].
        radius: (N,) radius of the cross-section each point belongs to [m].
    """

    segment: np.ndarray
    parent: np.ndarray
    roundness: np.ndarray
    distance: np.ndarray
    band: np.ndarray
    radius: np.ndarray

    def leaves(self, points: np.ndarray, axis_share: float = 0.25) -> np.ndarray:
        """(N,) leaf of each point of `points` (N, 3), -1 for the main axis (stalk, stem).

        The main axis runs from the base through one branch at every fork: of the branches
        that carry at least `axis_share` of the heaviest one's points (a leaf carries far
        less than the stalk above it), the one that continues it straightest (a stalk is
        straight, its leaves leave it at an angle). Every branch that leaves the axis is one
        leaf, its own forks (a gap or a fold in its surface, a tip touching another leaf)
        included; the axis beyond its last fork is the youngest leaf (a grass's stalk ends
        in its whorl of young leaves).
        """
        n = len(self.parent)
        if n == 0:
            return np.full(len(points), -1)
        size = np.bincount(self.segment[self.segment >= 0], minlength=n).astype(float)
        for s in range(n - 1, 0, -1):  # children are numbered after their parents
            if self.parent[s] >= 0:
                size[self.parent[s]] += size[s]
        turn = self._turns(points, n)
        heaviest = np.zeros(n)
        np.maximum.at(heaviest, np.maximum(self.parent, 0), np.where(self.parent >= 0, size, 0))
        straightest, best = np.full(n, -1), np.full(n, -np.inf)
        for s in range(1, n):
            p = self.parent[s]
            if size[s] >= axis_share * heaviest[p] and turn[s] > best[p]:
                best[p], straightest[p] = turn[s], s
        axis = 0
        while straightest[axis] >= 0:
            axis = straightest[axis]
        leaf, next_leaf = np.full(n, -1), 0
        for s in range(n):
            p = self.parent[s]
            if s == axis or (p >= 0 and leaf[p] < 0 and straightest[p] != s):
                leaf[s], next_leaf = next_leaf, next_leaf + 1
            elif p >= 0 and leaf[p] >= 0:
                leaf[s] = leaf[p]
        return np.where(self.segment >= 0, leaf[np.maximum(self.segment, 0)], -1)

    def _turns(self, points: np.ndarray, n: int, reach: int = 3) -> np.ndarray:
        """(S,) cosine between each segment's start and its parent's way into the fork.

        The parent's way: from the centroid of its points in the `reach` bands below the
        fork to the fork's band; the child's: from its first band to its next `reach` bands.
        """
        turn = np.full(n, -1.0)
        for s in range(1, n):
            p = self.parent[s]
            mine, theirs = self.segment == s, self.segment == p
            first = int(self.band[mine].min())
            ahead = _unit(points[mine & (self.band > first) & (self.band <= first + reach)],
                          points[mine & (self.band == first)])
            behind = _unit(points[theirs & (self.band == first - 1)],
                           points[theirs & (self.band < first - 1)
                                  & (self.band >= first - 1 - reach)])
            turn[s] = float(ahead @ behind)
        return turn


def _unit(to: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Unit vector from the centroid of `start` to that of `to`; zero when either is empty."""
    if len(to) == 0 or len(start) == 0:
        return np.zeros(3)
    step = to.mean(axis=0) - start.mean(axis=0)
    return step / max(float(np.linalg.norm(step)), 1e-12)


def _geodesic(points: np.ndarray, pairs: np.ndarray, down: np.ndarray) -> np.ndarray:
    """(N,) graph distance of every point from the one farthest along `down` (3,) [m]."""
    n = len(points)
    length = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    graph = coo_matrix((length, (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    return np.asarray(dijkstra(graph, directed=False, indices=int(np.argmax(points @ down))))


def _nodes(band: np.ndarray, pairs: np.ndarray, reached: np.ndarray) -> np.ndarray:
    """(N,) node of each point: connected pieces of one band; -1 for unreached points."""
    a, b = pairs[:, 0], pairs[:, 1]
    same = (band[a] == band[b]) & reached[a] & reached[b]
    node = components(len(band), pairs[same])
    node[~reached] = -1
    return node


def _parents(node: np.ndarray, band: np.ndarray, pairs: np.ndarray, n_nodes: int) -> np.ndarray:
    """(K,) the node of the band below that each node touches most; -1 for the base's."""
    a, b = pairs[:, 0], pairs[:, 1]
    low, high = np.where(band[a] < band[b], a, b), np.where(band[a] < band[b], b, a)
    step = (node[a] >= 0) & (node[b] >= 0) & (band[high] == band[low] + 1)
    key = node[high[step]] * n_nodes + node[low[step]]
    pair, count = np.unique(key, return_counts=True)
    child, parent = pair // n_nodes, pair % n_nodes
    best = np.full(n_nodes, -1)
    order = np.lexsort((-count, child))  # per child, the most touched parent first
    first = np.ones(len(order), bool)
    first[1:] = child[order][1:] != child[order][:-1]
    best[child[order][first]] = parent[order][first]
    return best


def follow_branches(points: np.ndarray, pairs: np.ndarray, band_width: float,
                    min_points: int, min_length: float,
                    down: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> Branches:
    """Cuts one connected plant into branches (see the module docstring).

    Args:
        points: (N, 3) the plant, camera frame [m].
        pairs: (E, 2) its radius graph; every edge shorter than `band_width`.
        band_width: width of the geodesic distance bands [m].
        min_points: a branch with fewer points is a bump, not a branch [-].
        min_length: a branch shorter than this (geodesically), or than BUMP_RADII times the
            radius of the piece it leaves, is a bump [m].
        down: the direction of the plant's base in the camera frame [-]: the base is the
            point farthest along it ((0, 0, 1), the deepest point, for a camera above).

    Returns:
        The branches.
    """
    distance = _geodesic(points, pairs, np.asarray(down, float))
    reached = np.isfinite(distance)
    band = np.where(reached, np.floor(np.nan_to_num(distance, posinf=0.0) / band_width), -1)
    band = band.astype(np.int64)
    node = _nodes(band, pairs, reached)
    ids = np.unique(node[node >= 0])
    remap = np.full(int(node.max(initial=-1)) + 2, -1)
    remap[ids] = np.arange(len(ids))
    node = remap[node]
    k = len(ids)
    parent = _parents(node, band, pairs, k)
    node_band = np.full(k, -1)
    node_band[node[reached]] = band[reached]
    radius = _node_radii(points, node, k)
    segment_of_node = _segments(parent, node_band, node, distance, min_points,
                                np.maximum(min_length, BUMP_RADII * radius))
    segment = np.where(node >= 0, segment_of_node[np.maximum(node, 0)], -1)
    n_segments = int(segment_of_node.max(initial=-1)) + 1
    segment_parent = np.full(n_segments, -1)
    crossing = (parent >= 0) & (segment_of_node != segment_of_node[np.maximum(parent, 0)])
    segment_parent[segment_of_node[crossing]] = segment_of_node[parent[crossing]]
    roundness = node_roundness(points, node, parent)
    size = np.bincount(node[node >= 0], minlength=k)
    return Branches(segment, segment_parent, _weighted_medians(roundness, size,
                                                               segment_of_node, n_segments),
                    distance, band, np.where(node >= 0, radius[np.maximum(node, 0)], 0.0))


def _weighted_medians(values: np.ndarray, weights: np.ndarray, group: np.ndarray,
                      n_groups: int) -> np.ndarray:
    """(G,) median of `values` in each group, each value counted `weights` times."""
    out = np.zeros(n_groups)
    order = np.lexsort((values, group))
    for g in range(n_groups):
        mine = order[group[order] == g]
        if len(mine):
            cumulative = np.cumsum(weights[mine])
            out[g] = values[mine][np.searchsorted(cumulative, 0.5 * cumulative[-1])]
    return out


def _node_radii(points: np.ndarray, node: np.ndarray, k: int) -> np.ndarray:
    """(K,) largest distance of a node's points from its centroid [m]."""
    own = np.flatnonzero(node >= 0)
    count = np.maximum(np.bincount(node[own], minlength=k), 1)[:, None]
    centroid = np.column_stack([np.bincount(node[own], points[own, j], k)
                                for j in range(3)]) / count
    radius = np.zeros(k)
    np.maximum.at(radius, node[own], np.linalg.norm(points[own] - centroid[node[own]], axis=1))
    return radius


BUMP_RADII = 2.5  # a branch must reach this many of its parent's radii: else a bump on it


def _segments(parent: np.ndarray, node_band: np.ndarray, node: np.ndarray,
              distance: np.ndarray, min_points: int, min_length: np.ndarray) -> np.ndarray:
    """(K,) segment of each node: a new one for every large branch where a node forks.

    `min_length` (K,) is the reach a branch from each node needs [m].
    """
    k = len(parent)
    size = np.bincount(node[node >= 0], minlength=k).astype(float)
    reach = np.zeros(k)  # the farthest geodesic distance in each node's subtree [m]
    np.maximum.at(reach, node[node >= 0], distance[node >= 0])
    start = np.full(k, np.inf)  # the nearest geodesic distance in each node [m]
    np.minimum.at(start, node[node >= 0], distance[node >= 0])
    order = np.argsort(-node_band, kind="stable")  # top of the tree first: subtrees upward
    for x in order:
        if parent[x] >= 0:
            size[parent[x]] += size[x]
            reach[parent[x]] = max(reach[parent[x]], reach[x])
    need = min_length[np.maximum(parent, 0)]
    large = (size >= min_points) & (reach - start >= need)
    forks = np.bincount(parent[(parent >= 0) & large], minlength=k)
    segment = np.full(k, -1)
    next_id = 0
    for x in order[::-1]:  # base first
        p = parent[x]
        if p < 0 or (forks[p] >= 2 and large[x]):
            segment[x], next_id = next_id, next_id + 1
        else:
            segment[x] = segment[p]
    return segment


def node_roundness(points: np.ndarray, node: np.ndarray, parent: np.ndarray,
                   sectors: int = 12) -> np.ndarray:
    """(K,) share of directions around the branch axis that each node's points cover [0-1].

    A node's points are projected on the plane normal to the branch's local axis (from its
    parent's centroid to its own; the principal axis for the base's); a tube covers every
    direction from the cross-section's centre, a strip (flat, folded or cupped) two opposite
    sectors. Points nearer the centre than 0.4 of the node's radius point nowhere.
    """
    k = len(parent)
    own = np.flatnonzero(node >= 0)
    lab = node[own]
    count = np.maximum(np.bincount(lab, minlength=k), 1)[:, None]
    centroid = np.column_stack([np.bincount(lab, points[own, j], k) for j in range(3)]) / count
    axis = centroid - centroid[np.maximum(parent, 0)]
    local = points[own] - centroid[lab]
    lonely = (parent < 0) | (np.linalg.norm(axis, axis=1) < 1e-9)
    if lonely.any():
        cov = np.zeros((k, 3, 3))
        np.add.at(cov, lab, local[:, :, None] * local[:, None, :])
        axis[lonely] = np.linalg.eigh(cov[lonely])[1][:, :, -1]
    axis /= np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-12)
    e1 = np.cross(axis, np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    e1 /= np.maximum(np.linalg.norm(e1, axis=1, keepdims=True), 1e-12)
    e2 = np.cross(axis, e1)
    x, y = np.einsum("nj,nj->n", local, e1[lab]), np.einsum("nj,nj->n", local, e2[lab])
    radius = np.hypot(x, y)
    outer = np.zeros(k)
    np.maximum.at(outer, lab, radius)
    far = radius > 0.4 * outer[lab]
    sector = np.floor((np.arctan2(y, x) + np.pi) / (2 * np.pi) * sectors).astype(np.int64)
    hits = np.bincount(lab[far] * sectors + np.minimum(sector[far], sectors - 1),
                       minlength=k * sectors).reshape(k, sectors)
    return (hits >= 2).sum(axis=1) / sectors
