"""The robot alone at its start pose: what placing a tree beside it needs to know.

`robot_at_start(config)` compiles the Husky, the arm and the end-effector without a tree, lets
the robot settle on its tyres and reads the wrist camera's pose, the arm base, the reach, the
footprint, and the collision geoms' boxes. The scene places its tree from it (`sim.scene`), and
so does a count that must agree with the scene without compiling it (the bench's estimate).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from control.robot.description import base_description
from control.robot.mjcf import assemble_robot
from control.robot.poses import arm_pose
from control.robot.spec import reach_bound
from sim.config import SceneConfig
from sim.physics.parking import Parking
from sim.scene_world import SceneNames, add_world
from sim.sensors.rgbd import intrinsics, pose_of_camera
from sim.tree.siting import place_tree

SETTLE_TIME = 0.5  # [s] the robot alone settles on its tyres (~10 of their time constants)
# [m] Kept between the tree's wood and the robot's collision geoms at the start pose: the
# operator sets the robot down with the tool near the canopy (0.2-0.5 m from its edge, the
# dissertation's protocol), never with a branch through it; 2 cm covers the arm's settling
# from the pose and the wood sampling's sag (`WOOD_STEP`).
WOOD_CLEARANCE = 0.02
WOOD_STEP = 0.01  # [m] spacing of the points a branch's axis is tested at
NEAR = 0.1  # [m] wood farther than this from the robot's bounds is not measured


@dataclass(frozen=True)
class RobotAtStart:
    """The robot alone, compiled at its start pose.

    Attributes:
        T_world_camera: (4, 4) the wrist camera's optical frame.
        p_world_base: (3,) the arm base's position [m].
        reach: the farthest the opening can get from the arm's base [m] (`reach_bound`).
        footprint: (2, 2) lower and upper x, y corners of the Husky's collision geoms [m].
        view_tangents: (2,) tangents of the depth camera's horizontal and vertical half-FOV.
        standing: (7,) the Husky's free joint at rest on its tyres, parked (position [m],
            quaternion).
        boxes: the robot's collision geoms (Husky, arm, tool) as oriented boxes, world frame:
            centres (G, 3) [m], rotations (G, 3, 3) box to world, half sizes (G, 3) [m].
    """

    T_world_camera: np.ndarray
    p_world_base: np.ndarray
    reach: float
    footprint: np.ndarray
    view_tangents: np.ndarray
    standing: np.ndarray
    boxes: tuple[np.ndarray, np.ndarray, np.ndarray]

    def clear_of(self, tree, clearance: float = WOOD_CLEARANCE
                 ) -> Callable[[np.ndarray], bool]:
        """The test of a pose of `tree` (`sim.tree.siting.place_tree`'s `clear`).

        It is True for a (4, 4) T_world_tree that keeps every branch `clearance` [m] from the
        robot's boxes.
        """
        points, radii = wood_points(tree)

        def clear(T_world_tree: np.ndarray) -> bool:
            points_world = points @ T_world_tree[:3, :3].T + T_world_tree[:3, 3]
            return self.wood_gap(points_world, radii) >= clearance

        return clear

    def wood_gap(self, points_world: np.ndarray, radii: np.ndarray) -> float:
        """The smallest gap between spheres (points (N, 3) [m], radii (N,) [m]) and a box [m].

        Negative where a sphere reaches inside a box; inf where no sphere comes within
        `NEAR` of the boxes' common bounds.
        """
        centers, rotations, halves = self.boxes
        half_diagonal = float(np.linalg.norm(halves, axis=1).max())
        reach = radii[:, None] + half_diagonal + NEAR
        near = np.all((points_world > centers.min(axis=0) - reach)
                      & (points_world < centers.max(axis=0) + reach), axis=1)
        points_world, radii = points_world[near], radii[near]
        if not len(points_world):
            return np.inf
        # (G, N, 3) each point in each box's frame, then its distance outside the box
        local = np.einsum("gji,gnj->gni", rotations, points_world[None] - centers[:, None])
        outside = np.maximum(np.abs(local) - halves[:, None], 0.0)
        distance = np.sqrt(np.einsum("gni,gni->gn", outside, outside))
        return float((distance - radii[None]).min())


def site_tree(tree, robot: RobotAtStart, standoff: float, yaw: float) -> np.ndarray:
    """(4, 4) T_world_tree: the canopy `standoff` [m] before the wrist camera, the tree turned.

    The tree is turned by `yaw` [rad] about its trunk; the robot stays outside its pot and
    trunk's keep-out and clear of its wood (`WOOD_CLEARANCE`).

    Raises:
        ValueError: no such placement (`sim.tree.siting.place_tree`).
    """
    return place_tree(tree, robot.T_world_camera, standoff, yaw, robot.footprint,
                      robot.clear_of(tree))


def wood_points(tree, step: float = WOOD_STEP) -> tuple[np.ndarray, np.ndarray]:
    """Points along every branch's axis at most `step` apart, tree frame, and their radii [m]."""
    points, radii = [], []
    for branch in tree.branches:
        start, end = np.asarray(branch.start), np.asarray(branch.end)
        n = max(2, int(np.ceil(np.linalg.norm(end - start) / step)) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        points.append(start + s * (end - start))
        radii.append(np.full(n, float(branch.radius)))
    if not points:
        return np.zeros((0, 3)), np.zeros(0)
    return np.concatenate(points), np.concatenate(radii)


def unsettled() -> np.ndarray:
    """The Husky's free joint at its asset's standing height, before it sinks into its tyres."""
    return np.array([0.0, 0.0, base_description().base_height, 1.0, 0.0, 0.0, 0.0])


def robot_at_start(config: SceneConfig, root: mjcf.RootElement | None = None) -> RobotAtStart:
    """Compiles the robot alone at its start pose and reads the camera, base, reach, footprint.

    Args:
        config: the scene (end-effector, joint 5's limit, start pose, camera resolution).
        root: the robot's MJCF with the scene's world (`sim.scene_world.add_world`); None: assembles
            it from `config`.
    """
    if root is None:
        root = assemble_robot(config.ee, config.joint5_real_limit)
        add_world(root, config)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(model)
    names = SceneNames()
    arm_qpos = [model.jnt_qposadr[model.joint(name).id] for name in names.arm_joints]
    q_arm = arm_pose(config.start_pose)
    data.qpos[:7], data.qpos[arm_qpos] = unsettled(), q_arm
    standing = _settle(model, data, q_arm)
    mujoco.mj_resetData(model, data)
    data.qpos[:7], data.qpos[arm_qpos] = standing, q_arm
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    solid = [g for g in range(model.ngeom)
             if (model.geom_contype[g] or model.geom_conaffinity[g]) and model.geom_bodyid[g]]
    husky = [g for g in range(model.ngeom) if model.geom_contype[g] and model.geom_bodyid[g]
             and not model.geom(g).name.startswith("arm/")]
    corners = np.concatenate([_aabb_corners(model, data, g) for g in husky])
    camera = model.camera(names.depth_camera).id
    width, height = config.camera_resolution
    K = intrinsics(model, camera, width, height)
    return RobotAtStart(
        T_world_camera=pose_of_camera(data, camera),
        p_world_base=data.xpos[model.body(names.arm_base).id].copy(),
        reach=reach_bound(model, names.opening_site, names.arm_base),
        footprint=np.array([corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)]),
        view_tangents=np.array([0.5 * width / K[0, 0], 0.5 * height / K[1, 1]]),
        standing=standing, boxes=_boxes(model, data, solid))


def _settle(model: mujoco.MjModel, data: mujoco.MjData, q_arm: np.ndarray) -> np.ndarray:
    """Lets the robot, wheels held, settle on its tyres for `SETTLE_TIME`; returns its root."""
    names = SceneNames()
    Parking(model, base_description().wheel_joints).engage(data, brake=False)
    data.ctrl[[model.actuator(n).id for n in names.arm_actuators]] = q_arm
    mujoco.mj_step(model, data, int(round(SETTLE_TIME / model.opt.timestep)))
    root = model.jnt_qposadr[model.joint(names.base_joint).id]
    return data.qpos[root: root + 7].copy()


def _boxes(model: mujoco.MjModel, data: mujoco.MjData,
           geoms: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The geoms' bounding boxes (MuJoCo's `geom_aabb`, geom frame) posed in the world."""
    rotations = data.geom_xmat[geoms].reshape(-1, 3, 3)
    centers = data.geom_xpos[geoms] + np.einsum("gij,gj->gi", rotations,
                                                model.geom_aabb[geoms, :3])
    return centers, rotations, model.geom_aabb[geoms, 3:].copy()


def _aabb_corners(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> np.ndarray:
    """The 8 world corners of a geom's bounding box [m]."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    local = model.geom_aabb[g, :3] + signs * model.geom_aabb[g, 3:]
    return local @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
