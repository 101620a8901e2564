"""What the robot does at a sentinel tree: the bench's retrieval, the sequencer of Fig. 3.16.

`retrieve` runs `control.sequencer.Sequencer` on any driver set (the twin's or the robot's)
and returns a record in the retrieval benchmark's trial layout, so the mission's stages,
rates and timings are the bench's own accounting (`benchmarks.retrieval.accounting`). In the
twin, `TwinSampler` runs it on each sentinel's tree grown in full with the bench's
ground-truth scorer, and adds what only the twin knows (leaves in reach, view fill).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

from benchmarks.retrieval.scoring import PENDING_STAGES, GroundTruthScorer
from control.approach import ApproachPlanner
from control.interfaces import Arm, Camera, Clock, EndEffector
from control.navigation.route import Stop
from control.sequencer import Observer, Operator, RunResult, Sequencer, SequencerConfig
from control.streams import Streams
from sim.drivers import sim_camera, twin_rig
from sim.drivers.faults import fault_record
from sim.orchard.sampling import SamplingSite, view_fill
from sim.twin_config import TwinConfig


class _NavigateOn(Observer):
    """Stops the retrieval at its next transition once the field operator asks to drive on."""

    def __init__(self, operator: Operator, navigate_asked: Callable[[], bool]) -> None:
        self.operator, self.navigate_asked, self.sent = operator, navigate_asked, False

    def on_transition(self, transition) -> None:
        """Checks the field operator at every state change."""
        if not self.sent and self.navigate_asked():
            self.sent = True
            self.operator.stop("field operator: navigate on")


def retrieve(camera: Camera, arm: Arm, end_effector: EndEffector, clock: Clock, detect: Callable,
             planner: ApproachPlanner, config: SequencerConfig,
             navigate_asked: Callable[[], bool], observers: Iterable[Observer] = ()) -> RunResult:
    """Runs one retrieval with the sequencer on a driver set; returns its result."""
    operator = Operator()
    watchers = [_NavigateOn(operator, navigate_asked), *observers]
    return Sequencer(camera, arm, end_effector, clock, detect, planner, config, operator,
                     watchers).run()


def trial_record(index: int, result: RunResult, attempts: list[dict[str, Any]],
                 severed: int, sim_time_s: float, wall_s: float) -> dict[str, Any]:
    """A stop's retrieval in the retrieval benchmark's trial-record layout."""
    return {"trial": index, "state": result.state.value, "reason": result.reason,
            "sim_time_s": sim_time_s, "wall_time_s": wall_s,
            "captures": [c.to_dict() for c in result.captures], "attempts": attempts,
            "severed": severed}


def unscored_attempts(result: RunResult) -> list[dict[str, Any]]:
    """Attempt rows without ground truth (the real robot): capture and cut stages pending."""
    return [{**a.to_dict(), "truth": {"leaf": -1}, **dict.fromkeys(PENDING_STAGES)}
            for a in sorted(result.attempts, key=lambda a: (a.capture, a.order))]


class TwinSampler:
    """Retrieves at the sentinel trees' full twins; `sample(stop, navigate_asked)` is the mission's.

    Each visit hands the tree's scene to a rig of its own (`sim.drivers.twin_rig`): the
    drivers on that scene, the detector and the planner.

    Args:
        sites: the grown sentinel trees by tree index.
        twin: the twin's components (detector, planner, driver settings).
        streams: the sampling's streams; the visit to tree t takes trial t's.
        sequencer: the retrieval's settings (captures, queue length, start pose).
    """

    def __init__(self, sites: dict[int, SamplingSite], twin: TwinConfig, streams: Streams,
                 sequencer: SequencerConfig) -> None:
        self.sites, self.twin, self.streams, self.sequencer = sites, twin, streams, sequencer
        self.sim_seconds = self.wall_seconds = self.cpu_seconds = 0.0
        self.trials: list[dict[str, Any]] = []

    def __call__(self, stop: Stop, navigate_asked: Callable[[], bool]) -> dict[str, Any]:
        """Runs the retrieval at the stop's tree; returns what the mission logs of it."""
        site, wall, cpu = self.sites[stop.tree], time.perf_counter(), time.process_time()
        site.scene.reset()
        rig = twin_rig(self.twin, self.streams.trial(stop.tree), scene=site.scene)
        scorer = GroundTruthScorer(site.scene)
        labeled, result = self._retrieve(rig, scorer, navigate_asked)
        diverged = site.scene.world.diverged
        sim_time = diverged.time if diverged is not None else site.scene.world.time
        record = trial_record(len(self.trials), result, scorer.attempts(result.attempts),
                              scorer.severed(), sim_time, time.perf_counter() - wall)
        faults = fault_record(rig)
        if faults is not None:
            record["faults"] = faults
        self.trials.append(record)
        self.sim_seconds += sim_time
        self.wall_seconds += time.perf_counter() - wall
        self.cpu_seconds += time.process_time() - cpu
        fill = view_fill(labeled.segmentation, site.scene.leaves.leaf_of_geom)
        return {"leaves_in_reach": site.leaves_in_reach(), "view_fill": round(fill, 4),
                "state": result.state.value, "reason": result.reason,
                "leaves_queued": len(result.attempts), "sim_seconds": sim_time}

    def _retrieve(self, rig, scorer: GroundTruthScorer, navigate_asked: Callable[[], bool]):
        """The labeled first view and the sequencer's result on `rig`.

        The run ends in FAULT on a diverged simulation or an injected fault as on any device
        error; the rig's stops on the way out then meet the stopped world (SimulationDiverged)
        or a link down (OSError), and the run's result stands.
        """
        from sim.world import SimulationDiverged

        result = None
        try:
            with rig:
                labeled = sim_camera(rig).capture_labeled()
                result = retrieve(rig.camera, rig.arm, rig.end_effector, rig.clock, rig.detect,
                                  rig.planner, self.sequencer, navigate_asked, [scorer])
        except (SimulationDiverged, OSError):
            if result is None:
                raise
        return labeled, result
