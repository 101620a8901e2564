"""`leaftwin/LeafApproach-v0`: the Gymnasium adapter of the leaf-approach task on the twin.

The adapter only wires the pieces together: the task (`sim.envs.task`) owns the reset
distribution, the reward and the termination; the physics binding (`sim.envs.physics`) the
readouts of the scene; the action interfaces (`sim.envs.actions`) the step from an action to
joint targets.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from sim.envs.actions import JointDeltaAction, TwistAction
from sim.envs.config import ApproachEnvConfig, ResetRanges, RewardWeights
from sim.envs.observations import STATE_SIZE, state_vector
from sim.envs.scenes import SceneCache, bare_planning_model
from sim.envs.task import Episode, LeafApproachTask, StepOutcome
from sim.world import SimulationDiverged


class LeafApproachEnv(gymnasium.Env):
    """Bring the end-effector's opening onto an avocado leaf, tip first, until it is captured.

    The arm stands before a procedural tree in the twin; a target leaf is drawn at reset.
    An episode ends with success when the leaf is captured (blade inside the chamber, petiole
    across the cutting plane inside the opening), with failure on a collision of the arm with
    wood, the ground, the Husky or itself, on a joint-limit breach, or when the physics
    diverges (cause `diverged`, no reward, the last good observation; `info["error"]` says
    where), and is truncated at the time limit. `info["is_success"]` tells which;
    `info["reward_terms"]` holds the named terms whose sum is the reward; `info["cause"]` the
    reason an episode ended; `blade_inside`, `petiole_crossing` and `stem_left` [m] (0 without
    a crossing) the capture measurement.

    Observation `state` (float32, frames and units in the names; with
    `obs_mode="state+depth"` a dict of `state` and `depth`):

    | component | size | unit | meaning |
    |---|---|---|---|
    | `stem_in_opening` | 3 | m | target's blade base (stem end) in the opening frame |
    | `tip_in_opening` | 3 | m | target's blade tip in the opening frame |
    | `midrib_in_opening` | 3 | - | unit midrib direction (stem to tip) in the opening frame |
    | `normal_in_opening` | 3 | - | unit blade normal in the opening frame |
    | `leaf_size` | 2 | m | target's blade length and width |
    | `joint_pos` | 6 | rad | arm joint angles (Kinova convention) |
    | `joint_vel` | 6 | rad/s | arm joint speeds |
    | `suction` | 1 | - | suction flow as a share of full flow (0 without suction) |

    `depth`: (height, width) = `depth_size` reversed, the wrist camera's ideal depth [m],
    no return and beyond `depth_range` read as `depth_range`.

    Action (float32, each in [-1, 1]):

    | control | component | size | unit after scaling |
    |---|---|---|---|
    | `ee_twist` | `linear`: (vx, vy, vz) of the opening, its own frame | 3 | m/s |
    | `ee_twist` | `angular`: (wx, wy, wz) of the opening, its own frame | 3 | rad/s |
    | `joint_delta` | `joint_step`: target step of joint_1 to joint_6 | 6 | rad |

    Scaling: `max_linear_speed`, `max_angular_speed`, and `joint_step_share` times each
    joint's speed limit times `control_dt`.

    Args:
        ee, setting, target, obs_mode, control: the options (`sim.envs.config`).
        render_mode: None or 'rgb_array' (a view of the arm and the target).
        **options: any other `ApproachEnvConfig` field; `reward` and `reset` may be dicts.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, ee: str = "electrical", setting: str = "indoor",
                 target: str = "ground_truth", obs_mode: str = "state",
                 control: str = "ee_twist", render_mode: str | None = None,
                 **options: Any) -> None:
        self.config = make_config(ee=ee, setting=setting, target=target, obs_mode=obs_mode,
                                  control=control, **options)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; choose None or 'rgb_array'")
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1 / self.config.control_dt))}
        self.scenes = SceneCache(self.config)
        self.task = LeafApproachTask(self.config, self.scenes)
        model, self.robot_spec = bare_planning_model(self.config.ee)
        if self.config.control == "ee_twist":
            self.actions: TwistAction | JointDeltaAction = TwistAction(self.config, model,
                                                                       self.robot_spec)
        else:
            limited = model.jnt_limited.astype(bool)
            self.actions = JointDeltaAction(
                self.config, self.robot_spec, np.where(limited, model.jnt_range[:, 0], -np.inf),
                np.where(limited, model.jnt_range[:, 1], np.inf))
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = observation_space(self.config)
        self.episode: Episode | None = None
        self._last_observation: Any = None
        self._viewer: Any = None

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        """Draws a new episode from `self.np_random` (seeded by `seed`)."""
        super().reset(seed=seed)
        self.episode = self.task.initialize_episode(self.np_random)
        self._last_observation = self._observation()
        return self._last_observation, self._info(None)

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict]:
        """Applies one action for `control_dt` of simulated time."""
        if self.episode is None:
            raise RuntimeError("LeafApproachEnv.step called before reset")
        action = np.asarray(action, dtype=float)
        if action.shape != (6,) or not np.all(np.isfinite(action)):
            raise ValueError(f"action must be 6 finite numbers, got {action!r}")
        physics = self.episode.tree.physics
        q_target, qd_target = self.actions.targets(action, physics.joint_targets(),
                                                   physics.joint_positions())
        physics.command(q_target, qd_target)
        try:
            physics.advance(self.config.control_dt)
        except SimulationDiverged as error:
            return self._diverged(error)
        outcome = self.task.evaluate(self.episode)
        truncated = not outcome.terminated and self.task.truncated(self.episode)
        self._last_observation = self._observation()
        return (self._last_observation, outcome.reward, outcome.terminated, truncated,
                self._info(outcome))

    def _diverged(self, error: SimulationDiverged) -> tuple[Any, float, bool, bool, dict]:
        """Ends the episode on a diverged simulation; the observation is the last good one."""
        assert self.episode is not None
        outcome = self.task.diverged(self.episode)
        info = {**self._info(outcome), "error": str(error)}
        return self._last_observation, outcome.reward, True, False, info

    def _observation(self) -> Any:
        episode = self.episode
        assert episode is not None
        physics = episode.tree.physics
        T_frame_opening, target = self.task.observed_target(episode)
        state = state_vector(T_frame_opening, target, physics.joint_positions(),
                             physics.joint_velocities(), physics.suction_share())
        if self.config.obs_mode == "state":
            return state
        width, height = self.config.depth_size
        depth = physics.depth_image(width, height, self.config.depth_range)
        return {"state": state, "depth": depth.astype(np.float32)}

    def _info(self, outcome: StepOutcome | None) -> dict:
        episode = self.episode
        assert episode is not None
        info: dict[str, Any] = {"tree_seed": episode.tree.tree_seed, "target_leaf": episode.leaf,
                                "is_success": False, "cause": ""}
        if outcome is not None:
            info.update(is_success=outcome.cause == "captured", cause=outcome.cause,
                        reward_terms=dict(outcome.terms),
                        blade_inside=outcome.capture.blade_inside,
                        petiole_crossing=bool(np.isfinite(outcome.capture.stem_left)),
                        stem_left=float(np.nan_to_num(outcome.capture.stem_left)))
        return info

    def render(self) -> np.ndarray | None:
        """An RGB view of the arm and the target (render_mode 'rgb_array'), else None."""
        if self.render_mode != "rgb_array" or self.episode is None:
            return None
        from sim.envs.viewer import OverviewCamera

        physics = self.episode.tree.physics
        if self._viewer is None or self._viewer.model is not physics.model:
            self._close_viewer()
            self._viewer = OverviewCamera(physics.model)
        return self._viewer.render(physics.data, physics.opening_id)

    def _close_viewer(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def close(self) -> None:
        """Releases the renderers."""
        self._close_viewer()
        self.scenes.close()


def make_config(**options: Any) -> ApproachEnvConfig:
    """An `ApproachEnvConfig` from keyword options; unknown names are an error listing the valid.

    Raises:
        ValueError: an unknown option or an invalid value.
    """
    valid = {f.name for f in dataclasses.fields(ApproachEnvConfig)}
    unknown = sorted(set(options) - valid)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown}; valid options: {sorted(valid)}")
    for name, cls in (("reward", RewardWeights), ("reset", ResetRanges)):
        if isinstance(options.get(name), dict):
            options[name] = cls(**options[name])
    if "depth_size" in options:
        options["depth_size"] = tuple(options["depth_size"])
    return ApproachEnvConfig(**options)


def observation_space(config: ApproachEnvConfig) -> spaces.Space:
    """The observation space of an option set."""
    state = spaces.Box(-np.inf, np.inf, (STATE_SIZE,), np.float32)
    if config.obs_mode == "state":
        return state
    width, height = config.depth_size
    depth = spaces.Box(0.0, config.depth_range, (height, width), np.float32)
    return spaces.Dict({"state": state, "depth": depth})
