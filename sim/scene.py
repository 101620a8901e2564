"""Builds the twin's world from a config and random streams: the robot, the ground, lights, a tree.

One call, `build_scene(config, streams)`, assembles the Husky, the Kinova arm, the chosen
end-effector and the D435i with PyMJCF, grows a procedural avocado tree, places it where the wrist
camera sees it, and compiles. The same config and streams give an identical model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
from dm_control import mjcf

from control.geometry import body_pose
from control.robot.description import base_description
from control.robot.mjcf import assemble_robot
from control.robot.poses import arm_pose
from control.streams import Streams
from sim.config import PhysicsConfig, SceneConfig
from sim.leaves import LeafRegistry
from sim.mjcf_export import inline_assets
from sim.physics.drift import BaseDrift
from sim.physics.install import CapturePhysics, install_physics
from sim.physics.parking import Parking
from sim.robot_start import RobotAtStart, robot_at_start, site_tree, unsettled
from sim.scene_world import SceneNames, add_world
from sim.tree import TreeSpec, grow_tree
from sim.tree.chains import bending_shoots
from sim.tree.mjcf import add_tree
from sim.tree.wood import preload
from sim.world import World

# [m] Near clip plane of every camera. The wrist D435i itself measures nothing nearer than
# 0.17 m (its noise model turns nearer surfaces into false far depths), but a leaf entering the
# opening, 4 cm from the camera, must be drawn for a view of the capture.
NEAR_CLIP = 0.005


@dataclass
class Scene:
    """A compiled twin: its world (model, state, step, clock), the tree it holds, the names.

    Attributes:
        world: the physics every driver advances.
        physics: the capture and cut physics on it (tool plant, cut, suction, wind, attempts).
        reachable: (n_leaves,) True for the leaves within the arm's reach, which hinged slots
            may carry.
        reach: the farthest the end-effector's opening can get from the arm's base [m].
        standing: (7,) the Husky's free joint at rest on its tyres (position [m], quaternion);
            every reset starts it there, parked (`parking`).
    """

    config: SceneConfig
    streams: Streams
    mjcf_model: mjcf.RootElement
    world: World
    tree: TreeSpec
    T_world_tree: np.ndarray
    leaves: LeafRegistry
    reachable: np.ndarray
    reach: float
    names: SceneNames = field(default_factory=SceneNames)
    standing: np.ndarray = field(default_factory=lambda: unsettled())
    _physics: CapturePhysics | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        model = self.world.model
        self.parking = Parking(model, base_description().wheel_joints)
        self.arm_qpos_index = np.array(
            [model.jnt_qposadr[model.joint(n).id] for n in self.names.arm_joints])
        self.arm_ctrl_index = np.array([model.actuator(n).id for n in self.names.arm_actuators])
        self._base_body = model.body(self.names.arm_base).id
        self._base_qpos = model.jnt_qposadr[model.joint(self.names.base_joint).id]
        self.world.add_hook(before=self._ride, after=self._rode, on_reset=self._restart)
        self.drift = BaseDrift(self.world, self._base_qpos)  # after _restart at every reset

    @property
    def physics(self) -> CapturePhysics:
        """The capture and cut physics on the world (installed by `build_scene`)."""
        if self._physics is None:
            raise RuntimeError("this scene has no capture physics; build it with build_scene")
        return self._physics

    @property
    def dynamic(self) -> np.ndarray:
        """(n_leaves,) True for the leaves on hinged petioles now (`LeafRegistry.assign`)."""
        return self.leaves.dynamic

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled model (the world's)."""
        return self.world.model

    @property
    def data(self) -> mujoco.MjData:
        """The simulation state (the world's)."""
        return self.world.data

    def reset(self) -> None:
        """Puts the robot at its start pose with every leaf attached and at rest, time 0."""
        self.world.reset()

    def _restart(self) -> None:
        self.leaves.reset(self.data)
        self.data.qpos[self._base_qpos : self._base_qpos + 7] = self.standing
        self.parking.engage(self.data)
        self.set_arm(arm_pose(self.config.start_pose))

    def _ride(self, world: World) -> None:
        self.leaves.follow_twigs(world.data)

    def _rode(self, world: World) -> None:
        self.leaves.settle_twigs(world.data)

    def base_drift(self) -> tuple[float, float]:
        """The Husky's largest displacement from its start pose since the reset: [m], [deg]."""
        return self.drift.largest()

    def set_arm(self, q: np.ndarray) -> None:
        """Sets the arm's joints and position targets to `q` [rad] and updates kinematics."""
        self.data.qpos[self.arm_qpos_index] = q
        self.data.ctrl[self.arm_ctrl_index] = q
        self.world.forward()

    def T_world_base(self) -> np.ndarray:
        """Returns the (4, 4) pose of the arm's base_link in the world."""
        return body_pose(self.data, self._base_body)

    def xml(self) -> str:
        """Returns the scene as one self-contained MJCF document."""
        return self.mjcf_model.to_xml_string()

    def standalone_xml(self) -> str:
        """Returns the scene as one loadable MJCF document with its meshes inline."""
        return inline_assets(self.xml(), self.mjcf_model.get_assets())


def build_scene(config: SceneConfig | None = None, streams: Streams | int = 0,
                physics: PhysicsConfig | None = None, tree_streams: Streams | None = None) -> Scene:
    """Builds and compiles the twin for `config`; the same streams give an identical model.

    Args:
        config: what to build; None builds the indoor scene with the electrical end-effector.
        streams: the scene's random streams (an int: `Streams(seed)`): `tree_pose` draws the
            tree's yaw where the config leaves it free, `wind` seeds the gusts.
        physics: the capture and cut physics' settings; defaults if None.
        tree_streams: the tree's own streams (`tree` grows it); None: `streams`. A run that
            shows one tree in several poses grows it from the run's streams.
    """
    config = config or SceneConfig()
    streams = Streams(streams)
    tree_streams = streams if tree_streams is None else tree_streams
    root = assemble_robot(config.ee, config.joint5_real_limit)
    add_world(root, config)
    tree = grow_tree(config.tree_config, tree_streams.rng("tree"))
    robot = robot_at_start(config, root)
    yaw = (float(streams.rng("tree_pose").uniform(-np.pi, np.pi)) if config.tree_yaw is None
           else config.tree_yaw)
    T_world_tree = site_tree(tree, robot, config.camera_standoff, yaw)
    radius = robot.reach if config.dynamic_radius is None else config.dynamic_radius
    reachable = _within(tree, T_world_tree, robot.p_world_base, radius)
    bending = bending_shoots(tree, reachable) if config.bending_wood else None
    add_tree(root, tree, T_world_tree[:3, 3], yaw, reachable,
             n_hinged=config.max_dynamic_leaves, n_pool=config.n_pool, bending=bending,
             timestep=config.timestep)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    preload(model)
    model.vis.map.znear = NEAR_CLIP / model.stat.extent  # MuJoCo's znear is relative
    scene = Scene(config, streams, root, World(model), tree, T_world_tree,
                  LeafRegistry(model, tree, T_world_tree), reachable, robot.reach,
                  standing=robot.standing)
    first = _first_hinged(tree, T_world_tree, robot, reachable, config)
    scene.leaves.set_initial(scene.data, first)
    scene.reset()
    scene._physics = install_physics(scene.world, scene.leaves, config.ee, config.setting,
                                     physics, streams.seed("wind"))
    return scene


def _within(tree: TreeSpec, T_world_tree: np.ndarray, p_world: np.ndarray,
            radius: float) -> np.ndarray:
    """Mask of the leaves whose blade centre lies within `radius` [m] of a world point."""
    R, t = T_world_tree[:3, :3], T_world_tree[:3, 3]
    centers_world = tree.centers @ R.T + t
    return np.linalg.norm(centers_world - p_world, axis=1) < radius


def _first_hinged(
    tree: TreeSpec,
    T_world_tree: np.ndarray,
    robot: RobotAtStart,
    reachable: np.ndarray,
    config: SceneConfig,
) -> np.ndarray:
    """The leaves hinged at the start: reachable ones in the camera's view first.

    The leaves the wrist camera sees are the ones the detector reports and the arm approaches,
    so reachable leaves inside the camera's field of view come first, then the others nearest
    the work point (on the camera's axis 0.1 m beyond the standoff). A retrieval re-assigns
    the slots around its target (`LeafRegistry.assign`).
    """
    R, t = T_world_tree[:3, :3], T_world_tree[:3, 3]
    centers_world = tree.centers @ R.T + t
    T_world_camera = robot.T_world_camera
    p_cam = (centers_world - T_world_camera[:3, 3]) @ T_world_camera[:3, :3]
    depth = np.maximum(p_cam[:, 2], 1e-9)
    tan_x, tan_y = robot.view_tangents
    in_view = (p_cam[:, 2] > 0) & (np.abs(p_cam[:, 0]) < depth * tan_x) & (
        np.abs(p_cam[:, 1]) < depth * tan_y)
    work_point = T_world_camera[:3, 3] + (config.camera_standoff + 0.1) * T_world_camera[:3, 2]
    distance = np.linalg.norm(centers_world - work_point, axis=1)
    rank = np.where(reachable, distance - 100.0 * in_view, np.inf)
    order = np.argsort(rank)[: config.max_dynamic_leaves]
    return order[np.isfinite(rank[order])]
