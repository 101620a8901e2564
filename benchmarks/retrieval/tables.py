"""Text tables in the paper's layout (Tables 3.3-3.9), the dissertation's values beside ours."""

from __future__ import annotations

from typing import Any

from benchmarks.retrieval.paper import METRICS, STAGE_NAMES, STAGES
from benchmarks.retrieval.words import phrase, plural

COLLATERAL = "Collateral Cuts"  # leaves severed beside the targets; the paper counts none
ENDED = {"fault": "in fault"}  # how a trial's end state reads after its count


def _rate(value: float | None) -> str:
    return "N/A" if value is None else f"{100 * value:.1f}%"


def _count(value: int | None) -> str:
    return "pending" if value is None else str(value)


def stage_table(results: dict[str, Any]) -> str:
    """Leaf retrieval numbers and rates (Tables 3.3, 3.5, 3.7 layout)."""
    paper = results["paper"]
    lines = [f"Leaf retrieval numbers & rates: {results['preset']}, "
             f"{plural(results['trials'], 'trial')}, seed {results['seed']} (dissertation: "
             f"{paper['table']}, {plural(paper['trials'], 'trial')})",
             f"{'Stage':<22}{'Number':>9}{'Rate':>9}  |{'dissertation':>13}{'rate':>9}"]
    for stage in STAGES:
        rate = results["rates"].get(stage)
        lines.append(f"{STAGE_NAMES[stage]:<22}{_count(results['stages'][stage]):>9}"
                     f"{_rate(rate) if stage != 'potential' else 'N/A':>9}  |"
                     f"{paper['stages'][stage]:>13}"
                     f"{_rate(paper['rates'].get(stage)):>9}")
    if "collateral" in results["stages"]:
        lines.append(f"{COLLATERAL:<22}{_count(results['stages']['collateral']):>9}"
                     f"{'N/A':>9}  |{'-':>13}{'-':>9}")
    if results["pending"]:
        lines.append(f"pending: {results['pending_reason']}")
    return "\n".join(lines)


def _cell(stats: dict[str, Any], metric: str) -> str:
    value = stats.get(metric)
    return "-" if value is None else f"{value:.2f}"


def time_table(results: dict[str, Any]) -> str:
    """Retrieval times per viable leaf [s] (Tables 3.4, 3.6, 3.8, 3.9 layout).

    Ours: perception and planning are wall-clock compute on this machine; motion and actuation
    (the cutter) simulated time; 'actuation part' is planning + motion + cutter, the paper's
    actuation; full is the sum.
    """
    timing, paper = results["timing"], results["paper"]["timing"]
    columns = ["perception", "planning", "motion", "actuation", "full"]
    head = "".join(f"{c:>12}" for c in columns)
    lines = [f"Retrieval times [s] per viable leaf ({plural(timing['full']['n'], 'leaf', 'leaves')}"
             "): perception, planning = wall-clock compute; motion, actuation (cutter) = "
             "simulated time",
             f"{'Metric':<8}{head}  |{'diss. perc.':>12}{'diss. act.':>11}{'diss. full':>11}"]
    for k, metric in enumerate(METRICS):
        ours = "".join(f"{_cell(timing[c], metric):>12}" for c in columns)
        theirs = "".join(f"{paper[c][k]:>{w}.2f}" for c, w in
                         (("perception", 12), ("actuation", 11), ("full", 11)))
        lines.append(f"{metric.capitalize():<8}{ours}  |{theirs}")
    if "planning" in paper:
        lines.append("dissertation Table 3.9 (field): planning "
                     + ", ".join(f"{m} {v:.2f}" for m, v in zip(METRICS, paper["planning"],
                                                                 strict=True))
                     + "; motion " + ", ".join(f"{m} {v:.2f}" for m, v in
                                              zip(METRICS, paper["motion"], strict=True)))
    return "\n".join(lines)


def summary_lines(results: dict[str, Any]) -> str:
    """Failure reasons, ground truth, faults, speed and the real-robot prediction, in words."""
    rtf, pred = results["real_time_factor"], results["prediction"]
    reasons = ", ".join(f"{phrase(k)} {v}" for k, v in results["failure_reasons"].items())
    truth, stages = results["perception_truth"], results["stages"]
    ended = ", ".join(f"{n} {ENDED.get(state, state)}"
                      for state, n in results["end_states"].items())
    lines = [f"failure reasons: {reasons or 'none'}",
             f"detections matching a leaf: {truth['true_leaves']} of "
             f"{truth['true_leaves'] + truth['false_positives']}; "
             f"{_severed(results['severed_leaves'], stages)}; "
             f"trials ended: {ended or 'none'}"]
    lines += [fault_line(f) for f in results.get("faults", [])]
    if results.get("log"):
        kept = plural(len(results["log"]), "warning or error", "warnings or errors")
        lines.append(f"log: {kept} of MuJoCo and the sequencer, in results.json (log)")
    resumed = results.get("trials_resumed", 0)
    took = (f"in {results['wall_time_s']:.1f} s wall" if not resumed else
            f"({plural(resumed, 'trial')} from the journal); this run took "
            f"{results['wall_time_s']:.1f} s wall")
    lines.append(f"simulated {results['sim_time_s']:.1f} s {took}; "
                 f"whole trials at {rtf['trial']:.2f}x real time per process, "
                 f"{rtf['trial_cpu']:.2f}x per CPU second (mean trial "
                 f"{rtf['mean_trial_sim_s']:.1f} s simulated, {rtf['mean_trial_wall_s']:.1f} s "
                 f"wall, {rtf['mean_trial_cpu_s']:.1f} s CPU)")
    full = pred["full_mean_s"]
    if full is not None:
        parts = ", ".join(f"{k} {v:.2f}" for k, v in pred["mean_parts_s"].items())
        lines.append(f"real robot, predicted full retrieval per leaf: mean {full:.1f} s "
                     f"({parts}; compute as CPU time of one core), dissertation: "
                     f"{pred['paper_full_mean_s']:.1f} s")
    return "\n".join(lines)


def _severed(severed: int, stages: dict[str, int | None]) -> str:
    """The severed leaves and the two rows that account for them."""
    text = f"leaves severed: {severed}"
    if stages.get("collateral") is None or stages.get("cut") is None:
        return text
    return f"{text} ({stages['cut']} as targets, {stages['collateral']} collateral)"


def fault_line(fault: dict[str, Any]) -> str:
    """What ended a trial early: what failed, when, on which body, what the sequencer did."""
    leaf = fault["leaf"]
    during = "" if leaf is None else f", during leaf {leaf}"
    line = (f"trial {fault['trial']} ended in {fault['state']} at {fault['sim_time_s']:.1f} s "
            f"of simulated time{during}: {fault['reason']}")
    diverged = fault.get("diverged")
    if diverged and diverged["body"]:
        carried = (f", the movable-leaf slot carrying leaf {diverged['leaf']}"
                   if diverged["leaf"] >= 0 else "")
        line += f"\n  the joint {diverged['joint']!r} moves body {diverged['body']!r}{carried}"
    stopped = "" if leaf is None else f", recorded leaf {leaf} as stopped"
    return (f"{line}\n  the sequencer sent the arm and the cutter their stops{stopped} and "
            f"left {plural(fault['not_attempted'], 'queued leaf', 'queued leaves')} not "
            "attempted")


def format_results(results: dict[str, Any]) -> str:
    """Every table and summary line of a run."""
    return "\n\n".join([stage_table(results), time_table(results), summary_lines(results)])
