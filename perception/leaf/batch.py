"""Splitting every merged cluster of a frame together.

Each cluster's split (`whorl.Splitter`) runs as a generator that asks for blade fits; the driver
answers the requests of all clusters with one `fit_blades` call per round, and estimates the
point normals of all clusters in one pass, so the cost per cluster is mostly array work.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from perception.leaf.blade import fit_blades
from perception.leaf.config import DetectorConfig
from perception.leaf.pose import BladeFit
from perception.leaf.segment import normals
from perception.leaf.stages import NeighbourGraph, radius_graph
from perception.leaf.whorl import Part, Splitter, Steps


def split_cluster(cluster: np.ndarray, whole: BladeFit | None, config: DetectorConfig,
                  graph: NeighbourGraph | None = None, wood: cKDTree | None = None) -> list[Part]:
    """Splits one DBSCAN cluster into single leaves (see `split_clusters`)."""
    return split_clusters([(cluster, whole, graph)], config, wood)[0]


def split_clusters(jobs: list[tuple[np.ndarray, BladeFit | None, NeighbourGraph | None]],
                   config: DetectorConfig, wood: cKDTree | None = None) -> list[list[Part]]:
    """Splits DBSCAN clusters into single leaves, fitting the blades of all of them in batches.

    Args:
        jobs: per cluster, its (N, 3) points [m], its own blade if it passed the leaf filters
            (else None), and its radius graph when it is to be reused (radius >= eps; None
            searches the cluster again at `config.split_radius`).
        config: the splitter's and the leaf filters' parameters.
        wood: KD-tree of the bark-coloured points, for telling stem from tip.

    Returns:
        Per cluster, the leaves found; [] when none, the whole cluster when it is one leaf.
    """
    results: list[list[Part]] = [[] for _ in jobs]
    big = [k for k, (cluster, _, _) in enumerate(jobs)
           if len(cluster) >= 2 * config.min_cluster_points]
    for k, (cluster, whole, _) in enumerate(jobs):
        if k not in big and whole is not None:
            results[k] = [Part(whole, np.arange(len(cluster)))]
    graphs = [jobs[k][2] or radius_graph(jobs[k][0], config.split_radius) for k in big]
    running: dict[int, tuple[Splitter, Steps[list[Part]], list[np.ndarray]]] = {}
    for k, graph, point_normals in zip(big, graphs, _all_normals(graphs), strict=True):
        cluster, whole, _ = jobs[k]
        splitter = Splitter(cluster, config, graph, point_normals, wood)
        steps = splitter.leaves(np.arange(len(cluster)), whole, 0)
        _advance(k, splitter, steps, None, running, results)
    while running:
        asked = list(running.items())
        fits = _fit_requests([(sp, request) for _, (sp, _, request) in asked], config, wood)
        for (k, (splitter, steps, _)), answer in zip(asked, fits, strict=True):
            _advance(k, splitter, steps, answer, running, results)
    return results


def _all_normals(graphs: list[NeighbourGraph]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Point normals and surface variation of every cluster, in one pass over all of them."""
    if not graphs:
        return []
    sizes = np.array([g.n_points for g in graphs])
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    pairs = np.concatenate([g.pairs + s for g, s in zip(graphs, start, strict=True)])
    union = NeighbourGraph(pairs, np.concatenate([g.points for g in graphs]), graphs[0].radius)
    normal, variation = normals(union.points, union)
    return [(normal[s:s + n], variation[s:s + n]) for s, n in zip(start, sizes, strict=True)]


def _advance(k, splitter, steps, answer, running, results) -> None:
    """Runs cluster k's split to its next request for blades, or records its leaves."""
    try:
        running[k] = (splitter, steps, steps.send(answer))
    except StopIteration as done:
        running.pop(k, None)
        results[k] = done.value


def _fit_requests(requests: list[tuple[Splitter, list[np.ndarray]]], config: DetectorConfig,
                  wood: cKDTree | None) -> list[list[BladeFit | None]]:
    """The blades of every requested point set of every cluster, in one `fit_blades` call."""
    points = [sp.cluster[i] for sp, request in requests for i in request]
    hubs = np.array([sp.hub for sp, request in requests for _ in request])
    sizes = np.array([len(p) for p in points])
    labels = np.repeat(np.arange(len(points)), sizes)
    fits = fit_blades(np.concatenate(points), labels, len(points), config, hubs, wood)
    out, start = [], 0
    for _, request in requests:
        out.append(fits[start:start + len(request)])
        start += len(request)
    return out
