"""Where a retrieval trial's CPU time goes, and the bare physics rate of the same scene.

`leaftwin profile --config PRESET --trials 1` runs the trials of `leaftwin bench` in this
process with a timer around each component: MuJoCo's physics step, every step hook of the
world (the firmware model's loop, the cut detector, the contact ledger, the air, ...) by name,
rendering, the depth noise, deprojection, leaf detection, the wood from the cloud, planning,
the arm's contact monitor, the search for the leaves a motion can touch, the ground-truth
scoring, building the scene and the planner (a Rerun recording is not profiled). No timed
component runs inside another, so the shares add up. Each is CPU time of
this process (`time.process_time`); what no timer covers is "the rest" (the sequencer, the
drivers, Python around the parts).
The rate the whole trial is held against (issue #22: "the bare mj_step rate of the same
compiled scene") is the scene as built, stepped bare: the trial's model and state are copied
when its rig is ready (the arm at home, the initial leaves hinged, nothing severed or retained)
and, after the trial, that copy runs `mj_step` alone, the arm holding its pose. The in-trial
mj_step rate (its CPU over its calls, with the hinged and retained leaves of the trial) is
reported beside it.

The timers cost about a microsecond a call, counted in the components they wrap.
"""

from __future__ import annotations

import copy
import functools
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from typing import Any

import mujoco
import numpy as np

from benchmarks.retrieval.config import RetrievalConfig
from control.sequencer import Observer

BARE_STEPS = 2000  # physics steps of the bare-rate measurement


class Timers:
    """CPU seconds and calls per component name."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)

    def wrap(self, name: str, fn: Callable) -> Callable:
        """`fn` timed under `name`."""
        clock, seconds, calls = time.process_time, self.seconds, self.calls

        @functools.wraps(fn)
        def timed(*args: Any, **kwargs: Any) -> Any:
            start = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                seconds[name] += clock() - start
                calls[name] += 1

        return timed


# (component, module or class, attribute): the callables timed in every profiled trial.
TARGETS = (
    ("physics step (mj_step)", "mujoco", "mj_step"),
    ("rendering", "sim.sensors.rgbd:DepthRenderer", "render"),
    ("depth noise", "sim.drivers.camera", "apply_depth_noise"),
    ("deprojection", "control.sequencer.machine", "depth_to_cloud"),
    ("detection", "perception.leaf", "detect_leaves"),
    ("planning", "control.approach.planner:ApproachPlanner", "plan"),
    ("wood from the cloud", "control.sequencer.perceiving", "wood_obstacles"),
    ("contact monitor", "sim.drivers.contact:ContactMonitor", "read"),
    ("contact monitor", "sim.drivers.contact:ContactMonitor", "fault"),
    ("leaves along a motion", "sim.physics.install", "leaves_along"),
    ("scene build", "sim.drivers.rig", "build_scene"),
    ("planner build", "sim.drivers.rig", "build_planner"),
    ("scoring", "benchmarks.retrieval.scoring:GroundTruthScorer", "on_capture"),
    ("scoring", "benchmarks.retrieval.scoring:GroundTruthScorer", "on_plan"),
    ("scoring", "benchmarks.retrieval.scoring:GroundTruthScorer", "on_attempt"),
    ("scoring", "benchmarks.retrieval.scoring:GroundTruthScorer", "attempts"),
)


def _owner(path: str) -> Any:
    import importlib

    module, _, cls = path.partition(":")
    owner = importlib.import_module(module)
    return getattr(owner, cls) if cls else owner


@contextmanager
def timed_components(timers: Timers) -> Iterator[None]:
    """Patches every target with its timer for the block; puts the originals back after."""
    with ExitStack() as stack:
        for name, path, attribute in TARGETS:
            try:
                owner = _owner(path)
            except (ImportError, AttributeError):
                continue  # an optional part (the viewer without its extra) is not there
            original = getattr(owner, attribute, None)
            if original is None:
                continue
            setattr(owner, attribute, timers.wrap(name, original))
            stack.callback(setattr, owner, attribute, original)
        yield


@contextmanager
def tallied_motions(tally: list[dict[str, int]]) -> Iterator[None]:
    """Appends each arm motion's `CapturePhysics.last_motion` to `tally` for the block.

    Each entry counts the leaves touchable along the motion and those hinged for it; the rig
    binds the method when it is built, inside the block.
    """
    from sim.physics.install import CapturePhysics

    original = CapturePhysics.hinge_along

    @functools.wraps(original)
    def tallied(self: Any, *args: Any, **kwargs: Any) -> Any:
        try:
            return original(self, *args, **kwargs)
        finally:
            tally.append(dict(self.last_motion))

    CapturePhysics.hinge_along = tallied  # type: ignore[method-assign]
    try:
        yield
    finally:
        CapturePhysics.hinge_along = original  # type: ignore[method-assign]


class HookTimer(Observer):
    """A trial observer that times the world's step hooks by name and copies the built scene.

    Attributes:
        built: (model, data) copies of the trial's scene as its rig built it.
        copy_s: CPU time the copy took [s] (not the trial's: it is taken off its time).
    """

    def __init__(self, timers: Timers) -> None:
        self.timers, self.copy_s = timers, 0.0
        self.built: tuple[mujoco.MjModel, mujoco.MjData] | None = None

    def start_trial(self, index: int, scene: Any, planner: Any) -> None:
        """Copies the built scene and wraps every hook of the trial's world."""
        start = time.process_time()
        self.built = built_copy(scene.model, scene.data)
        self.copy_s = time.process_time() - start
        scene.world.wrap_hooks(lambda h: self.timers.wrap(f"hook: {_hook_name(h)}", h))


def built_copy(model: mujoco.MjModel,
               data: mujoco.MjData) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A model and state of their own, equal to `model` and `data` now.

    The copy is deep: the trial changes the model as it hinges leaves.
    """
    model_copy = copy.deepcopy(model)
    data_copy = mujoco.MjData(model_copy)
    mujoco.mj_copyData(data_copy, model_copy, data)
    return model_copy, data_copy


def _hook_name(hook: Callable) -> str:
    owner = getattr(hook, "__self__", None)
    name = getattr(hook, "__qualname__", repr(hook))
    if owner is not None and "." not in name:
        return f"{type(owner).__name__}.{name}"
    return name.replace(".<locals>.", ".")


def bare_rate(model: mujoco.MjModel, data: mujoco.MjData,
              steps: int = BARE_STEPS) -> dict[str, float]:
    """`mj_step` alone on `model` from state `data` (stepped in place) [x real time]."""
    step = mujoco.mj_step
    start = time.process_time()
    for _ in range(steps):
        step(model, data)
    cpu = time.process_time() - start
    return {"steps": steps, "cpu_s": cpu, "steps_per_cpu_s": steps / cpu,
            "us_per_step": 1e6 * cpu / steps,
            "real_time_factor": steps * model.opt.timestep / cpu}


def run(config: RetrievalConfig) -> dict[str, Any]:
    """Profiles `config.bench.trials` trials in this process; returns the shares and rates."""
    from benchmarks.retrieval.trial import run_trial

    timers, rows = Timers(), []
    motions: list[dict[str, int]] = []
    for index in range(config.bench.trials):
        hooks = HookTimer(timers)
        start = time.process_time()
        with timed_components(timers), tallied_motions(motions):
            record = run_trial(config, index, observers=[hooks])
        cpu = time.process_time() - start - hooks.copy_s
        assert hooks.built is not None  # the rig was built: start_trial ran
        rows.append({"trial": index, "cpu_s": cpu, "sim_time_s": record["sim_time_s"],
                     "state": record["state"], "timestep_s": hooks.built[0].opt.timestep,
                     "bare": bare_rate(*hooks.built),
                     "real_time_factor": record["sim_time_s"] / cpu})
    return summarize(timers, rows, motions)


def summarize(timers: Timers, rows: list[dict[str, Any]],
              motions: list[dict[str, int]] | None = None) -> dict[str, Any]:
    """The components by CPU time and share, the rates, and the leaves hinged per motion."""
    motions = motions or []
    cpu = sum(r["cpu_s"] for r in rows)
    sim = sum(r["sim_time_s"] for r in rows)
    components = {name: {"cpu_s": s, "share": s / cpu if cpu else None,
                         "calls": timers.calls[name]}
                  for name, s in sorted(timers.seconds.items(), key=lambda kv: -kv[1])}
    rest = cpu - sum(timers.seconds.values())
    components["the rest (sequencer, drivers, Python)"] = {
        "cpu_s": rest, "share": rest / cpu if cpu else None, "calls": None}
    bare = float(np.mean([r["bare"]["real_time_factor"] for r in rows]))
    whole = sim / cpu if cpu else float("nan")
    return {"trials": rows, "cpu_s": cpu, "sim_time_s": sim, "components": components,
            "whole_trial_real_time_factor": whole, "bare_mj_step_real_time_factor": bare,
            "in_trial_mj_step": _in_trial_step(timers, rows),
            "motions": {"count": len(motions),
                        "touchable_mean": _mean([m["touchable"] for m in motions]),
                        "neighbours_mean": _mean([m.get("neighbours", 0) for m in motions]),
                        "hinged_mean": _mean([m["hinged"] for m in motions])},
            "whole_over_bare": whole / bare if bare else None,
            "goals": {"whole_trial_real_time_factor_min": 20.0, "whole_over_bare_min": 0.6}}


def _mean(values: list[int]) -> float | None:
    return float(np.mean(values)) if len(values) else None


def _in_trial_step(timers: Timers, rows: list[dict[str, Any]]) -> dict[str, float] | None:
    """mj_step's own rate inside the trials: its CPU over its calls (None if never called)."""
    name = TARGETS[0][0]
    calls, cpu = timers.calls.get(name, 0), timers.seconds.get(name, 0.0)
    if not calls or cpu <= 0:
        return None
    timestep = float(np.mean([r["timestep_s"] for r in rows]))
    return {"calls": calls, "cpu_s": cpu, "us_per_step": 1e6 * cpu / calls,
            "real_time_factor": calls * timestep / cpu}


def format_report(report: dict[str, Any]) -> str:
    """The component table and the rates."""
    lines = [f"{'component':44s}{'CPU [s]':>10s}{'share':>8s}{'calls':>10s}"]
    for name, row in report["components"].items():
        calls = "" if row["calls"] is None else f"{row['calls']:,}"
        share = "" if row["share"] is None else f"{100 * row['share']:.1f} %"
        lines.append(f"{name:44s}{row['cpu_s']:10.2f}{share:>8s}{calls:>10s}")
    n = len(report["trials"])
    lines.append(f"{n} trial{'s' if n != 1 else ''}: {report['sim_time_s']:.1f} s simulated in "
                 f"{report['cpu_s']:.1f} s of CPU: {report['whole_trial_real_time_factor']:.2f}x "
                 f"real time per CPU second (goal 20x)")
    bare_us = np.mean([r["bare"]["us_per_step"] for r in report["trials"]])
    lines.append(f"bare mj_step of the same scene as built (arm at home, nothing retained): "
                 f"{report['bare_mj_step_real_time_factor']:.1f}x real time "
                 f"({bare_us:.0f} us/step)")
    inside = report["in_trial_mj_step"]
    if inside is not None:
        lines.append(f"mj_step inside the trial: {inside['real_time_factor']:.1f}x real time "
                     f"({inside['us_per_step']:.0f} us/step over {inside['calls']:,} steps)")
    motions = report["motions"]
    if motions["count"]:
        lines.append(f"{motions['count']} arm motions: {motions['touchable_mean']:.1f} leaves "
                     f"touchable, {motions['neighbours_mean']:.1f} neighbours they can push, "
                     f"{motions['hinged_mean']:.1f} hinged per motion (mean)")
    lines.append(f"the whole trial runs at {100 * report['whole_over_bare']:.0f} % of the bare "
                 "rate of the scene as built (goal 60 % of that bare rate)")
    return "\n".join(lines)
