"""The scene's fixed parts: the names other parts address, and the world the robot stands in.

`SceneNames` are the compiled model's names of the robot's joints, sites, cameras and bodies;
`add_world` adds the ground, sky, lights and the physics and render options. The scene
(`sim.scene`) and the robot compiled alone (`sim.robot_start`) share both.
"""

from __future__ import annotations

from dataclasses import dataclass

from dm_control import mjcf

from sim.backdrop import add_backdrop
from sim.config import SceneConfig


@dataclass(frozen=True)
class SceneNames:
    """Names of the elements other parts address, as they appear in the compiled model."""

    arm_joints: tuple[str, ...] = tuple(f"arm/joint_{i}" for i in range(1, 7))
    arm_actuators: tuple[str, ...] = tuple(f"arm/joint_{i}" for i in range(1, 7))
    arm_base: str = "arm/base_link"
    attachment_site: str = "arm/attachment_site"
    opening_site: str = "arm/ee/opening"
    cutter_site: str = "arm/ee/cutter"
    depth_camera: str = "arm/ee/camera/depth"
    color_camera: str = "arm/ee/camera/color"
    base_body: str = "base_link"
    base_joint: str = "root"


def add_world(root: mjcf.RootElement, config: SceneConfig) -> None:
    """Adds the ground, sky, lights and the render and physics options."""
    root.option.timestep = config.timestep
    root.option.integrator = "implicitfast"
    # Resting leaves sleep (cost nothing in dynamics) until the tool, wind or suction wakes
    # them; the robot's tree has actuators and never sleeps.
    root.option.flag.sleep = "enable"
    visual = root.visual
    visual.map.znear = 0.01
    visual.map.zfar = 50.0
    visual.headlight.ambient = [0.35, 0.35, 0.35]
    visual.headlight.diffuse = [0.5, 0.5, 0.5]
    add_backdrop(root, "floor", size=[20, 20, 2.0], texrepeat=[8, 8])
    root.worldbody.add("light", name="sun", pos=[1.0, -1.0, 4.0], dir=[-0.2, 0.2, -1.0],
                       directional=True, diffuse=[0.6, 0.6, 0.6], castshadow=False)
