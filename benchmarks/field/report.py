"""The field mission's figures: visits, return, localisation error, and the map data.

The retrieval's stages, rates and timing are the retrieval benchmark's own accounting over the
stops (Tables 3.7-3.8 layout), beside the dissertation's field figures; the map data is what
`path.png` is drawn from.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from benchmarks.retrieval.accounting import summarize
from benchmarks.retrieval.faults import fault_summary
from benchmarks.retrieval.paper import paper_for

TRACE_PERIOD = 1.0  # [s] between the driven-path points kept in the results


def _localisation(trace) -> tuple[dict[str, float], np.ndarray, np.ndarray]:
    est, truth = np.array(trace.estimate), np.array(trace.truth)
    error = np.linalg.norm(est[:, 1:3] - truth[:, 1:3], axis=1)
    return ({"mean": float(error.mean()), "max": float(error.max()),
             "final": float(error[-1])}, est, truth)


def _thin(rows: np.ndarray) -> list[list[float]]:
    keep = np.concatenate([[True], np.diff(np.floor(rows[:, 0] / TRACE_PERIOD)) > 0])
    keep[-1] = True
    return np.round(rows[keep], 3).tolist()


def _stop_errors(log, legs, truth: np.ndarray) -> list[dict[str, float]]:
    """How far the robot really stood from each planned stop while sampling [m]."""
    out = []
    stops = {leg.stop.tree: leg.stop for leg in legs if leg.stop is not None}
    for sample in log.samples:
        t = sample["started_at"]
        k = min(int(np.searchsorted(truth[:, 0], t)), len(truth) - 1)
        stop = stops[sample["tree"]]
        out.append({"tree": sample["tree"],
                    "position_m": float(np.linalg.norm(truth[k, 1:3] - stop.pose[:2])),
                    "heading_rad": float(abs(np.angle(np.exp(1j * (truth[k, 3]
                                                                  - stop.pose[2])))))})
    return out


def mission_report(config, orchard, plan, legs, log, trace, timing,
                   trials: list[dict[str, Any]]) -> dict[str, Any]:
    """Gathers the mission's figures into a JSON-safe dict."""
    localisation, est, truth = _localisation(trace)
    sim_s = float(truth[-1, 0])
    retrieval = summarize(trials) if trials else None
    report = {
        "trees_planned": [leg.stop.tree for leg in legs if leg.stop is not None],
        "trees_visited": len(log.visited),
        "visited": log.visited,
        "skipped": log.skipped,
        "returned_to_base": log.returned_to_base,
        "reason": log.reason,
        "path_length_m": float(np.linalg.norm(np.diff(truth[:, 1:3], axis=0), axis=1).sum()),
        "planned_length_m": float(sum(leg.length for leg in legs)),
        "localization_error_m": localisation,
        "stop_error_m": _stop_errors(log, legs, truth),
        "stages": None if retrieval is None else retrieval["stages"],
        "rates": None if retrieval is None else retrieval["rates"],
        "timing": None if retrieval is None else retrieval["timing"],
        "retrieval": retrieval,
        "paper": paper_for("field", config.scene.ee),
        "per_tree": [{k: v for k, v in s.items() if k != "started_at"} for s in log.samples],
        "speed": {"simulated_s": sim_s, **{k: round(v, 3) for k, v in timing.items()},
                  "real_time_factor_mission": sim_s / max(timing["mission_s"], 1e-9),
                  "real_time_factor_total": sim_s / max(timing["total_s"], 1e-9),
                  "real_time_factor_mission_cpu": sim_s / max(timing["mission_cpu_s"], 1e-9),
                  "real_time_factor_total_cpu": sim_s / max(timing["total_cpu_s"], 1e-9),
                  # the orchard world runs the whole mission (standing while the arm works)
                  "real_time_factor_navigation_cpu": sim_s / max(
                      timing["mission_cpu_s"] - timing["sampling_cpu_s"], 1e-9),
                  "real_time_factor_sampling_cpu": timing["sampling_sim_s"] / max(
                      timing["sampling_cpu_s"], 1e-9)},
        "map": _map(orchard, plan, legs, est, truth),
        "config": {"seed": config.seed, "orchard": dataclasses.asdict(config.orchard),
                   "sequencer": dataclasses.asdict(config.sequencer)},
    }
    faults = fault_summary(trials)  # the faults injected at the trees, when any were
    if faults is not None:
        report["faults"] = faults
    return report


def _map(orchard, plan, legs, est: np.ndarray, truth: np.ndarray) -> dict[str, Any]:
    """Everything `path.png` draws, in the local map frame [m]."""
    return {
        "datum": [orchard.field_map.frame.latitude, orchard.field_map.frame.longitude],
        "trees": np.round(orchard.map.trees, 3).tolist(),
        "canopy_radius": np.round(orchard.map.canopy_radius, 3).tolist(),
        "home": np.round(orchard.field_map.home, 4).tolist(),
        "sentinels": plan.sentinels,
        "gp": {"sampled": plan.sampled.tolist(), "values": np.round(plan.values, 4).tolist(),
               "grid_x": plan.grid_x.tolist(), "grid_y": plan.grid_y.tolist(),
               "mean": np.round(plan.mean, 4).tolist(), "std": np.round(plan.std, 4).tolist()},
        "planned": [np.round(leg.path, 3).tolist() for leg in legs],
        "stops": [np.round(leg.stop.pose, 4).tolist() for leg in legs if leg.stop is not None],
        "driven_estimate": _thin(est),
        "driven_truth": _thin(truth),
    }
