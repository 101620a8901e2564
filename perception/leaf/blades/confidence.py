"""A detection's confidence: the chance that it is a target the cutter can use.

A logistic model of what the detector knows about each blade (its stem/tip evidence, whether
its petiole is seen, whether it is partial, how much of its outline borders an occluder, its
size against the crop's shortest leaf, its points, whether it was split from a whorl, the
share of it estimated hidden), calibrated on twin frames against the observed outcome: the
true cut point inside the opening when the planner aims at the detected one. The weights are
fitted by `leaftwin perceive-eval --calibrate` and written here; `perception/leaf/README.md`
holds the reliability table on other views.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from perception.leaf.crops import LeafPrior
from perception.leaf.types import LeafDetection

FEATURES = ("bias", "score", "petiole", "partial", "occluded_share", "log_length",
            "log_points", "split", "hidden_share")

# Fitted by `leaftwin perceive-eval --setting indoor --frames 40 --seed 1 --calibrate` on its
# 4385 detections (47.6 % usable; the benchmark's seed 0 views are others), after shaded leaves
# passed the colour filter and fragments of one leaf were joined.
WEIGHTS = np.array([-8.209, 2.013, 0.933, -0.427, -0.153, -1.007, 1.324, -0.456, -1.188])


def feature_rows(detections: list[LeafDetection], prior: LeafPrior) -> np.ndarray:
    """(K, F) the FEATURES of each detection [-].

    Args:
        detections: the blades, after the petiole and partial stages.
        prior: the crop's leaf prior (its shortest whole blade scales the length).
    """
    rows = [(1.0, d.score, float(d.petiole_points > 0), float(d.partial), d.occluded_share,
             np.log(max(d.dimensions[0], 1e-4) / prior.smallest),
             np.log(max(d.n_points, 1)), float(d.split),
             d.hidden_length / max(d.dimensions[0], 1e-4))
            for d in detections]
    return np.array(rows, dtype=float).reshape(-1, len(FEATURES))


def probabilities(features: np.ndarray, weights: np.ndarray = WEIGHTS) -> np.ndarray:
    """(K,) the logistic model's chance of a usable target for each row of features [0-1]."""
    return 1.0 / (1.0 + np.exp(-np.clip(features @ weights, -30.0, 30.0)))


def with_confidence(detections: list[LeafDetection], prior: LeafPrior,
                    weights: np.ndarray = WEIGHTS) -> list[LeafDetection]:
    """The detections with `confidence` set from their features."""
    if not detections:
        return detections
    p = probabilities(feature_rows(detections, prior), weights)
    return [replace(d, confidence=float(c)) for d, c in zip(detections, p, strict=True)]
