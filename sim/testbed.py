"""Small scenes for one attempt: a tool on a force-limited carriage, a few leaves, a twig.

The scene holds the end-effector, a few hand-placed leaves on their wood and the ground. The
carriage moves the tool along x, y, z on three slides driven by position servos limited to
`CARRIAGE_FORCE`, as a robot arm's controller would push (Kinova Gen-2: about 20-40 N at the
tool); the tool keeps its orientation. Wood stops it, leaves give way. Everything else is the
twin's own: the leaves' slots and registry, the tool asset, `install_physics`. The scenes for
each outcome class are in `tests/physics`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from control.interfaces import Clock, EndEffector, EndEffectorState, EndEffectorStatus
from control.robot.assets import end_effector_xml
from control.robot.mjcf import load
from control.sequencer.cutter import wait_for
from sim.backdrop import add_backdrop
from sim.config import PhysicsConfig, SceneConfig
from sim.drivers.firmware_link import TwinEndEffector, firmware_end_effector
from sim.leaves import LeafRegistry
from sim.physics.attempt import score_attempt
from sim.physics.install import CapturePhysics, install_physics
from sim.physics.outcome import AttemptRecord
from sim.tree import Branch, LeafSpec, TreeConfig, TreeSpec, blade
from sim.tree.mjcf import add_tree
from sim.world import World

CARRIAGE_FORCE = 30.0  # [N] the most the carriage pushes along each axis
CARRIAGE_GAIN = 2000.0  # [N/m] its position servo's stiffness
CARRIAGE_DAMPING = 60.0  # [N s/m] about critical for the tool's half kilogram
POLL = 0.01  # [s] how often an attempt asks the cutter for its status


def hanging_leaf(index: int, petiole_base, length: float = 0.09, width: float = 0.048,
                 petiole: float = 0.03, droop: float = 0.0, fold: float = 0.0,
                 across=(1.0, 0.0, 0.0)) -> LeafSpec:
    """A leaf hanging straight down from `petiole_base` (3,) [m], blade across `across`."""
    m = np.array([0.0, 0.0, -1.0])
    a = np.asarray(across, dtype=float)
    a = a - (a @ m) * m
    a /= np.linalg.norm(a)
    R = np.column_stack([m, a, np.cross(m, a)])
    p0 = np.asarray(petiole_base, dtype=float)
    base = p0 + petiole * m
    centre = base + R @ np.array([0.5 * length, 0.0, blade.centre_height(length, droop)])
    return LeafSpec(index, 0, p0, base, centre, R, length, width, petiole, droop, fold,
                    "elliptic", "healthy", np.array([0.2, 0.45, 0.12]))


def twig(index: int, start, end, radius: float = 0.004) -> Branch:
    """A straight piece of wood [m]."""
    return Branch(index, np.asarray(start, dtype=float), np.asarray(end, dtype=float), radius)


@dataclass
class Testbed:
    """A compiled small scene and its parts.

    Attributes:
        world, leaves, physics: as in the twin's scene.
        end_effector: the serial client over the firmware model on the plant, as in the twin
            (None when built without the firmware).
        T_carriage_opening: (4, 4) the opening frame in the carriage's frame.
    """

    world: World
    leaves: LeafRegistry
    physics: CapturePhysics
    end_effector: TwinEndEffector | None
    T_carriage_opening: np.ndarray
    _joints: np.ndarray
    _slides: np.ndarray
    _servos: np.ndarray

    def connect_firmware(self) -> TwinEndEffector:
        """Puts the firmware model in the loop (if it is not yet) and returns its client."""
        if self.end_effector is None:
            self.end_effector = firmware_end_effector(self.physics.plant)
        return self.end_effector

    def opening_at(self, T_world_opening: np.ndarray) -> np.ndarray:
        """The carriage position (3,) [m] that puts the opening at `T_world_opening`'s origin."""
        return T_world_opening[:3, 3] - self.T_carriage_opening[:3, 3]

    def place(self, p_world_opening: np.ndarray) -> None:
        """Puts the tool (at rest) with its opening at `p_world_opening` (3,) [m]."""
        target = self.opening_at(_at(p_world_opening))
        d, m = self.world.data, self.world.model
        d.qpos[self._slides] = target
        d.qvel[m.jnt_dofadr[self._joints]] = 0.0
        d.ctrl[self._servos] = target
        self.world.forward()

    def move(self, p_from: np.ndarray, p_to: np.ndarray, speed: float,
             settle: float = 0.2) -> None:
        """Drives the opening in a straight line at `speed` [m/s], then holds for `settle` [s]."""
        a, b = self.opening_at(_at(p_from)), self.opening_at(_at(p_to))
        steps = int(np.ceil(np.linalg.norm(b - a) / speed / self.world.timestep))
        for k in range(1, steps + 1):
            self.world.data.ctrl[self._servos] = a + (b - a) * k / steps
            self.world.step()
        self.world.sleep(settle)

    def attempt(self, target: int, p_from, p_to, speed: float = 0.08,
                drop: float = 0.3) -> AttemptRecord:
        """One attempt: place, begin, approach, cut (until ready or fault), drop, score."""
        self.place(np.asarray(p_from, dtype=float))
        ee = self.end_effector
        if ee is None:
            raise ValueError("this testbed has no end-effector driver (built with firmware=False)")
        ee.arm()
        self.physics.attempt.begin(target)
        self.move(np.asarray(p_from, dtype=float), np.asarray(p_to, dtype=float), speed)
        cut_when_ready(ee, self.world)
        self.world.sleep(drop)
        return score_attempt(self.physics, target)


def cut_when_ready(end_effector: EndEffector, clock: Clock, ready_timeout: float = 5.0,
         stroke_timeout: float = 2.0) -> EndEffectorStatus:
    """Waits until the cutter is ready, cuts, and waits until it is ready again or faulted."""
    wait_for(end_effector, clock, lambda s: s.ready, ready_timeout, POLL)
    end_effector.cut()
    done = (EndEffectorState.READY, EndEffectorState.FAULT, EndEffectorState.STOPPED)
    return wait_for(end_effector, clock, lambda s: s.state in done, stroke_timeout, POLL)[0]


def _at(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _carriage(root: mjcf.RootElement, ee: str) -> None:
    """The three-slide carriage carrying the tool, its opening pointing up (+z)."""
    body = root.worldbody.add("body", name="carriage", pos=[0, 0, 0], gravcomp=1)
    body.add("inertial", pos=[0, 0, 0], mass=0.2, diaginertia=[1e-3, 1e-3, 1e-3])
    for axis, name in zip(np.eye(3), ("x", "y", "z"), strict=True):
        body.add("joint", name=f"carriage_{name}", type="slide", axis=axis,
                 damping=CARRIAGE_DAMPING)
        root.actuator.add("position", name=f"carriage_{name}", joint=f"carriage_{name}",
                          kp=CARRIAGE_GAIN, forcerange=[-CARRIAGE_FORCE, CARRIAGE_FORCE],
                          forcelimited=True)
    mount = body.add("site", name="mount")
    arm = mjcf.RootElement(model="arm")
    arm.worldbody.add("site", name="attachment_site")
    arm.find("site", "attachment_site").attach(load(end_effector_xml(ee), "ee"))
    mount.attach(arm)


def build_testbed(ee: str, leaves: list[LeafSpec], branches: list[Branch],
                  physics: PhysicsConfig | None = None, seed: int = 0,
                  firmware: bool = True) -> Testbed:
    """Compiles a testbed: the tool `ee`, the leaves (every one hinged) on the wood, the ground.

    Args:
        ee: 'electrical' or 'pneumatic'.
        leaves: the leaves, indices 0..n-1, in the world frame (the tree frame is the world's).
        branches: the wood.
        physics: the physics settings (calm air: the testbed is indoors).
        seed: the physics seed.
        firmware: drive the tool through the serial client and the firmware model, as the
            twin does (False: nothing drives the plant, for tests of the plant itself).
    """
    root = mjcf.RootElement(model="testbed")
    timestep = SceneConfig().timestep  # the twin's step, so the testbed has its physics
    root.option.flag.sleep = "enable"
    add_backdrop(root, "floor", size=[3, 3, 0.1], texrepeat=[8, 8])
    root.worldbody.add("light", name="sun", pos=[0.5, -0.5, 2.0], dir=[-0.2, 0.2, -1.0],
                       directional=True)
    _carriage(root, ee)
    # after the tool: its asset's own option (a 2 ms step) would replace the twin's
    root.option.timestep = timestep
    root.option.integrator = "implicitfast"
    tree = TreeSpec(TreeConfig.indoor(), tuple(branches), tuple(leaves), None)
    every = np.ones(len(leaves), dtype=bool)
    add_tree(root, tree, np.zeros(3), 0.0, every, n_hinged=len(leaves), n_pool=len(leaves),
             timestep=timestep)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    world = World(model)
    registry = LeafRegistry(model, tree, np.eye(4))
    registry.set_initial(world.data, np.arange(len(leaves)))
    world.add_hook(on_reset=lambda: registry.reset(world.data))
    physics_ = install_physics(world, registry, ee, "indoor", physics, seed)
    joints = np.array([model.joint(f"carriage_{a}").id for a in "xyz"])
    slides = model.jnt_qposadr[joints]
    servos = np.array([model.actuator(f"carriage_{a}").id for a in "xyz"])
    world.forward()
    opening = physics_.tool.T_world_opening(world.data)
    opening[:3, 3] -= world.data.xpos[model.body("carriage").id]
    end_effector = firmware_end_effector(physics_.plant) if firmware else None
    return Testbed(world, registry, physics_, end_effector, opening,
                   joints, slides, servos)
