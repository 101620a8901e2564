"""Baseline policies for `leaftwin/LeafApproach-v0`: the planner's approach as actions, and noise.

`ScriptedApproach` plans the target with `control.approach` at reset (the offset pose one leaf
length beyond the tip, then the straight line in) from what the policy may know: the target as
observed (perceived or ground truth) and the tree's wood as the planner's obstacles. It then
tracks the plan: in `ee_twist` control as the twists of the opening that move the arm's joints
onto the plan's next sample, in `joint_delta` control as steps toward the planned joints. A
reference that the bounded action cannot reach in one step is slowed down to what it can. The
plans keep the twist IK's joint-limit margin (`sim.envs.scenes.plan_config`).
`UniformRandom` draws every action uniformly from the action space.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from control.approach import ApproachPlan
from control.geometry import invert, site_pose
from sim.envs.scenes import bare_planning_model, plan_config, planner_for
from sim.envs.targets import truth_in_base


class UniformRandom:
    """Uniform random actions, seeded."""

    def __init__(self, action_space, seed: int = 0) -> None:
        self.space = action_space
        self.space.seed(seed)

    def reset(self, env) -> None:
        """Nothing to prepare."""

    def act(self, observation) -> np.ndarray:
        """A uniform draw from the action space."""
        return self.space.sample()


class ScriptedApproach:
    """The planned approach, tracked with bounded actions.

    The plan's path (its joints, and the opening poses they give) is followed within the action
    bounds: the transit no faster than the plan's own timing (which keeps the joints' speed
    limits), the straight line at the planner's approach speed. At every step the reference
    moves to the furthest plan sample within one step's reach of the current reference, and it
    waits while the opening lags it by more than `lag` (`approach_lag` on the line, so that a
    lagging arm is brought back onto the line before it moves on).

    Args:
        lag: largest opening position error on the transit at which the reference moves on [m].
        approach_lag: the same on the straight approach [m].

    Attributes:
        plan: the last plan (`control.approach.ApproachPlan`), None before a reset.
    """

    def __init__(self, lag: float = 0.01, approach_lag: float = 0.002) -> None:
        self.plan: ApproachPlan | None = None
        self.lag, self.approach_lag = lag, approach_lag
        self._env = None
        self._kinematics: mink.Configuration | None = None
        self._site = ""
        self._approach_start = 0

    def reset(self, env) -> None:
        """Plans the current episode's target from the arm's current joints."""
        self._env = env = env.unwrapped
        model, spec = bare_planning_model(env.config.ee)
        self._kinematics, self._site = mink.Configuration(model), spec.opening_site
        episode, physics = env.episode, env.episode.tree.physics
        T_base_world = invert(physics.T_world_base())
        target = (episode.perceived if episode.perceived is not None
                  else truth_in_base(episode.state, T_base_world))
        planner = episode.planner or planner_for(episode.tree.scene, plan_config(env.config))
        plan = self.plan = planner.plan(physics.joint_positions(), target)
        self._index = 0
        if plan.success and plan.trajectory is not None:
            self._q = plan.trajectory.positions
            self._approach_start = plan.approach_start
            self._poses = _opening_poses(env.config.ee, self._q)
            self._approach_speed = planner.config.approach_speed
            self._samples_per_step = env.config.control_dt / planner.config.control_dt

    def act(self, observation) -> np.ndarray:
        """The action toward the next reference on the plan (zeros without a plan: hold)."""
        env = self._env
        if env is None or self.plan is None or not self.plan.success:
            return np.zeros(6, dtype=np.float32)
        T_now = env.episode.tree.physics.T_base_opening()
        lag = self.approach_lag if self._index >= self._approach_start else self.lag
        if np.linalg.norm(T_now[:3, 3] - self._poses[self._index][:3, 3]) <= lag:
            self._index = self._next_index(env.config)
        if env.config.control == "ee_twist":
            action = self._twist_toward(env, self._q[self._index])
        else:
            action = self._step_toward(env, self._q[self._index])
        return (action / max(1.0, float(np.max(np.abs(action))))).astype(np.float32)

    def _next_index(self, config) -> int:
        """The furthest plan sample within one control step of the current reference."""
        assert self.plan is not None
        here = self._poses[self._index]
        ahead = self._poses[self._index:]
        approach = np.arange(self._index, len(self._poses)) >= self._approach_start
        speed = np.where(approach, min(self._approach_speed, config.max_linear_speed),
                         config.max_linear_speed)
        moved = np.linalg.norm(ahead[:, :3, 3] - here[:3, 3], axis=1)
        cos = (np.einsum("ij,nij->n", here[:3, :3], ahead[:, :3, :3]) - 1.0) / 2.0
        turned = np.arccos(np.clip(cos, -1.0, 1.0))
        on_time = approach | (np.arange(len(ahead)) <= self._samples_per_step)
        within = ((moved <= speed * config.control_dt)
                  & (turned <= config.max_angular_speed * config.control_dt) & on_time)
        blocked = np.flatnonzero(~within)
        last = len(ahead) - 1 if len(blocked) == 0 else max(int(blocked[0]) - 1, 1)
        return min(self._index + last, len(self._poses) - 1)

    def _twist_toward(self, env, q_reference: np.ndarray) -> np.ndarray:
        """The twist of the opening that moves the commanded joints onto the reference's.

        The opening's Jacobian at the commanded joints (the servos' targets, not the measured
        ones: the arm follows its targets with a lag that the twist must not add again) times
        the joint step to the plan, normalised. A twist of the joint step, not of the pose
        error: the pose error alone lets the IK slide onto another arm configuration with the
        same opening pose (elbow or wrist flipped), from where the plan's path runs through
        a singularity; the joint step keeps the arm on the plan's branch.
        """
        assert self._kinematics is not None
        targets = env.episode.tree.physics.joint_targets()
        self._kinematics.update(targets)
        J_opening = self._kinematics.get_frame_jacobian(self._site, "site")
        twist = J_opening @ (q_reference - targets) / env.config.control_dt
        return twist / env.actions.scale

    def _step_toward(self, env, q_reference: np.ndarray) -> np.ndarray:
        physics = env.episode.tree.physics
        return (q_reference - physics.joint_targets()) / env.actions.step


def _opening_poses(ee: str, q: np.ndarray) -> np.ndarray:
    """(T, 4, 4) the opening's pose in the arm's base frame at each row of joints `q`."""
    model, spec = bare_planning_model(ee)
    data = mujoco.MjData(model)
    poses = np.empty((len(q), 4, 4))
    for row, joints in enumerate(q):
        data.qpos[:] = joints
        mujoco.mj_kinematics(model, data)
        poses[row] = site_pose(data, spec.opening_id)
    return poses
