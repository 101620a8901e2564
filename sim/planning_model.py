"""The approach planner's kinematic model: the arm, one end-effector and static obstacles.

The planning model is a compiled `mujoco.MjModel` whose world frame is the arm's `base_link`
frame and whose only joints are the six arm hinges. The end-effector's own joints, actuators and
equalities are stripped, so mink sees exactly the arm's degrees of freedom.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from control.approach import RobotSpec
from sim import collision
from sim.assets import ARM_XML, D435I_XML, custom_numeric, end_effector_xml, load

# Husky chassis and ground in the arm's base frame: the arm base sits 0.384 m above the ground at
# (0.409, 0, 0.251) from the Husky's base_link (reference/hardware.md); the chassis collision box is
# 0.9874 x 0.5709 x 0.2475 m with its top just under the arm's mounting plate.
ARM_HEIGHT = 0.384
CHASSIS_HALF = (0.4937, 0.28545, 0.12375)
CHASSIS_CENTER = (-0.409, 0.0, -0.01 - 0.12375)


@dataclass(frozen=True)
class Capsule:
    """A capsule obstacle (trunk or branch segment) in the arm's base frame.

    Attributes:
        p_from: (3,) one end of the axis [m]. p_to: (3,) the other end [m]. radius: [m].
        name: geom name in the planning model (unique).
    """

    p_from: np.ndarray
    p_to: np.ndarray
    radius: float
    name: str


@dataclass(frozen=True)
class Box:
    """A box obstacle in the arm's base frame.

    Attributes:
        center: (3,) [m]. half_size: (3,) half extents [m]. R: (3, 3) orientation. name: geom name.
    """

    center: np.ndarray
    half_size: np.ndarray
    R: np.ndarray
    name: str


def husky_obstacles() -> list[Box]:
    """Returns the Husky chassis and the ground (as a thin wide box) in the arm's base frame."""
    eye = np.eye(3)
    ground = Box(np.array([0.0, 0.0, -ARM_HEIGHT - 0.05]), np.array([3.0, 3.0, 0.05]), eye,
                 "ground")
    chassis = Box(np.array(CHASSIS_CENTER), np.array(CHASSIS_HALF), eye, "chassis")
    return [chassis, ground]


def load_end_effector(ee: str | mjcf.RootElement) -> mjcf.RootElement:
    """Loads `assets/ee_<kind>/ee_<kind>.xml`, or passes through a PyMJCF tool model.

    Raises:
        ValueError: `ee` is not one of the end-effector kinds.
        FileNotFoundError: the end-effector asset does not exist (yet).
    """
    if isinstance(ee, mjcf.RootElement):
        return ee
    return load(end_effector_xml(ee), "ee")


def _freeze(model: mjcf.RootElement) -> None:
    """Removes joints and everything that drives them, so the model is one rigid tool."""
    for tag in ("actuator", "equality", "tendon", "sensor"):
        section = getattr(model, tag)
        for child in list(section.all_children()):
            child.remove()
    for key in model.find_all("key"):
        key.remove()
    for joint in model.find_all("joint"):
        joint.remove()


def _strip_actuators(arm: mjcf.RootElement) -> None:
    """The planner needs no actuators; keyframes keep their qpos only."""
    for actuator in list(arm.actuator.all_children()):
        actuator.remove()
    for key in arm.find_all("key"):
        key.ctrl = None


def _add_obstacles(root: mjcf.RootElement, obstacles: list[Capsule | Box]) -> None:
    for obstacle in obstacles:
        common = dict(
            name=obstacle.name,
            contype=collision.WOOD_CONTYPE,
            conaffinity=collision.WOOD_CONAFFINITY,
            group=3,
            rgba=[0.45, 0.3, 0.2, 0.4],
        )
        if isinstance(obstacle, Capsule):
            fromto = np.concatenate([obstacle.p_from, obstacle.p_to])
            root.worldbody.add("geom", type="capsule", fromto=fromto, size=[obstacle.radius],
                               **common)
        elif isinstance(obstacle, Box):
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, np.asarray(obstacle.R, float).ravel())
            root.worldbody.add("geom", type="box", pos=obstacle.center, quat=quat,
                               size=obstacle.half_size, **common)
        else:
            raise TypeError(f"obstacle must be a Capsule or Box, got {type(obstacle).__name__}")


def build_planning_model(
    ee: str | mjcf.RootElement,
    obstacles: list[Capsule | Box] | None = None,
    joint5_real_limit: bool = False,
    camera: bool = True,
) -> tuple[mujoco.MjModel, RobotSpec]:
    """Builds the planning model and resolves its description for the planner.

    Args:
        ee: "electrical", "pneumatic", or a PyMJCF tool model with sites `opening` and `cutter`.
        obstacles: static obstacles in the arm's base frame; None gives `husky_obstacles()`.
        joint5_real_limit: limit joint_5 to the real arm's 65-295 deg (kinova-ros issue 444).
        camera: mount the D435i at the end-effector's `camera_mount` site when both exist.

    Returns:
        The compiled model (world = arm base_link, nq = 6) and its `RobotSpec`.
    """
    arm = load(ARM_XML, "arm", keep_keys=True)  # the arm alone has dofs: its keys align
    _strip_actuators(arm)
    if joint5_real_limit:
        arm.find("joint", "joint_5").range = custom_numeric(arm, "joint_5_real_range")
    tool = load_end_effector(ee)
    tool.model = "ee"
    _freeze(tool)
    mount = tool.find("site", "camera_mount")
    if camera and mount is not None:
        cam = load(D435I_XML, "camera")
        _freeze(cam)
        mount.attach(cam)
    arm.find("site", "attachment_site").attach(tool)
    root = mjcf.RootElement(model="planning")
    root.attach(arm)
    _add_obstacles(root, husky_obstacles() if obstacles is None else list(obstacles))
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    _add_hull(tool, model)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    return model, RobotSpec.from_model(model, prefix="arm/", ee_prefix="arm/ee/")


def _add_hull(tool: mjcf.RootElement, model: mujoco.MjModel) -> None:
    """Adds `hull`, a box enclosing the end-effector's and camera's collision geoms (+2 mm).

    The planner's collision-avoidance limit uses it in their place; MuJoCo's contact check of the
    finished plan sees both (the hull is conservative: it encloses the real geometry).
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    site = model.site("arm/attachment_site").id
    R_site, p_site = data.site_xmat[site].reshape(3, 3), data.site_xpos[site]
    corners = []
    for g in range(model.ngeom):
        if not model.geom(g).name.startswith("arm/ee/") or not model.geom_contype[g]:
            continue
        center, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        local = center + signs * half  # corners in the geom frame
        world = local @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        corners.append((world - p_site) @ R_site)  # into the tool (site) frame
    if not corners:
        return
    points = np.concatenate(corners)
    low, high = points.min(axis=0) - 0.002, points.max(axis=0) + 0.002
    tool.worldbody.add("geom", name="hull", type="box", pos=(low + high) / 2,
                       size=(high - low) / 2, contype=collision.ROBOT_CONTYPE,
                       conaffinity=collision.ROBOT_CONAFFINITY, group=3, rgba=[1, 1, 1, 0.1],
                       mass=0.0)


def tree_obstacles(tree, T_base_tree: np.ndarray, center: np.ndarray | None = None,
                   radius: float = np.inf) -> list[Capsule | Box]:
    """Returns a tree's wood (and pot) as obstacles in the arm's base frame.

    Args:
        tree: a `sim.tree.TreeSpec` (or anything with `.branches` of start, end, radius, index
            and `.pot` of radius, height, or None).
        T_base_tree: (4, 4) pose of the tree frame in the arm's base frame.
        center: (3,) base-frame point; with `radius` [m], keeps only branches passing nearer.
        radius: see `center`.
    """
    R, p = T_base_tree[:3, :3], T_base_tree[:3, 3]
    obstacles: list[Capsule | Box] = []
    for branch in tree.branches:
        start, end = R @ branch.start + p, R @ branch.end + p
        if center is not None and _segment_distance(center, start, end) > radius + branch.radius:
            continue
        name = "trunk" if branch.index == 0 else f"branch_{branch.index:03d}"
        obstacles.append(Capsule(start, end, float(branch.radius), name))
    if tree.pot is not None:
        half = np.array([tree.pot.radius, tree.pot.radius, tree.pot.height / 2])
        center_pot = R @ np.array([0.0, 0.0, tree.pot.height / 2]) + p
        obstacles.append(Box(center_pot, half, R, "pot"))
    return obstacles


def _segment_distance(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> float:
    axis = end - start
    s = np.clip((point - start) @ axis / max(float(axis @ axis), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(point - (start + s * axis)))
