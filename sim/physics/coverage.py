"""Which leaves the end-effector can touch along a trajectory: the ones to hinge for it.

The tool's collision geoms are swept along the trajectory (forward kinematics of the full twin
on a scratch state); a leaf can be touched when the sphere around its blade centre (half its
length plus its petiole) comes within `margin` of a geom's bounding sphere at some sample. The
leaves are returned nearest to the trajectory's end first, so the hinged slots go to the leaves
around the target when there are more than slots.
"""

from __future__ import annotations

import mujoco
import numpy as np

from sim.leaves import LeafRegistry
from sim.world import without_sleep

SLACK = 1e-6  # [m] added to the box test, so rounding never drops a leaf the full test keeps


def _poses(model: mujoco.MjModel, data: mujoco.MjData, qpos_index: np.ndarray,
           positions: np.ndarray, geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding-sphere centres (T, G, 3) of `geoms` at each arm configuration."""
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = data.qpos
    out = np.empty((len(positions), len(geoms), 3))
    with without_sleep(model):
        for t, q in enumerate(positions):
            scratch.qpos[qpos_index] = q
            mujoco.mj_kinematics(model, scratch)
            out[t] = scratch.geom_xpos[geoms]
    return out, model.geom_rbound[geoms]


def leaves_along(model: mujoco.MjModel, data: mujoco.MjData, leaves: LeafRegistry,
                 qpos_index: np.ndarray, positions: np.ndarray, tool_geoms: np.ndarray,
                 margin: float = 0.03) -> np.ndarray:
    """Leaves the tool can touch along joint positions `positions` (T, 6) [rad].

    Args:
        model: the twin.
        data: its state (the leaves' poses are read from it).
        leaves: its leaf registry.
        qpos_index: (6,) the arm joints' qpos addresses.
        positions: (T, 6) the trajectory's joint positions, in order.
        tool_geoms: the end-effector's (and camera's) collision geoms.
        margin: extra clearance [m].

    Returns:
        Leaf indices (attached ones), the one nearest the trajectory's end first.
    """
    positions = np.asarray(positions, dtype=float)
    keep = _thin(positions)
    spheres, radii = _poses(model, data, qpos_index, positions[keep], tool_geoms)
    centres = leaves.poses(data)[0]
    reach = leaf_reach(leaves) + margin
    # Only leaves near the box around every swept sphere can come within reach of one.
    low, high = spheres.min(axis=(0, 1)), spheres.max(axis=(0, 1))
    outside = np.linalg.norm(np.maximum(np.maximum(low - centres, centres - high), 0.0), axis=1)
    near = np.flatnonzero((outside < reach + radii.max() + SLACK)
                          & (leaves.pool.slot_of_leaf < 0))
    gap = np.linalg.norm(centres[near, None, None] - spheres[None], axis=-1) - radii
    touch = np.zeros(len(centres), dtype=bool)
    touch[near] = np.any(gap < reach[near, None, None], axis=(1, 2))
    end = spheres[-1].mean(axis=0)
    found = np.flatnonzero(touch)
    return found[np.argsort(np.linalg.norm(centres[found] - end, axis=1))]


def leaf_reach(leaves: LeafRegistry) -> np.ndarray:
    """(N,) how far each leaf reaches from its blade centre: half its length plus petiole [m]."""
    return np.array([0.5 * leaf.length + leaf.petiole_length for leaf in leaves.tree.leaves])


def _thin(positions: np.ndarray, step: float = 0.01) -> np.ndarray:
    """Indices of configurations at least `step` [rad] apart in the largest joint, ends kept."""
    keep, last = [0], positions[0]
    for i in range(1, len(positions)):
        if np.max(np.abs(positions[i] - last)) >= step:
            keep.append(i)
            last = positions[i]
    if keep[-1] != len(positions) - 1:
        keep.append(len(positions) - 1)
    return np.array(keep)
