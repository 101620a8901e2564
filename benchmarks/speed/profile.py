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
After each trial the same compiled scene is stepped bare (`mj_step` alone, from its reset
state, the arm holding its pose) to give the rate the whole trial is held against.

The timers cost about a microsecond a call, counted in the components they wrap.
"""

from __future__ import annotations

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


class HookTimer(Observer):
    """A trial observer that times the world's step hooks by name and keeps the scene."""

    def __init__(self, timers: Timers) -> None:
        self.timers, self.scene = timers, None

    def start_trial(self, index: int, scene: Any, planner: Any) -> None:
        """Wraps every hook of the trial's world (the rig is built by now)."""
        self.scene = scene
        world = scene.world
        for hooks in (world._before, world._after):
            hooks[:] = [self.timers.wrap(f"hook: {_hook_name(h)}", h) for h in hooks]


def _hook_name(hook: Callable) -> str:
    owner = getattr(hook, "__self__", None)
    name = getattr(hook, "__qualname__", repr(hook))
    if owner is not None and "." not in name:
        return f"{type(owner).__name__}.{name}"
    return name.replace(".<locals>.", ".")


def bare_rate(scene: Any, steps: int = BARE_STEPS) -> dict[str, float]:
    """`mj_step` alone on the scene's compiled model from its reset state [x real time]."""
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[:] = scene.data.qpos  # the robot where the trial ended, the tree at rest
    data.qvel[:] = 0.0
    data.ctrl[:] = scene.data.ctrl
    step = mujoco.mj_step
    start = time.process_time()
    for _ in range(steps):
        step(model, data)
    cpu = time.process_time() - start
    return {"steps": steps, "cpu_s": cpu, "steps_per_cpu_s": steps / cpu,
            "real_time_factor": steps * model.opt.timestep / cpu}


def run(config: RetrievalConfig) -> dict[str, Any]:
    """Profiles `config.bench.trials` trials in this process; returns the shares and rates."""
    from benchmarks.retrieval.trial import run_trial

    timers, rows = Timers(), []
    for index in range(config.bench.trials):
        hooks = HookTimer(timers)
        start = time.process_time()
        with timed_components(timers):
            record = run_trial(config, index, observers=[hooks])
        cpu = time.process_time() - start
        bare = bare_rate(hooks.scene)
        rows.append({"trial": index, "cpu_s": cpu, "sim_time_s": record["sim_time_s"],
                     "state": record["state"], "bare": bare,
                     "real_time_factor": record["sim_time_s"] / cpu})
    return summarize(timers, rows)


def summarize(timers: Timers, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The components by CPU time, their shares, and the trials' rates against the bare one."""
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
            "whole_over_bare": whole / bare if bare else None,
            "goals": {"whole_trial_real_time_factor_min": 20.0, "whole_over_bare_min": 0.6}}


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
    lines.append(f"bare mj_step of the same scene: {report['bare_mj_step_real_time_factor']:.1f}x "
                 f"real time; the whole trial runs at {100 * report['whole_over_bare']:.0f} % of "
                 "it (goal 60 %)")
    return "\n".join(lines)
