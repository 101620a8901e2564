"""No ghosts on the path: along an approach into a dense crown the robot passes through no leaf.

A leaf the arm, tool or camera can touch on a planned motion is hinged and collides before the
arm moves (`CapturePhysics.hinge_along`); a static leaf has no collision geoms. At every step of
the approach, every static attached leaf's blade (its drawn mesh, as a convex plate) and petiole
are measured against every collision geom of the arm, the tool and the camera: a negative
distance is a leaf the robot went through without touching it.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from benchmarks.approach.demo import _plan_nearest
from sim.config import SceneConfig
from sim.physics.install import moving_geoms
from sim.twin_config import TwinConfig
from sim.world import World

NEIGHBOURHOOD = 0.08  # [m] leaves this close to a target's centre make its crown dense
MAX_TRIES = 30


def _leaf_geoms(model: mujoco.MjModel, n_leaves: int) -> np.ndarray:
    """(N, 2) the drawn blade and petiole geoms of every leaf (at rest where it grows)."""
    return np.array([[model.geom(f"leaf_{i:03d}_blade").id, model.geom(f"leaf_{i:03d}_petiole").id]
                     for i in range(n_leaves)])


def ghost_overlaps(scene, robot_geoms: np.ndarray, leaf_geoms: np.ndarray) -> int:
    """The (robot geom, static leaf) pairs that interpenetrate now."""
    model, data = scene.model, scene.data
    leaves = scene.leaves
    static = leaf_geoms[~leaves.dynamic & (leaves.pool.slot_of_leaf < 0)]  # (S, 2)
    gap = (np.linalg.norm(data.geom_xpos[robot_geoms][:, None, None]
                          - data.geom_xpos[static][None], axis=-1)
           - model.geom_rbound[robot_geoms][:, None, None] - model.geom_rbound[static][None])
    count = 0
    for r, s in zip(*np.nonzero((gap < 0).any(axis=-1)), strict=True):
        count += min(mujoco.mj_geomDistance(model, data, int(robot_geoms[r]), int(h), 0.01, None)
                     for h in static[s]) < 0.0
    return count


def _crowd(scene, index: int) -> int:
    """How many other leaves grow within `NEIGHBOURHOOD` of leaf `index`'s centre."""
    centres = np.array([t.center for t in scene.leaves.ground_truth(scene.data)])
    return int((np.linalg.norm(centres - centres[index], axis=1) < NEIGHBOURHOOD).sum()) - 1


def _approach(path_geoms_of):
    """Runs the dense-crown approach; returns (ghost overlaps, robot-leaf contact steps, crowd)."""
    from sim.drivers import twin_rig

    rig = twin_rig(TwinConfig(scene=SceneConfig(setting="indoor", ee="pneumatic")), 0,
                   wood=True)
    scene = rig.truth
    physics = scene.physics
    robot = moving_geoms(scene.model, physics.tool)
    physics.path_geoms = path_geoms_of(physics)
    leaf_geoms = _leaf_geoms(scene.model, len(scene.tree.leaves))
    q_start = scene.data.qpos[scene.arm_qpos_index].copy()
    truth, _, plan, tried = _plan_nearest(scene, rig.planner, q_start, MAX_TRIES)
    assert plan is not None, tried
    crowd = _crowd(scene, truth.index)
    counts = {"ghosts": 0, "touching": 0}

    def watch(world: World) -> None:
        counts["ghosts"] += ghost_overlaps(scene, robot, leaf_geoms)
        data = world.data
        g1, g2 = data.contact.geom1[: data.ncon], data.contact.geom2[: data.ncon]
        leaf = scene.leaves.leaf_of_geom
        counts["touching"] += bool(np.any((np.isin(g1, robot) & (leaf[g2] >= 0))
                                          | (np.isin(g2, robot) & (leaf[g1] >= 0))))

    scene.world.add_hook(after=watch)
    with rig.arm as arm:
        arm.follow(plan.trajectory)
    return counts["ghosts"], counts["touching"], crowd


@pytest.mark.slow
def test_a_dense_crown_approach_goes_through_no_leaf():
    ghosts, touching, crowd = _approach(lambda physics: physics.path_geoms)
    assert crowd >= 3, crowd
    assert touching > 0  # the robot did meet leaves, as contacts
    assert ghosts == 0


@pytest.mark.slow
def test_without_hinging_for_the_motion_the_same_approach_goes_through_leaves():
    """The check sees ghosts: with no leaf hinged along the path the robot passes through."""
    ghosts, _, _ = _approach(lambda physics: np.zeros(0, dtype=int))
    assert ghosts > 0
