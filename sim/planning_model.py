"""The approach planner's kinematic model: the arm, one end-effector and static obstacles.

The planning model is a compiled `mujoco.MjModel` whose world frame is the arm's `base_link`
frame and whose only joints are the six arm hinges. The end-effector's own joints, actuators and
equalities are stripped, so mink sees exactly the arm's degrees of freedom.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from dm_control import mjcf

from control.approach import RobotSpec
from sim import collision

ASSETS = Path(__file__).resolve().parents[1] / "assets"
ARM_XML = ASSETS / "kinova_j2n6s300" / "j2n6s300.xml"
EE_KINDS = ("electrical", "pneumatic")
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
    if ee not in EE_KINDS:
        raise ValueError(f"unknown end-effector {ee!r}; choose one of {EE_KINDS}")
    path = ASSETS / f"ee_{ee}" / f"ee_{ee}.xml"
    if not path.exists():
        raise FileNotFoundError(f"end-effector asset {path} not found")
    return mjcf.from_path(str(path))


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
    arm = mjcf.from_path(str(ARM_XML))
    arm.model = "arm"
    _strip_actuators(arm)
    if joint5_real_limit:
        lo, hi = arm.find("numeric", "joint_5_real_range").data
        arm.find("joint", "joint_5").range = [lo, hi]
    tool = load_end_effector(ee)
    tool.model = "ee"
    _freeze(tool)
    mount = tool.find("site", "camera_mount")
    camera_xml = ASSETS / "d435i" / "d435i.xml"
    if camera and mount is not None and camera_xml.exists():
        cam = mjcf.from_path(str(camera_xml))
        cam.model = "camera"
        _freeze(cam)
        mount.attach(cam)
    arm.find("site", "attachment_site").attach(tool)
    root = mjcf.RootElement(model="planning")
    root.attach(arm)
    _add_obstacles(root, husky_obstacles() if obstacles is None else list(obstacles))
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    return model, RobotSpec.from_model(model, prefix="arm/", ee_prefix="arm/ee/")
