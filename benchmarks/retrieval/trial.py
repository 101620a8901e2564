"""One trial of the dissertation's protocol in the twin, from its seed to a JSON-safe record.

A trial draws the wrist camera's distance to the canopy from the band and the tree's yaw about
its trunk (the robot's pose around the tree), builds the twin, and runs the sequencer for one
capture: every detected leaf is queued and attempted until the queue is empty. The
benchmark's scorer, which owns the twin, reads the ground truth beside the run.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable, Iterable
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.retrieval.config import RetrievalConfig
from benchmarks.retrieval.scoring import GroundTruthScorer, Picture
from control.approach import ApproachPlanner, PlanConfig
from control.sequencer import Observer, Operator, Sequencer

Progress = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class TrialSpec:
    """Everything a trial draws from its seed.

    Attributes:
        index: the trial's number. scene_seed: seeds the tree's growth.
        standoff: wrist camera to the nearest leaf in view [m]. tree_yaw: [rad].
        noise_seed: seeds the camera's depth noise.
    """

    index: int
    scene_seed: int
    standoff: float
    tree_yaw: float
    noise_seed: int

    @classmethod
    def draw(cls, config: RetrievalConfig, index: int) -> TrialSpec:
        """The trial's draws, from (seed, index) alone: the same in any process."""
        bench = config.bench
        rng = np.random.default_rng([bench.seed, index])
        standoff = float(rng.uniform(*bench.distance))
        yaw = float(rng.uniform(-np.pi, np.pi))
        redrawn = int(rng.integers(2**31))
        scene_seed = bench.seed if bench.tree == "repose" else redrawn
        return cls(index, scene_seed, standoff, yaw, int(rng.integers(2**31)))


@functools.cache
def _planner(ee: str, joint5_real_limit: bool, config: PlanConfig) -> ApproachPlanner:
    """One planner per process and robot: building it (and its workspace) costs seconds."""
    from control.robot.planning import build_planning_model

    model, spec = build_planning_model(ee, joint5_real_limit=joint5_real_limit)
    return ApproachPlanner(model, spec, config)


def run_trial(config: RetrievalConfig, index: int, progress: Progress | None = None,
              observers: Iterable[Observer] = ()) -> dict[str, Any]:
    """Runs trial `index`; returns its record (plus a `picture` for trial 0 when asked)."""
    from perception.leaf import detect_leaves
    from sim.drivers.twin import arm_drivers
    from sim.scene import build_scene
    from sim.world import SimulationDiverged

    spec = TrialSpec.draw(config, index)
    wall, cpu = time.perf_counter(), time.process_time()
    scene_config = dataclasses.replace(config.scene, standoff=spec.standoff,
                                       tree_yaw=spec.tree_yaw)
    scene = build_scene(scene_config, spec.scene_seed, config.physics)
    drivers = arm_drivers(scene, config.drivers, spec.noise_seed)
    planner = _planner(config.scene.ee, config.scene.joint5_real_limit, config.planner)
    build_s = time.perf_counter() - wall
    picture = Picture(planner) if config.picture and index == 0 else None
    scorer = GroundTruthScorer(scene)
    watchers = [scorer, *([picture] if picture else []), *observers]
    if progress is not None:
        watchers.append(_ProgressObserver(index, progress))
    for observer in observers:  # a viewer binds to the trial's twin to log its clock
        start = getattr(observer, "start_trial", None)
        if callable(start):
            start(index, scene, planner)
    result, start = None, scene.world.now()
    try:
        with ExitStack() as stack:
            camera = stack.enter_context(drivers[0])
            arm = stack.enter_context(drivers[1])
            end_effector = stack.enter_context(drivers[2])
            sequencer = Sequencer(camera, arm, end_effector, scene.world,
                                  functools.partial(detect_leaves, config=config.detector),
                                  planner, _sequencer_config(config), Operator(), watchers)
            result = sequencer.run()
    except SimulationDiverged:
        # The sequencer ended the run in FAULT with the divergence as its reason; the
        # drivers' stops on the way out met the same stopped world.
        if result is None:
            raise
    diverged = scene.world.diverged
    sim_time = (diverged.time if diverged is not None else scene.world.now()) - start
    record = {"trial": index, "spec": dataclasses.asdict(spec), "state": result.state.value,
              "reason": result.reason, "sim_time_s": sim_time, "build_s": build_s,
              "wall_time_s": time.perf_counter() - wall,
              "cpu_time_s": time.process_time() - cpu, "transitions": len(result.transitions),
              "captures": [c.to_dict() for c in result.captures],
              "attempts": scorer.attempts(result.attempts), "severed": scorer.severed()}
    if picture is not None:
        record["picture"] = picture.payload()
    return record


def _sequencer_config(config: RetrievalConfig):
    start_pose = config.bench.sequencer.start_pose or config.scene.start_pose
    return dataclasses.replace(config.bench.sequencer, start_pose=start_pose)


class _ProgressObserver(Observer):
    """Reports the trial's state and its leaves to a progress sink."""

    def __init__(self, trial: int, sink: Progress) -> None:
        self.trial, self.sink, self.queued, self.done = trial, sink, 0, 0

    def on_capture(self, capture, queue) -> None:
        self.queued += len(queue)

    def on_attempt(self, attempt) -> None:
        self.done += 1

    def on_transition(self, transition) -> None:
        self.sink({"trial": self.trial, "stage": transition.target.value,
                   "leaves": f"{self.done}/{self.queued}"})
