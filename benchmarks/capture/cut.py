"""Capture and cut in the twin: approach, close and drop on ground-truth leaves of the tree.

Each scene (indoor tree, seeded) serves `attempts_per_scene` attempts in a row, as the paper's
trials sent the queued leaves one after another: the leaves the wrist camera sees (at least 60 %
visible, within the 0.75 m background cut, healthy) nearest first. Each is planned with the
approach planner on the robot's planning model with the tree's wood; a leaf without a plan is
not viable and is skipped. A viable leaf is one attempt: the hinged slots are re-assigned to the
leaves the tool can touch along the plan, the arm follows the plan (approach), the tool cuts
(close) and stays while the severed part falls (drop); the outcome is scored from the physics
(`sim.physics.score_attempt`), then the arm retraces its path (retreat). Retained leaves stay
in the tool, so the pneumatic tool's suction clogs as it would on the robot.

With faults (`sim.fault_config`, `--faults SPEC`) the scene's rig fails as the bench's does.
The run has no sequencer to recover: a fault the drivers raise (a link error or refusal, the
simulation diverging) ends its attempt, unscored but counted among the trials, and its scene
with the reason, the scene's finished attempts kept, and the next scene is grown; an arm fault
stops the arm part way and the tool cuts where it stopped. The camera's faults have no
opportunity: the run's view is the labeled ground truth.

    python -m benchmarks.capture.cut --ee pneumatic --trials 50 --seed 0 --json out/cc.json
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from tqdm import tqdm

from benchmarks.capture.journal import keep_scene, kept_scenes, scene_journal
from benchmarks.longrun.stop import caught, check
from benchmarks.longrun.units import UnitJournal
from benchmarks.retrieval.words import phrase, plural, words
from control.approach import PlanConfig
from control.interfaces import JointTrajectory, Rig
from control.streams import Streams
from perception.files import json_plain
from sim.config import PhysicsConfig, SceneConfig
from sim.fault_config import KINDS, FaultConfig
from sim.physics.outcome import CUT_OUTCOMES, NOT_CAPTURED_CAUSES, OUTCOMES, AttemptRecord
from sim.twin_config import TwinConfig

VISIBLE = 0.6  # [-] a leaf this visible in the wrist view is one the detector would report
# What a scene's drivers raise on an injected fault: a lost or refused link (OSError,
# TimeoutError, the client's LinkError and CommandRejected are RuntimeErrors), the simulation
# diverging (SimulationDiverged, a RuntimeError).
FAULT_ERRORS = (OSError, TimeoutError, RuntimeError)
BACKGROUND_CUT = 0.75  # [m] the paper's background cut
DISSERTATION = {  # Tables 3.3 (electrical, indoor), 3.5 (pneumatic, indoor), 3.7 (pneumatic, field)
    "electrical": {"viable": 39, "captured": 27, "cut": 21, "clean": 4, "near_miss": 7},
    "pneumatic": {"viable": 36, "captured": 27, "cut": 25, "clean": 23, "near_miss": 2},
    "pneumatic_field": {"viable": 21, "captured": 16, "cut": 10, "clean": 6, "near_miss": 4},
}


@dataclass(frozen=True)
class CaptureCutConfig:
    """What to run.

    Attributes:
        ee: 'electrical' or 'pneumatic'.
        trials: viable leaves to attempt, one a trial.
        seed: the run's seed; scene k takes the streams of trial k (`control.streams`).
        setting: 'indoor' (the paper's Tables 3.3 and 3.5) or 'field' (Table 3.7).
        attempts_per_scene: attempts in a row on one tree before the next scene.
        max_plans: leaves tried per attempt before the scene is given up.
        drop: how long the tool stays after the cut while the severed part falls [s].
        physics: the capture and cut physics. planner: the approach planner's settings.
        faults: the faults injected into each scene's rig (none by default).
    """

    ee: str = "electrical"
    trials: int = 50
    seed: int = 0
    setting: str = "indoor"
    attempts_per_scene: int = 5
    max_plans: int = 25
    drop: float = 0.3
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    planner: PlanConfig = field(default_factory=PlanConfig)
    faults: FaultConfig = field(default_factory=FaultConfig)

    def __post_init__(self) -> None:
        SceneConfig(setting=self.setting, ee=self.ee)  # validates both
        if self.trials < 1 or self.seed < 0 or self.attempts_per_scene < 1 or self.max_plans < 1:
            raise ValueError("trials, attempts_per_scene and max_plans must be >= 1, seed >= 0")
        if not self.drop >= 0:
            raise ValueError(f"drop must be >= 0 s, got {self.drop}")


@dataclass
class _Scene:
    """One scene's rig (its twin, drivers, planner) and its queue of candidate leaves."""

    rig: Rig
    queue: list[int]
    T_base_world: np.ndarray
    canopy: dict

    @property
    def scene(self) -> Any:
        """The rig's twin, whose ground truth the attempts are planned on and scored from."""
        return self.rig.truth


def _build(config: CaptureCutConfig, index: int) -> _Scene:
    """Scene `index`'s rig (its planner with the tree's wood) and the camera's candidates."""
    from sim.drivers import twin_rig

    # Slots for the targets and for the neighbours a cut takes with them.
    scene_config = SceneConfig(
        setting=config.setting, ee=config.ee, n_pool=4 * config.attempts_per_scene
    )
    twin = TwinConfig(scene=scene_config, physics=config.physics, planner=config.planner,
                      faults=config.faults)
    rig = twin_rig(twin, Streams(config.seed).trial(index), wood=True)
    T_base_world = np.linalg.inv(rig.truth.T_world_base())
    queue, canopy = _candidates(rig.truth, rig.camera)
    return _Scene(rig, queue, T_base_world, {"scene": index, **canopy})


def _cover(scene, segmentation: np.ndarray) -> dict:
    """Shares of the wrist view that are leaves, and ground or sky; leaves within reach."""
    seg = segmentation.ravel()
    leafy = scene.leaves.leaf_of_geom[np.clip(seg, 0, None)] >= 0
    ground = scene.model.geom("ground").id
    centres = scene.leaves.poses(scene.data)[0]
    reach = np.linalg.norm(centres - scene.T_world_base()[:3, 3], axis=1) < scene.reach
    return {"leaf_cover": round(float(np.mean(leafy & (seg >= 0))), 3),
            "ground_or_sky": round(float(np.mean((seg < 0) | (seg == ground))), 3),
            "leaves_in_reach": int(reach.sum())}


def _candidates(scene, camera) -> tuple[list[int], dict]:
    """Healthy leaves the wrist camera sees well within the background cut, nearest first."""
    labeled = camera.capture_labeled(with_rgb=False)
    frame = labeled.frame
    T_world_cam = scene.T_world_base() @ frame.T_base_camera
    visible = scene.leaves.visible_fraction(labeled.segmentation, frame.K, T_world_cam,
                                            scene.data)
    truths = scene.leaves.ground_truth(scene.data)
    distance = np.array([np.linalg.norm(t.center - T_world_cam[:3, 3]) for t in truths])
    keep = [t.index for t in truths if visible[t.index] >= VISIBLE and t.color_class == "healthy"
            and distance[t.index] <= BACKGROUND_CUT]
    canopy = {**_cover(scene, labeled.segmentation), "candidates": len(keep)}
    return sorted(keep, key=lambda i: distance[i]), canopy


def _plan_next(s: _Scene, max_plans: int):
    """Plans the queue's leaves in order; returns (leaf, plan, plan wall time, tried) or None."""
    from benchmarks.approach.demo import leaf_in_base

    q = s.rig.arm.joint_positions()
    tried = 0
    while s.queue and tried < max_plans:
        leaf = s.queue.pop(0)
        truth = s.scene.leaves.ground_truth(s.scene.data)[leaf]
        if not truth.attached:
            continue
        tried += 1
        start = time.perf_counter()
        plan = s.rig.planner.plan(q, leaf_in_base(truth, s.T_base_world))
        if plan.success:
            return leaf, plan, time.perf_counter() - start, tried
    return None


def _retrace(trajectory: JointTrajectory) -> JointTrajectory:
    """The same path backwards (the arm returns to where it started)."""
    t = trajectory.times
    return JointTrajectory(t[-1] - t[::-1], trajectory.positions[::-1].copy(),
                           -trajectory.velocities[::-1])


def _attempt(s: _Scene, leaf: int, plan, drop: float) -> tuple[AttemptRecord, dict]:
    """Hinge, approach, close, drop, score, retreat; returns the record and the timings."""
    from sim.physics.attempt import score_attempt
    from sim.testbed import cut_when_ready

    scene, arm, ee = s.scene, s.rig.arm, s.rig.end_effector
    physics, world = scene.physics, scene.world
    flow, retained = physics.plant.suction_flow(), len(physics.plant.retained_leaves())
    t0, wall = world.time, time.perf_counter()
    physics.attempt.begin(leaf)
    ee.arm()
    arm.follow(plan.trajectory)  # hinges the leaves the tool can touch on the way first
    coverage = dict(physics.last_motion)
    cut_when_ready(ee, world)
    world.sleep(drop)
    record = score_attempt(physics, leaf)
    arm.follow(_retrace(plan.trajectory))
    return record, {"simulated_s": world.time - t0, "wall_s": time.perf_counter() - wall,
                    **coverage,
                    "suction_flow_lpm": round(flow * 60000.0, 1), "retained_before": retained}


def run(config: CaptureCutConfig, progress: bool = True,
        journal: UnitJournal | None = None) -> dict:
    """Runs `config.trials` attempts; returns the outcome counts, causes, stems and timings.

    Args:
        config: the run.
        progress: show a progress bar on stderr.
        journal: the scenes finished so far (not run again) and where each new one goes
            (`benchmarks.capture.journal`); None: in memory.

    Raises:
        benchmarks.longrun.stop.Interrupted: SIGINT or SIGTERM (with the handlers of
            `benchmarks.longrun.stop.stop_signals`); the finished scenes are in the journal.
    """
    journal = journal if journal is not None else scene_journal(config)
    rows: list[tuple[Any, dict]] = []
    plans: dict[str, Any] = {"planned": 0, "not_viable": 0, "plan_wall_s": [], "canopy": []}
    for scene_rows, scene_plans in kept_scenes(journal):
        _add_scene(rows, plans, scene_rows, scene_plans)
    bar = tqdm(total=config.trials, initial=min(_attempted(rows, plans), config.trials),
               desc=f"capture-cut {config.ee}", file=sys.stderr,
               disable=None if progress else True, leave=False)
    index = len(journal.kept)
    while _attempted(rows, plans) < config.trials:
        try:
            scene_rows, scene_plans = _scene(config, index,
                                             config.trials - _attempted(rows, plans), bar)
            check()  # a scene that met the signal's exception (as its own error) is not kept
        except BaseException:
            stop = caught()
            if stop is not None:
                journal.interrupted(index, stop.name)
                raise stop from None
            raise
        _add_scene(rows, plans, *keep_scene(journal, index, scene_rows, scene_plans))
        index += 1
    bar.close()
    return report(config, rows, plans)


def _attempted(rows: list, plans: dict[str, Any]) -> int:
    """The trials run: the scored attempts and those a fault cut short (one per ended scene)."""
    return len(rows) + sum(s["ended"] is not None for s in plans.get("faults", ()))


def _scene(config: CaptureCutConfig, index: int, left: int, bar: tqdm) -> tuple[list, dict]:
    """Scene `index`'s attempts (at most `left`) and its plan figures."""
    from sim.drivers.faults import fault_record

    s = _build(config, index)
    rows: list[tuple[AttemptRecord, dict]] = []
    plans: dict[str, Any] = {"planned": 0, "not_viable": 0, "plan_wall_s": [],
                             "canopy": s.canopy}
    for _ in range(config.attempts_per_scene):
        found = _plan_next(s, config.max_plans)
        if found is None or len(rows) >= left:
            break
        leaf, plan, plan_s, tried = found
        plans["planned"] += tried
        plans["not_viable"] += tried - 1
        plans["plan_wall_s"].append(plan_s)
        try:
            record, timing = _attempt(s, leaf, plan, config.drop)
        except FAULT_ERRORS as error:
            if not config.faults.active:
                raise
            plans["ended"] = f"{type(error).__name__}: {error}"
            break
        rows.append((record, {**timing, "scene": index, "plan_wall_s": plan_s}))
        bar.update(1)
    faults = fault_record(s.rig)
    if faults is not None:
        plans["faults"] = {"scene": index, "ended": plans.pop("ended", None), **faults}
    return rows, plans


def _add_scene(rows: list, plans: dict[str, Any], scene_rows: list,
               scene_plans: dict[str, Any]) -> None:
    rows.extend(scene_rows)
    plans["planned"] += scene_plans["planned"]
    plans["not_viable"] += scene_plans["not_viable"]
    plans["plan_wall_s"].extend(scene_plans["plan_wall_s"])
    plans["canopy"].append(scene_plans["canopy"])
    if "faults" in scene_plans:
        plans.setdefault("faults", []).append(scene_plans["faults"])


def _stems(records: list[AttemptRecord]) -> dict:
    """Stem lengths of the cut targets [mm], the cut row's leaves; negative: into the blade."""
    stems = np.array([r.stem_length for r in records if r.outcome in CUT_OUTCOMES]) * 1e3
    if len(stems) == 0:
        return {"n": 0}
    edges = np.array([-150, -40, -20, -10, 0, 5, 10, 15, 20, 40])
    counts, _ = np.histogram(np.clip(stems, -149.9, 39.9), bins=edges)
    return {"n": int(len(stems)), "mean_mm": round(float(stems.mean()), 2),
            "median_mm": round(float(np.median(stems)), 2),
            "std_mm": round(float(stems.std()), 2), "min_mm": round(float(stems.min()), 2),
            "max_mm": round(float(stems.max()), 2),
            "histogram_mm": {f"{lo}..{hi}": int(c) for lo, hi, c in zip(edges[:-1], edges[1:],
                                                                         counts, strict=True)}}


def rates(outcomes: dict[str, int], trials: int) -> dict:
    """The paper's rates: capture / viable, cut / captured, clean and near miss / cut."""
    captured = trials - outcomes.get("not_captured", 0)
    cut = sum(outcomes.get(k, 0) for k in CUT_OUTCOMES)
    return {"viable": trials, "captured": captured, "cut": cut,
            "clean": outcomes.get("clean", 0), "near_miss": outcomes.get("near_miss", 0),
            "capture_rate": round(captured / trials, 3) if trials else None,
            "cut_rate": round(cut / captured, 3) if captured else None,
            "clean_rate": round(outcomes.get("clean", 0) / cut, 3) if cut else None,
            "near_miss_rate": round(outcomes.get("near_miss", 0) / cut, 3) if cut else None}


def report(config: CaptureCutConfig, rows, plans) -> dict:
    """The JSON-safe report of a run."""
    records = [r for r, _ in rows]
    if not records:
        raise ValueError(f"a fault ended each of the {_attempted(rows, plans)} "
                         "trials before it was scored; nothing to report (lower the rates)")
    outcomes = {k: sum(r.outcome == k for r in records) for k in OUTCOMES}
    causes: dict[str, int] = {}
    for r in records:
        if r.outcome in ("not_captured", "missed"):
            key = r.cause if r.outcome == "not_captured" else "missed: " + r.cause.split(" (")[0]
            causes[key] = causes.get(key, 0) + 1
    sim_s = np.array([t["simulated_s"] for _, t in rows])
    wall_s = np.array([t["wall_s"] for _, t in rows])
    paper_key = config.ee if config.setting == "indoor" else f"{config.ee}_field"
    return {
        "config": json_plain(config), "trials": len(records),
        "outcomes": outcomes, "causes": causes, "not_captured_causes": list(NOT_CAPTURED_CAUSES),
        "collateral": sum(len(r.collateral) for r in records),
        "stem_length": _stems(records), "rates": rates(outcomes, len(records)),
        "dissertation": _paper_rates(DISSERTATION.get(paper_key)),
        "planning": {"planned": plans["planned"], "not_viable": plans["not_viable"],
                     "median_wall_s": round(float(np.median(plans["plan_wall_s"])), 4)},
        "canopy": _canopy(plans["canopy"]),
        "suction": _suction(rows) if config.ee == "pneumatic" else None,
        "time_per_attempt": {"simulated_s": round(float(sim_s.mean()), 3),
                             "wall_s": round(float(wall_s.mean()), 3)},
        "real_time_factor": round(float(sim_s.sum() / wall_s.sum()), 2),
        "coverage": {"touchable_mean": round(float(np.mean([t["touchable"] for _, t in rows])),
                                             1),
                     "neighbours_mean": round(float(np.mean([t.get("neighbours", 0)
                                                             for _, t in rows])), 1),
                     "hinged_mean": round(float(np.mean([t["hinged"] for _, t in rows])), 1),
                     "attempts_with_unhinged_touchable":
                         int(sum(t["touchable"] > t["hinged"] for _, t in rows))},
        "attempts": [{**r.as_dict(), **t} for r, t in rows],
        **({"faults": _faults(plans["faults"])} if "faults" in plans else {}),
    }


def _faults(scenes: list[dict]) -> dict:
    """The faults injected by kind, and the scenes a fault ended (with the reason)."""
    return {"opportunities": {k: sum(s["opportunities"][k] for s in scenes) for k in KINDS},
            "injected": {k: sum(s["injected"][k] for s in scenes) for k in KINDS},
            "scenes_ended": [{"scene": s["scene"], "reason": s["ended"]} for s in scenes
                             if s["ended"] is not None],
            "strokes_while_link_down": sum(s["strokes_while_link_down"] for s in scenes),
            "per_scene": scenes}


def _suction(rows) -> dict:
    """Flow at the start of an attempt by the number of leaves already retained [L/min]."""
    by: dict[int, list[float]] = {}
    for _, t in rows:
        by.setdefault(t["retained_before"], []).append(t["suction_flow_lpm"])
    flows = {str(k): round(float(np.mean(v)), 1) for k, v in sorted(by.items())}
    counts = {str(k): len(v) for k, v in sorted(by.items())}
    return {"flow_lpm_by_retained_leaves": flows, "attempts_by_retained_leaves": counts}


def _canopy(scenes: list[dict]) -> dict:
    """Means over the scenes of the wrist view's leaf cover and the leaves within reach."""
    out = {k: round(float(np.mean([s[k] for s in scenes])), 3)
           for k in ("leaf_cover", "ground_or_sky", "leaves_in_reach", "candidates")}
    return {**out, "scenes": scenes}


def _paper_rates(table: dict | None) -> dict | None:
    if table is None:
        return None
    outcomes = {"not_captured": table["viable"] - table["captured"], "clean": table["clean"],
                "near_miss": table["near_miss"], "mid_blade": table["cut"] - table["clean"]
                - table["near_miss"]}
    return rates(outcomes, table["viable"])


def format_report(report: dict) -> str:
    """The outcome table and the rates beside the dissertation's, in words (a leaf a trial)."""
    t, rate, paper = report["trials"], report["rates"], report["dissertation"]
    lines = [f"capture-cut {report['config']['ee']} ({report['config']['setting']}), "
             f"{plural(t, 'trial')}, one viable leaf each"]
    lines += [f"  {words(k):14s}{v:4d}" for k, v in report["outcomes"].items()]
    lines.append(f"  {'collateral':14s}{report.get('collateral', 0):4d}  (other leaves "
                 "severed beside the targets)")
    lines += [f"  cause: {phrase(k) if k.startswith('missed') else 'not captured, ' + phrase(k)}"
              f": {v}" for k, v in report["causes"].items()]
    lines.append(f"{'':16s}{'twin':>10s}{'dissertation':>14s}")
    for key in ("capture_rate", "cut_rate", "clean_rate", "near_miss_rate"):
        theirs = "" if paper is None or paper[key] is None else f"{100 * paper[key]:.1f} %"
        mine = "" if rate[key] is None else f"{100 * rate[key]:.1f} %"
        lines.append(f"  {words(key):14s}{mine:>10s}{theirs:>14s}")
    stems, time_ = report["stem_length"], report["time_per_attempt"]
    if stems["n"]:
        lines.append(f"  stem of the {plural(stems['n'], 'cut leaf', 'cut leaves')} [mm]: "
                     f"median {stems['median_mm']}, mean {stems['mean_mm']}, range "
                     f"{stems['min_mm']}..{stems['max_mm']} (negative: into the blade)")
    canopy = report["canopy"]
    lines.append(f"  wrist view: {100 * canopy['leaf_cover']:.0f} % leaves, "
                 f"{100 * canopy['ground_or_sky']:.0f} % ground or sky; "
                 f"{canopy['leaves_in_reach']:.0f} leaves within reach")
    lines.append(f"  per trial: {time_['simulated_s']} s simulated, {time_['wall_s']} s wall, "
                 f"{report['real_time_factor']}x real time (goal >= 15x)")
    if "faults" in report:
        injected = {k: v for k, v in report["faults"]["injected"].items() if v}
        ended = report["faults"]["scenes_ended"]
        lines.append(f"  faults injected: {injected or 'none'}; "
                     f"{plural(len(ended), 'scene')} ended by one (its attempt unscored)")
        lines += [f"    scene {e['scene']}: {e['reason']}" for e in ended]
    return "\n".join(lines)


if __name__ == "__main__":  # `python -m benchmarks.capture.cut` is `leaftwin capture-cut`
    from leaftwin.cli import main

    raise SystemExit(main(["capture-cut", *sys.argv[1:]]))
