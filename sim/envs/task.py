"""The leaf-approach task: its reset distribution, reward terms and termination, on any RNG.

Kept apart from the physics (`sim.envs.physics`) and the Gymnasium adapter
(`sim.envs.leaf_approach`), as dm_control's `Task` is: the adapter hands it the environment's
generator at reset and asks it, after every control step, for the reward terms and whether the
episode has ended.

Reset draws, in order: the tree seed (from the pool), the Husky's planar offset and the arm's
joints around the start pose (redrawn until nothing hard touches the arm), and the target among
the tree's candidates (`sim.envs.targets`; for a perceived target, those the detector finds in
the wrist camera's view, with the depth noise drawn from the same generator) that the planner
can approach from the drawn pose (redrawn among the others where it cannot).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from control.approach import ApproachPlanner, LeafTarget, PlanConfig
from control.approach.target import approach_frames
from control.geometry import invert, mat_to_quat, quat_to_mat, rotation_z, site_pose
from sim.envs.capture import NO_CAPTURE, CaptureReading, measure_capture
from sim.envs.config import ApproachEnvConfig
from sim.envs.leaf_state import LeafPoints, leaf_points
from sim.envs.scenes import SceneCache, TreeScene, base_qpos_index, plan_config, planner_for
from sim.envs.targets import perceive, truth_in_base

CUT_MARGIN = PlanConfig().cut_margin  # the cut lies this far past the blade base [m]
TERMS = ("progress", "alignment", "capture", "collision", "joint_limit", "time")


@dataclass
class Episode:
    """One episode's state.

    Attributes:
        tree: the scene it runs in.
        leaf: the target leaf's index.
        perceived: the detector's estimate of the target (arm base frame), None for
            ground-truth targets.
        goal_in_carrier: (3,) the opening's final position on the leaf (cutter plane on the
            petiole, `control.approach.target.approach_frames`) in the frame of the body the
            leaf rides on, so it follows the leaf when it swings [m].
        state: the target as of the last evaluation, world frame.
        potential: the approach potential after the last step [m].
        alignment: the alignment score after the last step [-].
        steps: control steps taken.
        planner: the approach planner of this episode's scene at the drawn pose (its wood as
            obstacles), which found the target approachable; a scripted policy plans with it.
    """

    tree: TreeScene
    leaf: int
    perceived: LeafTarget | None
    goal_in_carrier: np.ndarray
    state: LeafPoints
    potential: float = 0.0
    alignment: float = 0.0
    steps: int = 0
    planner: ApproachPlanner | None = None


@dataclass(frozen=True)
class StepOutcome:
    """The task's judgement of one control step.

    Attributes:
        terms: the named reward terms; the reward is their sum.
        terminated: the episode ended (capture, collision or joint-limit breach).
        cause: 'captured', 'collision_<wood|ground|husky|self>', 'joint_limit', 'diverged'
            (the physics produced a non-finite state), or ''.
        capture: the capture measurement.
    """

    terms: dict[str, float]
    terminated: bool
    cause: str
    capture: CaptureReading

    @property
    def reward(self) -> float:
        """The sum of the terms."""
        return float(sum(self.terms.values()))


def approach_potential(p_opening: np.ndarray, goal: np.ndarray, midrib: np.ndarray,
                       lateral: float) -> float:
    """Distance to the goal plus `lateral` times the distance off the leaf's axis [m].

    Args:
        p_opening: (3,) the opening's position [m].
        goal: (3,) its final position on the leaf [m].
        midrib: (3,) unit midrib direction; the axis runs through `goal` along it.
        lateral: weight of the off-axis distance [-].
    """
    offset = p_opening - goal
    along = float(offset @ midrib)
    return float(np.linalg.norm(offset) + lateral * np.linalg.norm(offset - along * midrib))


def alignment_score(R_opening: np.ndarray, R_leaf: np.ndarray) -> float:
    """Mean of cos(opening axis, -midrib) and |cos(opening long side, across)|; 1 aligned."""
    axis = float(R_opening[:, 2] @ -R_leaf[:, 0])
    roll = abs(float(R_opening[:, 0] @ R_leaf[:, 1]))
    return 0.5 * (axis + roll)


class LeafApproachTask:
    """Reset distribution, reward and termination of the leaf approach."""

    def __init__(self, config: ApproachEnvConfig, scenes: SceneCache) -> None:
        self.config, self.scenes = config, scenes

    def initialize_episode(self, rng: np.random.Generator) -> Episode:
        """Draws the tree, the robot's pose and the target; returns the new episode.

        Raises:
            RuntimeError: no tree seed drawn within `reset.max_draws` has a target.
        """
        ranges = self.config.reset
        for _ in range(ranges.max_draws):
            tree = self.scenes.get(ranges.tree_seed_offset + int(rng.integers(ranges.tree_seeds)))
            if not tree.candidates or not self._place_robot(tree, rng):
                continue
            episode = self._approachable_episode(tree, self._choices(tree, rng), rng)
            if episode is not None:
                return episode
        raise RuntimeError(
            f"no target in {ranges.max_draws} draws from tree seeds "
            f"{ranges.tree_seed_offset}..{ranges.tree_seed_offset + ranges.tree_seeds - 1} "
            f"({self.config.setting}, {self.config.ee}, target {self.config.target})")

    def _place_robot(self, tree: TreeScene, rng: np.random.Generator) -> bool:
        """Resets the scene and draws the base offset and arm joints; False if never clear.

        Draws are repeated until nothing hard touches the arm.
        """
        ranges, scene = self.config.reset, tree.scene
        for _ in range(ranges.max_draws):
            scene.reset()
            offset = rng.uniform(-1.0, 1.0, 3) * [ranges.base_xy, ranges.base_xy, ranges.base_yaw]
            qpos = tree.base_qpos.copy()
            qpos[:2] += offset[:2]
            qpos[3:] = mat_to_quat(rotation_z(offset[2]) @ quat_to_mat(tree.base_qpos[3:]))
            scene.data.qpos[base_qpos_index(scene)] = qpos
            noise = rng.uniform(-ranges.joint_noise, ranges.joint_noise, 6)
            scene.set_arm(tree.q_start + noise)
            if not tree.physics.hard_contacts():
                tree.physics.hold()
                return True
        return False

    def _choices(self, tree: TreeScene, rng: np.random.Generator) -> dict:
        """Candidate -> what the policy will know of it (None: its live ground truth)."""
        if self.config.target == "ground_truth":
            return dict.fromkeys(tree.candidates)
        width, height = tree.scene.config.camera_resolution
        camera = tree.physics.renderer(width, height)
        return perceive(tree.scene, camera, rng, tree.candidates)

    def _approachable_episode(self, tree: TreeScene, choices: dict,
                              rng: np.random.Generator) -> Episode | None:
        """An episode on a drawn choice the planner can approach from the drawn pose, or None.

        The candidates were planned from the scene's nominal pose; the drawn base offset and
        joints can take a borderline leaf out of the planner's reach, so each drawn leaf is
        planned from the pose the episode starts at, and one that fails is not drawn again.
        """
        remaining, planner = sorted(choices), None
        while remaining:
            leaf = remaining.pop(int(rng.integers(len(remaining))))
            episode = self._episode(tree, leaf, choices[leaf])
            planner = planner or planner_for(tree.scene, plan_config(self.config))
            target = truth_in_base(episode.state, invert(tree.physics.T_world_base()))
            if planner.plan(tree.physics.joint_positions(), target).success:
                episode.planner = planner
                return episode
        return None

    def _episode(self, tree: TreeScene, leaf: int, perceived: LeafTarget | None) -> Episode:
        """A new episode on `leaf`, its goal fixed to the leaf's carrier body.

        The hinged slots go to the target and the leaves nearest it, so every leaf the tool can
        push on the way in is dynamic.
        """
        leaves, data = tree.scene.leaves, tree.physics.data
        centres = leaves.poses(data)[0]
        leaves.assign(data, np.argsort(np.linalg.norm(centres - centres[leaf], axis=1)))
        state = leaf_points(leaves, data, leaf)
        T_final, _ = approach_frames(truth_in_base(state, np.eye(4)),
                                     tree.physics.tool.cutter_depth, CUT_MARGIN)
        episode = Episode(tree, leaf, perceived, state.to_carrier(T_final[:3, 3]), state)
        episode.potential, episode.alignment = self._shaping(episode)
        return episode

    def observed_target(self, episode: Episode) -> tuple[np.ndarray, Any]:
        """(T_frame_opening (4, 4), the target in that frame) as the policy observes it.

        A perceived target is the detector's estimate, held in the arm's base frame; a ground
        truth target is the leaf as of the last evaluation, in the world frame.
        """
        physics = episode.tree.physics
        if episode.perceived is not None:
            return physics.T_base_opening(), episode.perceived
        return site_pose(physics.data, physics.opening_id), episode.state

    def _shaping(self, episode: Episode) -> tuple[float, float]:
        """(approach potential [m], alignment score [-]) of the opening on the leaf now."""
        state, physics = episode.state, episode.tree.physics
        data, site = physics.data, physics.opening_id
        potential = approach_potential(data.site_xpos[site],
                                       state.from_carrier(episode.goal_in_carrier),
                                       state.R[:, 0], self.config.reward.lateral)
        return potential, alignment_score(data.site_xmat[site].reshape(3, 3), state.R)

    def evaluate(self, episode: Episode) -> StepOutcome:
        """Judges the state after a control step; updates the episode's shaping state."""
        config, weights = self.config, self.config.reward
        physics = episode.tree.physics
        episode.state = leaf_points(episode.tree.scene.leaves, physics.data, episode.leaf)
        capture = measure_capture(physics, episode.leaf, config.capture_fraction)
        contacts = physics.hard_contacts()
        distance = physics.limit_distance()
        breached = bool(np.any(distance <= config.breach_margin))
        potential, alignment = self._shaping(episode)
        zone = np.clip(1.0 - distance / config.limit_margin, 0.0, 1.0)
        cause = (f"collision_{contacts[0]}" if contacts else "joint_limit" if breached
                 else "captured" if capture.captured else "")
        terms = {
            "progress": weights.progress * (episode.potential - potential),
            "alignment": weights.alignment * (alignment - episode.alignment),
            "capture": weights.capture if cause == "captured" else 0.0,
            "collision": -weights.collision if contacts else 0.0,
            "joint_limit": -weights.joint_limit * float(zone.sum())
            - (weights.breach if breached else 0.0),
            "time": -weights.time,
        }
        episode.potential, episode.alignment = potential, alignment
        episode.steps += 1
        return StepOutcome(terms, bool(cause), cause, capture)

    def diverged(self, episode: Episode) -> StepOutcome:
        """The outcome of a step whose physics diverged: the episode ends and earns nothing.

        MuJoCo has reset the scene's state by then, so nothing of it is judged.
        """
        episode.steps += 1
        return StepOutcome(dict.fromkeys(TERMS, 0.0), True, "diverged", NO_CAPTURE)

    def truncated(self, episode: Episode) -> bool:
        """True once the episode has run its time limit."""
        return episode.steps >= self.config.max_steps
