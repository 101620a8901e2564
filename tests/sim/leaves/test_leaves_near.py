"""The leaves a touched leaf can push are hinged with it (`coverage.leaves_near`)."""

from types import SimpleNamespace

import numpy as np
import pytest
from leaf_scene import REACH_CENTER, REACH_RADIUS, T_world_tree, compile_root, scene_root

from sim.leaves import LeafRegistry
from sim.physics.coverage import MARGIN, leaf_capsules, leaves_near
from sim.tree import TreeConfig, grow_tree


@pytest.fixture(scope="module")
def small_scene():
    tree = grow_tree(TreeConfig.indoor(), np.random.default_rng(3))
    model, data = compile_root(scene_root(tree, tree.leaves_within(REACH_CENTER, REACH_RADIUS)))
    return SimpleNamespace(model=model, data=data,
                           leaves=LeafRegistry(model, tree, T_world_tree()))


def _gaps(scene, leaf: int) -> np.ndarray:
    """(N,) the least distance [m] between `leaf`'s capsules and every other leaf's."""
    ends, radii = leaf_capsules(scene.model, scene.data, scene.leaves)
    s = np.linspace(0.0, 1.0, 41)
    a, b = ends[leaf, :, 0], ends[leaf, :, 1]
    mine = a[:, None] + s[None, :, None] * (b - a)[:, None]
    gaps = np.full(len(ends), np.inf)
    for c in range(3):
        for k in range(3):
            a, b = ends[:, k, 0], ends[:, k, 1]
            ab = b - a
            p = mine[c].reshape(-1, 1, 3)  # (S, 1, 3)
            t = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-18), 0, 1)
            d = np.linalg.norm(p - a - t[..., None] * ab, axis=-1) - radii[:, k] - radii[leaf, c]
            gaps = np.minimum(gaps, d.min(axis=0))
    gaps[leaf] = np.inf
    return gaps


def test_the_neighbours_within_the_margin_and_none_beyond(small_scene):
    scene = small_scene
    reachable = np.flatnonzero(scene.leaves.reachable)
    leaf = int(reachable[len(reachable) // 2])
    near = leaves_near(scene.model, scene.data, scene.leaves, np.array([leaf]))
    gaps = _gaps(scene, leaf)
    assert leaf not in near
    assert set(np.flatnonzero(gaps < MARGIN - 2e-3)) <= set(near)  # every close one is in
    assert np.all(gaps[near] < MARGIN + 0.01)  # sampled capsules: within half a spacing
    assert 0 < len(near) < len(gaps) - 1  # some neighbours; far leaves stay static
