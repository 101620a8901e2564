"""The leaves a motion can touch (`sim.physics.coverage.leaves_along`): by the robot's true shape.

A slender capsule link (its bounding sphere 0.21 m) is placed beside a leaf of the small tree
scene; the leaf is hinged for the motion only when the link itself comes within the margin of
the leaf's drawn blade or petiole (measured by MuJoCo's `mj_geomDistance`), not when it is
merely inside the link's bounding sphere.
"""

import mujoco
import numpy as np
import pytest
from leaf_scene import REACH_CENTER, REACH_RADIUS, T_world_tree, compile_root, scene_root

from control.robot import collision
from sim.leaves import LeafRegistry
from sim.physics.coverage import MARGIN, leaves_along
from sim.tree import TreeConfig, grow_tree
from sim.world import forward_all

RADIUS, HALF_LENGTH = 0.01, 0.2  # [m] the link capsule


@pytest.fixture(scope="module")
def scene():
    tree = grow_tree(TreeConfig.indoor(), np.random.default_rng(3))
    root = scene_root(tree, tree.leaves_within(REACH_CENTER, 2 * REACH_RADIUS))
    link = root.worldbody.add("body", name="link", pos=[3, 3, 1])
    link.add("joint", name="slide", type="slide", axis=[1, 0, 0])
    link.add("geom", name="link", type="capsule", size=[RADIUS, HALF_LENGTH], zaxis=[1, 0, 0],
             contype=collision.ROBOT_CONTYPE, conaffinity=collision.ROBOT_CONAFFINITY)
    model, data = compile_root(root)
    leaves = LeafRegistry(model, tree, T_world_tree())
    return model, data, leaves


def _place(model, data, at):
    """The link's centre to `at` (world, its axis along x) [m]."""
    model.body_pos[model.body("link").id] = at
    forward_all(model, data)


def _gap(model, data, leaves, i) -> float:
    """Distance [m] from the link to leaf i's drawn blade (its hull) and petiole."""
    g = model.geom("link").id
    return min(mujoco.mj_geomDistance(model, data, g, int(h), 1.0, None)
               for h in leaves.frames.static_geoms[i])


def _along(model, data, leaves):
    qpos = np.array([model.jnt_qposadr[model.joint("slide").id]])
    return leaves_along(model, data, leaves, qpos, np.zeros((2, 1)),
                        np.array([model.geom("link").id]))


def test_a_leaf_inside_the_links_bounding_sphere_but_clear_of_the_link_is_not_hinged(scene):
    model, data, leaves = scene
    rbound = model.geom_rbound[model.geom("link").id]
    assert rbound == pytest.approx(RADIUS + HALF_LENGTH)
    centres = leaves.poses(data)[0]
    tested = 0
    for i in np.argsort(centres[:, 2])[::-1][:40]:  # the crown's top: nothing above
        beside = centres[i] + np.array([0.0, 0.0, 0.15])  # the link lies level above it
        _place(model, data, beside)
        gap = _gap(model, data, leaves, i)
        if gap <= MARGIN + 0.005:
            continue  # this leaf reaches up to the link
        assert np.linalg.norm(centres[i] - beside) < rbound  # inside the bounding sphere
        assert i not in _along(model, data, leaves), (i, gap)
        tested += 1
    assert tested >= 5, tested


def test_a_leaf_the_link_passes_within_the_margin_of_is_hinged(scene):
    model, data, leaves = scene
    centres = leaves.poses(data)[0]
    for i in np.argsort(centres[:, 2])[::-1][:10]:
        _place(model, data, centres[i] + np.array([0.03, 0.0, 0.0]))
        assert _gap(model, data, leaves, i) < MARGIN
        assert i in _along(model, data, leaves), i
