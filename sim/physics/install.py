"""The twin's capture and cut physics, put together on one world: `install_physics`.

The parts, each a hook on the world's step (so whoever steps the world runs them): the tool
plant (actuators and sensors), the cut detector, the contact ledger, the air on the leaves
(suction of the pneumatic tool, wind in the field) and the attempt watch.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from control.robot import collision
from sim.config import PhysicsConfig
from sim.leaves import LeafRegistry
from sim.physics.airflow import Air
from sim.physics.attempt import AttemptWatch
from sim.physics.coverage import leaves_along, leaves_near
from sim.physics.cut import CutDetector
from sim.physics.ledger import ContactLedger
from sim.physics.plant import ToolPlant
from sim.physics.suction import SPEED_LIMIT, Suction
from sim.physics.tool import ToolGeometry
from sim.physics.wind import GustField
from sim.world import World


@dataclass
class CapturePhysics:
    """The capture and cut physics of one twin.

    Attributes:
        world: the world the parts hook into. leaves: its leaves. config: the settings.
        tool: the end-effector's geometry. plant: its actuators and sensors.
        cut: the cut detector. ledger: the contact impulses. air: drag on the leaves.
        suction: the pneumatic tool's suction (None for the electrical tool).
        wind: the gusts (None when calm). attempt: the current attempt's bookkeeping.
        last_motion: leaves touchable along the last arm motion, the neighbours they can
            push, and those hinged for it.
        path_geoms: the robot's collision geoms that sweep through the canopy when the arm
            moves: the arm's links, the tool and its camera (`moving_geoms`).
    """

    world: World
    leaves: LeafRegistry
    config: PhysicsConfig
    tool: ToolGeometry
    plant: ToolPlant
    cut: CutDetector
    ledger: ContactLedger
    air: Air
    suction: Suction | None = None
    wind: GustField | None = None
    attempt: AttemptWatch = field(init=False)
    last_motion: dict[str, int] = field(
        default_factory=lambda: {"touchable": 0, "neighbours": 0, "hinged": 0})
    path_geoms: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.attempt = AttemptWatch(self)
        self.path_geoms = moving_geoms(self.world.model, self.tool)

    def hinge_along(self, qpos_index: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """Hinges the leaves the tool can touch along an arm motion, before it moves.

        Leaves hinged already keep their motion; the others are re-assigned, so every leaf whose
        petiole or blade comes within the coverage margin of the arm's, tool's or camera's true
        shape on the way is dynamic and collides (`sim.physics.coverage.leaves_along` on
        `path_geoms`), those nearest the motion's end first when there are more than slots;
        after them the leaves those can touch when pushed (`coverage.leaves_near`), so a
        touched leaf never passes through a static neighbour.

        Args:
            qpos_index: (6,) the arm joints' qpos addresses.
            positions: (T, 6) the motion's joint positions [rad], in order.

        Returns:
            The leaves hinged now.
        """
        model, data = self.world.model, self.world.data
        touch = leaves_along(model, data, self.leaves, qpos_index, positions, self.path_geoms)
        pushed = leaves_near(model, data, self.leaves, touch)
        hinged = self.leaves.assign(data, np.concatenate([touch, pushed]))
        self.last_motion = {"touchable": len(touch), "neighbours": len(pushed),
                            "hinged": len(hinged)}
        return hinged

    def commanded_shut(self) -> bool:
        """Whether the tool's actuator is commanded to close now."""
        p = self.plant
        if p.kind == "electrical":
            return bool(self.world.data.ctrl[self.tool.actuator] > p.servo_open + 1e-6)
        return p.valve()


def moving_geoms(model: mujoco.MjModel, tool: ToolGeometry) -> np.ndarray:
    """The collision geoms on the arm's links (`arm/...` bodies) and the tool's, sorted."""
    arm = [g for g in range(model.ngeom) if model.geom_contype[g] & collision.ROBOT
           and model.body(model.geom_bodyid[g]).name.startswith("arm/")]
    return np.union1d(np.asarray(arm, dtype=int), tool.tool_geoms)


def install_physics(world: World, leaves: LeafRegistry, ee: str, setting: str,
                    config: PhysicsConfig | None = None, seed: int = 0) -> CapturePhysics:
    """Builds every part on `world` and applies the config's pressure and torque settings.

    Args:
        world: the compiled twin.
        leaves: its leaf registry.
        ee: 'electrical' or 'pneumatic'.
        setting: 'indoor' or 'field' (the field is windy by default).
        config: the physics settings; defaults if None.
        seed: seeds the gusts.
    """
    config = config or PhysicsConfig()
    tool = ToolGeometry.from_model(world.model, world.data, ee)
    plant = ToolPlant(world, tool, leaves)
    if ee == "pneumatic" and config.supply_pressure is not None:
        plant.set_supply_pressure(config.supply_pressure)
    if ee == "electrical" and config.servo_torque_limit is not None:
        plant.set_servo_torque_limit(config.servo_torque_limit)
    air = Air(world, leaves, config.air_density, config.drag_coefficient)
    physics = CapturePhysics(world, leaves, config, tool, plant,
                             CutDetector(world, tool, leaves, config.cut),
                             ContactLedger(world, leaves, tool.tool_geoms), air)
    if ee == "pneumatic":
        physics.suction = Suction(world, plant, tool, leaves, config.suction,
                                  config.air_density)
        air.add(physics.suction.cavity_field, SPEED_LIMIT)
        air.add(physics.suction.front_field)
    wind = config.wind_in(setting)
    if wind is not None:
        centres = leaves.poses(world.data)[0]
        physics.wind = GustField(wind, centres.min(axis=0), centres.max(axis=0),
                                 seed)
        air.add(physics.wind)
        world.add_hook(on_reset=physics.wind.reset)
    return physics
