"""The retrieval benchmark: trials of the paper's protocol, accounted as its Tables 3.3-3.9.

`run(config)` runs the trials (serially, in processes or as Ray tasks) and returns a JSON-safe
dict: the stages, rates, timing and failure reasons beside the paper's, the simulated and wall
times, the real-time factor, the twin's prediction of the real robot's retrieval time, the
config and seed, and each trial's record. `picture` (the first trial's wrist view and plans,
arrays) is returned separately for the figure. The warnings and errors logged in this process
while the trials run (MuJoCo's, the sequencer's) are the results' `log`, not terminal lines.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any

import numpy as np

from benchmarks.retrieval.accounting import summarize
from benchmarks.retrieval.config import RetrievalConfig
from benchmarks.retrieval.journal import TrialJournal
from benchmarks.retrieval.logs import kept_log
from benchmarks.retrieval.paper import PAPER, paper_for
from benchmarks.retrieval.parallel import run_trials
from control.sequencer import Observer


def run(config: RetrievalConfig, observers: Iterable[Observer] = (),
        journal: TrialJournal | None = None) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """Runs the benchmark; returns (results, picture data of trial 0 or None).

    With a `journal`, only the trials missing from it are run; the results cover them all.
    """
    resumed = config.bench.trials - len(journal.missing()) if journal is not None else 0
    wall = time.perf_counter()
    with kept_log() as log:
        trials = run_trials(config, observers, journal)
    wall_time = time.perf_counter() - wall
    picture = next((t.pop("picture") for t in trials if "picture" in t), None)
    summary = summarize(trials)
    sim_time = sum(t["sim_time_s"] for t in trials)
    trial_wall = sum(t["wall_time_s"] for t in trials)
    trial_cpu = sum(t["cpu_time_s"] for t in trials)
    paper = paper_for(config.scene.setting, config.scene.ee)
    results = {
        "preset": config.name, "seed": config.bench.seed, "trials": config.bench.trials,
        **summary,
        "sim_time_s": sim_time, "wall_time_s": wall_time, "trials_resumed": resumed,
        "real_time_factor": {"trial": sim_time / trial_wall if trial_wall else None,
                             "trial_cpu": sim_time / trial_cpu if trial_cpu else None,
                             "mean_trial_wall_s": trial_wall / len(trials),
                             "mean_trial_cpu_s": trial_cpu / len(trials),
                             "mean_trial_sim_s": sim_time / len(trials),
                             "note": "simulated time of whole trials (scene build included) "
                                     "over their wall time, and over the CPU time of their "
                                     "process (one core's work, unaffected by other jobs)"},
        "prediction": prediction(trials, summary["timing"], config.scene.ee, paper),
        "paper": paper, "config": config.to_dict(), "per_trial": trials,
        "log": [*log, *(line for t in trials for line in t.get("log", []))],
    }
    return results, picture


def prediction(trials: list[dict[str, Any]], timing: dict[str, Any], ee: str,
               paper: dict[str, Any]) -> dict[str, Any]:
    """The real robot's full retrieval time with this software, against the paper's [s].

    This software's perception and planning as CPU time (one dedicated core: the wall clock of
    a shared machine counts other jobs), the arm's motions timed at the Kinova's joint speed
    and acceleration limits and the cutter's stroke (simulated), per viable leaf.
    """
    viable = [a for t in trials for a in t["attempts"] if a["viable"]]
    parts = {"perception": [a["perception_cpu_s"] for a in viable],
             "planning": [a["planning_cpu_s"] for a in viable],
             "motion": [a["motion_s"] for a in viable],
             "actuation": [a["actuation_s"] for a in viable]}
    full = [sum(v) for v in zip(*parts.values(), strict=True)]
    means = {k: (float(np.mean(v)) if v else None) for k, v in parts.items()}
    paper_mean = paper["timing"]["full"][2]
    full_mean = float(np.mean(full)) if full else None
    return {"mean_parts_s": means, "full_mean_s": full_mean,
            "full_median_s": float(np.median(full)) if full else None,
            "full_wall_clock_mean_s": timing["full"]["mean"], "paper_full_mean_s": paper_mean,
            "paper_electrical_s": PAPER["electrical"]["timing"]["full"][2],
            "paper_pneumatic_s": PAPER["pneumatic"]["timing"]["full"][2],
            "speedup_vs_paper": None if not full_mean else paper_mean / full_mean,
            "note": "perception and planning as CPU time of one core; motion and cutter as "
                    "simulated at the Kinova's joint limits"}
