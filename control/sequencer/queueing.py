"""From a capture to the queue: leaves into the arm's base frame, the candidate check, the order.

A leaf is a candidate when its offset and final poses (for either roll of the opening) lie in
the arm's workspace, the planner's reachability map: the dissertation's "leaves that have a
pose within the arm's workspace". A method that holds its targets also asks for a resolved
stem end (the detector's stem/tip score and its calibrated confidence), a blade of the crop's
size (not a fragment of an occluded leaf) and a whole view, and aims the cut along the petiole
the detection carries. A method with a second look also queues a leaf whose only fault is an
unresolved stem end, if the approach poses of either stem/tip order lie in the workspace: it
is to be resolved from close range (`LeafAttempt.unresolved`), not planned before.
Candidates are queued nearest the camera first.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from control.approach import ApproachPlanner, LeafTarget
from control.approach.target import approach_frames
from control.sequencer.config import TargetConfig
from control.sequencer.records import LeafAttempt
from control.sequencer.states import Outcome

UNUSABLE = "unusable detection: "  # how the accounting tells these from workspace misses


def candidate_check(planner: ApproachPlanner, target: LeafTarget) -> str:
    """Returns '' when a roll of the opening puts both approach poses in the workspace, else why."""
    reasons = []
    for flip in (1, -1):
        T_final, T_offset = approach_frames(target, planner.spec.cutter_depth,
                                            planner.config.cut_margin, flip)
        outside = planner.workspace.outside(T_offset, T_final)
        if not outside:
            return ""
        reasons.append(outside)
    return reasons[0]


def target_check(detection: Any, config: TargetConfig) -> str:
    """Returns '' when a detection is a target that holds, else why not.

    Reads `score` (the stem/tip order's confidence), `dimensions` and, where the detector
    sets them, `confidence` (the calibrated chance that the cut point falls in the opening),
    `partial` (a blade seen only in part) and `target` (the detector's own verdict: whole, or
    partial with its base and petiole seen, which the cutter can still aim at).
    """
    return stem_end_check(detection, config) or blade_check(detection, config)


def stem_end_check(detection: Any, config: TargetConfig) -> str:
    """Returns '' when the detection's stem end is resolved (score, confidence), else why not."""
    score = float(getattr(detection, "score", 0.0))
    if score < config.min_score:
        return f"stem end unresolved (stem/tip score {score:.2f} < {config.min_score:.2f})"
    confidence = float(getattr(detection, "confidence", 0.0))
    if 0.0 < confidence < config.min_confidence:  # 0: the detector judged none (strap leaves)
        return (f"stem end unresolved (confidence {confidence:.2f} < "
                f"{config.min_confidence:.2f})")
    return ""


def blade_check(detection: Any, config: TargetConfig) -> str:
    """Returns '' when the detection is a whole blade of the crop's size, else why not."""
    length, width = (float(v) for v in np.asarray(detection.dimensions, dtype=float)[:2])
    (l_min, l_max), (w_min, w_max) = config.length, config.width
    if not (l_min <= length <= l_max and w_min <= width <= w_max):
        return (f"implausible size {length * 1e3:.0f} x {width * 1e3:.0f} mm (crop: "
                f"{l_min * 1e3:.0f}-{l_max * 1e3:.0f} x {w_min * 1e3:.0f}-{w_max * 1e3:.0f} mm)")
    if getattr(detection, "partial", False) and not getattr(detection, "target", False):
        return "partial view of the blade (its base or petiole unseen)"
    return ""


def leaf_target(detection: Any, T_base_camera: np.ndarray, planner: ApproachPlanner,
                targets: TargetConfig | None) -> tuple[LeafTarget | None, str]:
    """The detection as a target and '' if it is a candidate, else (target or None, why not).

    Args:
        detection: the detector's leaf (camera frame).
        T_base_camera: (4, 4) camera pose in the arm's base frame at the capture.
        planner: its workspace decides the candidates.
        targets: the checks of a method that holds its targets (None: the paper's, the
            workspace alone, the cut aimed along -midrib).
    """
    try:
        target = LeafTarget.from_detection(detection, T_base_camera, petiole=targets is not None)
    except ValueError as error:  # a degenerate detection is no candidate, and says why
        return None, UNUSABLE + str(error)
    if targets is not None:
        why = target_check(detection, targets)
        if why:
            return target, UNUSABLE + why
    return target, candidate_check(planner, target)


def reversed_order(target: LeafTarget) -> LeafTarget:
    """The target with its stem and tip swapped (midrib reversed, same normal, no petiole)."""
    R = target.R @ np.diag([-1.0, -1.0, 1.0])
    return LeafTarget(target.center, R, target.length, target.width, target.tip,
                      target.blade_base, None)


def either_order_check(planner: ApproachPlanner, target: LeafTarget) -> str:
    """Returns '' when either stem/tip order's approach poses lie in the workspace, else why."""
    why = candidate_check(planner, target)
    return "" if not why or not candidate_check(planner, reversed_order(target)) else why


def to_resolve(detection: Any, target: LeafTarget | None, planner: ApproachPlanner,
               config: TargetConfig) -> str:
    """The stem-end fault a second look may resolve, or '' when it is no such leaf.

    A leaf is one when an unresolved stem end is its only fault (its blade whole and of the
    crop's size) and the approach poses of one of its stem/tip orders lie in the workspace:
    the order is what is unresolved, and the close view decides it (and drops the leaf if
    that order's poses lie outside).
    """
    fault = stem_end_check(detection, config)
    if target is None or not fault or blade_check(detection, config):
        return ""
    return "" if either_order_check(planner, target) else fault


def blade_points(detection: Any, T_base_camera: np.ndarray) -> np.ndarray:
    """(M, 3) the detection's own points in the base frame [m] (none if it carries none)."""
    points = np.asarray(getattr(detection, "points", np.zeros((0, 3))), dtype=float)
    return points.reshape(-1, 3) @ T_base_camera[:3, :3].T + T_base_camera[:3, 3]


def build_queue(detections: Sequence[Any], T_base_camera: np.ndarray, planner: ApproachPlanner,
                capture: int, max_queue: int = 0, targets: TargetConfig | None = None,
                look: bool = False) -> list[LeafAttempt]:
    """Returns one attempt per detection, nearest first, each checked as a candidate.

    Args:
        detections: the detector's leaves in the camera frame.
        T_base_camera: (4, 4) camera pose in the arm's base frame at the capture.
        planner: its workspace decides the candidates.
        capture: index of the capture.
        max_queue: keep only this many nearest detections (0: all).
        targets: the checks of a method that holds its targets (None: the paper's).
        look: the method takes a second look, which may resolve an unsure stem end
            (`to_resolve`); only with `targets`.
    """
    ordered = sorted(detections, key=lambda d: float(np.linalg.norm(d.position)))
    if max_queue:
        ordered = ordered[:max_queue]
    attempts = []
    for order, detection in enumerate(ordered):
        target, why = leaf_target(detection, T_base_camera, planner, targets)
        unresolved = ""
        if look and targets is not None and why.startswith(UNUSABLE):
            unresolved = to_resolve(detection, target, planner, targets)
            why = "" if unresolved else why
        attempt = LeafAttempt(capture, order, detection, target, candidate=not why,
                              target_capture=capture, unresolved=unresolved,
                              points=blade_points(detection, T_base_camera))
        if why:
            attempt.outcome, attempt.detail = Outcome.NOT_CANDIDATE, why
        attempts.append(attempt)
    return attempts
