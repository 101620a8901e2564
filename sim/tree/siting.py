"""Places the tree where the wrist camera sees its canopy at a chosen distance.

The paper's trials put the robot so that the end-effector was 0.2-0.3 m from the canopy's edge.
Here the tree is slid along the camera's horizontal viewing direction until the nearest leaf
inside the camera's central view cone is `standoff` away along the optical axis.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from control.geometry import rotation_z
from sim.tree import TreeSpec

VIEW_CONE_HALF_ANGLE = np.deg2rad(25.0)  # inside the D435i's 29 deg vertical half-FOV
SEARCH_DISTANCES = np.arange(0.0, 4.0, 0.01)  # trunk distances tried along the view [m]
TRUNK_CLEARANCE = 0.10  # kept between the pot (or trunk) and the robot's footprint [m]


def nearest_visible_depth(p_cam_leaves: np.ndarray) -> float:
    """Returns the smallest optical-axis depth of points inside the view cone, or inf [m]."""
    depth = p_cam_leaves[:, 2]
    lateral = np.linalg.norm(p_cam_leaves[:, :2], axis=1)
    inside = (depth > 0) & (lateral < np.tan(VIEW_CONE_HALF_ANGLE) * depth)
    return float(depth[inside].min()) if np.any(inside) else np.inf


def place_tree(
    tree: TreeSpec, T_world_camera: np.ndarray, standoff: float, yaw: float,
    footprint: np.ndarray, clear: Callable[[np.ndarray], bool] | None = None,
) -> np.ndarray:
    """Returns T_world_tree putting the canopy `standoff` [m] in front of the camera.

    Args:
        tree: the grown tree (leaf centres in the tree frame, origin at the trunk base).
        T_world_camera: (4, 4) optical frame of the wrist camera (z forward).
        standoff: wanted depth of the nearest leaf in view [m].
        yaw: rotation of the tree about its trunk [rad].
        footprint: (2, 2) lower and upper x, y corners of the robot on the ground [m].
        clear: True for a (4, 4) T_world_tree that leaves the robot free of the wood (None:
            any); of the trunk distances the one nearest `standoff` that is clear is taken.

    Raises:
        ValueError: when no trunk distance along the view puts a leaf in the camera's view
            with the robot clear of the wood.
    """
    view = T_world_camera[:3, 2]
    horizontal = np.array([view[0], view[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-3:
        raise ValueError("the wrist camera looks straight up or down; it cannot face a tree")
    horizontal /= np.linalg.norm(horizontal)
    R = rotation_z(yaw)
    centers_world = np.array([leaf.center for leaf in tree.leaves]) @ R.T
    R_cam, p_cam = T_world_camera[:3, :3], T_world_camera[:3, 3]
    origin = np.array([p_cam[0], p_cam[1], 0.0])
    keep_out = max(tree.config.pot_radius, tree.config.trunk_radius) + TRUNK_CLEARANCE
    errors = []
    for distance in SEARCH_DISTANCES:
        trunk = origin + distance * horizontal
        if _footprint_distance(trunk[:2], footprint) < keep_out:
            errors.append(np.inf)
            continue
        shifted = centers_world + trunk - p_cam
        errors.append(abs(nearest_visible_depth(shifted @ R_cam) - standoff))
    for best in np.argsort(errors, kind="stable"):
        if not np.isfinite(errors[best]):
            break
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = origin + SEARCH_DISTANCES[best] * horizontal
        if clear is None or clear(T):
            return T
    raise ValueError(
        f"no placement of the tree puts a leaf in the wrist camera's view from "
        f"{np.round(p_cam, 3).tolist()} looking along {np.round(view, 3).tolist()}"
        + ("" if clear is None else " with the robot clear of its wood")
    )


def _footprint_distance(p_xy: np.ndarray, footprint: np.ndarray) -> float:
    """Returns the distance from a ground point to the robot's footprint rectangle [m].

    Args:
        p_xy: (2,) ground point in the robot's frame [m].
        footprint: (2, 2) lower and upper corners of the footprint, x and y [m].
    """
    outside = np.maximum(np.maximum(footprint[0] - p_xy, p_xy - footprint[1]), 0.0)
    return float(np.linalg.norm(outside))
