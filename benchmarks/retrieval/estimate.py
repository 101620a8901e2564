"""What each trial will cost before it runs: the order trials are handed out in, the plan's time.

A trial's cost is set by how many leaves it works through, and that is known in part before it
runs: its draws (`TrialSpec.draw`: the camera's standoff, the tree's yaw, the tree's streams)
place the tree, so the leaves of the trial's tree within the arm's reach and inside the wrist
camera's view from the start pose can be counted without compiling the scene (the robot alone
is compiled once, each distinct tree grown once). From that count, the rule is

    detections  = DETECTED_PER_LEAF * leaves in reach and view
    considered  = min(detections, max_queue) per capture (all of them when max_queue is 0)
    simulated   = SIM_S_PER_DETECTION * considered * captures                          [s]
    cpu         = BUILD_CPU_S + simulated / SIM_PER_CPU                                 [s]

with the constants measured on whole trials of the indoor_pneumatic preset (below). The
estimate ranks the trials (longest first, so that no worker is left with a long trial when
the others are done) and sizes the plan's time; how many detected leaves turn out viable is
learnt only by running, so the progress corrects the time left by the ratio of the finished
trials' wall time to their estimates (`benchmarks.retrieval.progress.Forecast`).
"""

from __future__ import annotations

import functools
import heapq

import numpy as np

from benchmarks.retrieval.config import RetrievalConfig
from benchmarks.retrieval.trial import TrialSpec

# Measured on `leaftwin bench --trials 2 --seed S --workers 1` (indoor_pneumatic, seeds 0 and
# 1: four trials) on the 2-core development machine, each trial's record against its count of
# leaves in reach and view (`leaves_in_reach`):
DETECTED_PER_LEAF = 0.365  # detections per leaf in reach and view: 398 of 1091 leaves
SIM_S_PER_DETECTION = 0.96  # simulated time per detection considered [s]: 383 s for 398
SIM_PER_CPU = 3.1  # simulated seconds per CPU second of a whole trial: 383 s in 122.9 s
BUILD_CPU_S = 2.0  # CPU time of a trial that simulates nothing (seed 1's second: 0.4 s) [s]


def trial_cpu_s(config: RetrievalConfig, leaves: int) -> float:
    """The estimated CPU time of one trial whose tree has `leaves` in reach and view [s]."""
    sequencer = config.bench.sequencer
    detections = DETECTED_PER_LEAF * leaves
    considered = min(detections, sequencer.max_queue) if sequencer.max_queue else detections
    simulated = SIM_S_PER_DETECTION * considered * max(1, sequencer.captures)
    return BUILD_CPU_S + simulated / SIM_PER_CPU


def estimates(config: RetrievalConfig, indices: list[int]) -> dict[int, float]:
    """The estimated CPU time of each trial [s], by trial number."""
    if not indices:
        return {}
    counts = leaves_in_reach(config, tuple(indices))
    return {i: trial_cpu_s(config, counts[i]) for i in indices}


def longest_first(costs: dict[int, float]) -> list[int]:
    """The trials in the order they are handed out: the costliest first, ties by number."""
    return sorted(costs, key=lambda i: (-costs[i], i))


def makespan(costs: list[float], workers: int) -> float:
    """The time `workers` take for these costs handed out longest first, one at a time."""
    loads = [0.0] * max(1, workers)
    for cost in sorted(costs, reverse=True):
        heapq.heapreplace(loads, loads[0] + cost)
    return max(loads)


@functools.lru_cache(maxsize=4)
def leaves_in_reach(config: RetrievalConfig, indices: tuple[int, ...]) -> dict[int, int]:
    """Each trial's count of leaves within the arm's reach and in the wrist camera's view.

    The tree is grown and placed as the trial's scene does it (`sim.scene.build_scene`), at
    the trial's drawn standoff and yaw, from the robot's start pose; nothing is simulated.
    """
    from sim.robot_start import robot_at_start, site_tree  # the robot alone, as the scene has it
    from sim.tree import TreeSpec, grow_tree

    scene = config.scene
    robot = robot_at_start(scene)
    radius = robot.reach if scene.dynamic_radius is None else scene.dynamic_radius
    trees: dict[tuple[int, ...], TreeSpec] = {}
    counts: dict[int, int] = {}
    for index in indices:
        spec = TrialSpec.draw(config, index)
        key = spec.tree_streams.spawn_key
        if key not in trees:
            trees[key] = grow_tree(scene.tree_config, spec.tree_streams.rng("tree"))
        tree = trees[key]
        try:
            T_world_tree = site_tree(tree, robot, spec.standoff, spec.tree_yaw)
        except ValueError:  # no placement: the trial's own build says so when it runs
            counts[index] = 0
            continue
        centers_world = tree.centers @ T_world_tree[:3, :3].T + T_world_tree[:3, 3]
        reachable = np.linalg.norm(centers_world - robot.p_world_base, axis=1) < radius
        T_world_camera = robot.T_world_camera
        p_cam = (centers_world - T_world_camera[:3, 3]) @ T_world_camera[:3, :3]
        depth = np.maximum(p_cam[:, 2], 1e-9)
        tan_x, tan_y = robot.view_tangents
        in_view = (p_cam[:, 2] > 0) & (np.abs(p_cam[:, 0]) < depth * tan_x) & (
            np.abs(p_cam[:, 1]) < depth * tan_y)
        counts[index] = int(np.count_nonzero(reachable & in_view))
    return counts
