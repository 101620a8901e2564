"""A stand-in for `run_trial` where the physics is not the point: records made from the index.

The interrupt, resume and crashed-worker tests put `fake_trial` in place of
`benchmarks.retrieval.parallel.run_trial`; worker processes import it from here (their path
is the test's). Environment variables steer it, so spawned workers and a killed subprocess
behave alike:

    LEAFTWIN_FAKE_SLEEP   seconds each trial takes (default 0)
    LEAFTWIN_FAKE_CALLS   a folder: each call leaves a file `trial_<index>.<pid>` there
    LEAFTWIN_FAKE_DIE     "<index>:always" or "<index>:once": that trial's process kills itself
                          with SIGKILL (once: only on its first try, marked in CALLS);
                          "<index>:raise": that trial raises RuntimeError; without the
                          variable, the file CALLS/die says the same (Ray's workers keep the
                          environment they were started with)
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np


def attempt(index: int, order: int) -> dict:
    """An attempt row in the scorer's layout, its outcome varying with (index, order)."""
    viable = (index + order) % 3 != 0
    cut = viable and index % 2 == 0
    return {"capture": 0, "order": order, "candidate": True, "viable": viable,
            "outcome": "cut_done" if cut else ("no_plan" if not viable else "motion_failed"),
            "detail": "stroke completed" if cut else "arm stopped: contact",
            "plan_reason": "none" if viable else "joint_limit",
            "planning_s": 0.01 * (1 + order), "motion_s": 10.0 + index,
            "actuation_s": 0.3 if cut else 0.0, "perception_s": 0.2,
            "planning_cpu_s": 0.01, "perception_cpu_s": 0.1, "phases": {},
            "truth": {"leaf": 100 + index, "match_mm": 1.5, "color": "healthy"},
            "captured": cut if viable else None, "cut": cut if viable else None,
            "clean": False if viable else None, "near_miss": cut if viable else None,
            "physics_outcome": ("near_miss" if cut else "not_captured") if viable else None,
            "physics_cause": "" if cut else "missed", "retained": cut,
            "stem_length_mm": 4.5 if cut else None}


def picture() -> dict:
    """A tiny wrist view with one detected leaf and its path."""
    K = np.array([[20.0, 0, 8], [0, 20.0, 6], [0, 0, 1]])
    corners = np.array([[x, y, 0.3 + z] for x in (-.02, .02) for y in (-.01, .01)
                        for z in (0, .005)])
    leaf = {"order": 0, "candidate": True, "corners_base": corners,
            "path_base": np.linspace([0, 0, 0.1], [0, 0, 0.3], 5), "outcome": "cut_done"}
    return {"rgb": np.full((12, 16, 3), 90, np.uint8), "depth": np.full((12, 16), 0.3,
                                                                        np.float32),
            "K": K, "T_base_camera": np.eye(4), "leaves": [leaf]}


def _die_if_asked(index: int) -> None:
    asked = os.environ.get("LEAFTWIN_FAKE_DIE", "")
    told = Path(os.environ.get("LEAFTWIN_FAKE_CALLS", "/nonexistent")) / "die"
    if not asked and told.exists():
        asked = told.read_text().strip()
    if not asked:
        return
    which, how = asked.split(":")
    if int(which) != index:
        return
    if how == "raise":
        raise RuntimeError(f"fake trial {index} failed")
    calls = Path(os.environ["LEAFTWIN_FAKE_CALLS"])
    if how == "always" or len(list(calls.glob(f"trial_{index}.*"))) == 1:
        os.kill(os.getpid(), signal.SIGKILL)


def fake_trial(config, index: int, progress=None, observers=()) -> dict:
    """A trial record of `index` (trial 0's with a picture when the config asks)."""
    calls = os.environ.get("LEAFTWIN_FAKE_CALLS")
    if calls:
        (Path(calls) / f"trial_{index}.{os.getpid()}").touch()
    _die_if_asked(index)
    if progress is not None:
        progress({"trial": index, "stage": "capture", "leaves": "0/2"})
    time.sleep(float(os.environ.get("LEAFTWIN_FAKE_SLEEP", "0")))
    record = {"trial": index, "spec": {"index": index}, "state": "done",
              "reason": "queue empty", "sim_time_s": 20.0 + index, "build_s": 0.1,
              "wall_time_s": 0.5, "cpu_time_s": 0.4, "transitions": 9,
              "captures": [{"index": 0, "detected": 2}],
              "attempts": [attempt(index, 0), attempt(index, 1)], "severed": index % 2}
    if config.picture and index == 0:
        record["picture"] = picture()
    return record


def square(payload, index: int, post) -> int:
    """A pool unit whose result is its index squared (`benchmarks.longrun.pool.run_pool`)."""
    return index * index
