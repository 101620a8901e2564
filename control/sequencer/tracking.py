"""Finding queued leaves again in a new capture: the scene's common shift, then gated matches.

Between two captures the whole scene may shift in the arm's base frame (the base was pushed)
and single leaves may move (the tool brushed them). The common shift is the median offset of
the leaves that are each other's nearest in both captures; a queued leaf is then the new leaf
whose blade centre lies within `match_distance` of its shifted centre with its midrib within
`match_angle`, pairs taken nearest first, each new leaf standing for one queued leaf. A match
whose new detection is unsure (stem end, size) only moves the queued pose to it; a queued
leaf no detection matches is still in place when most of its blade's points are still in the
new cloud (the detector split it differently this time); else it is lost.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from control.approach import ApproachPlanner, LeafTarget
from control.sequencer.config import TargetConfig
from control.sequencer.queueing import UNUSABLE, blade_points, candidate_check, leaf_target
from control.sequencer.records import LeafAttempt

MIN_PAIRS = 3  # fewer mutual pairs than this: no common shift is estimated
# A queued leaf with less than this share of its points in the new cloud has vanished from the
# view (a leaf moved, severed or pushed away still leaves part of itself near where it was).
VANISHED = 0.05
Lost = tuple[LeafAttempt, str]  # a queued leaf not found again, and why


@dataclass(frozen=True)
class Found:
    """A queued leaf in the new capture.

    Attributes:
        attempt: the queued leaf.
        target: where it is now (base frame). why: '' when it is a candidate still, else why
            not.
        points: (M, 3) its blade's points in the new capture (base frame) [m].
        how: 'detected' (a detection matched), 'moved' (matched, but the new detection's stem
            end or size is unsure: the queued pose moved to it) or 'in place' (its blade's
            points are still in the new cloud).
    """

    attempt: LeafAttempt
    target: LeafTarget
    why: str
    points: np.ndarray
    how: str


def scene_shift(old: Sequence[LeafTarget], new: Sequence[LeafTarget], gate: float) -> np.ndarray:
    """(3,) the offset common to the scene between two captures [m], zero if not measurable."""
    if len(old) < MIN_PAIRS or len(new) < MIN_PAIRS:
        return np.zeros(3)
    a = np.array([t.center for t in old])
    b = np.array([t.center for t in new])
    distance = np.linalg.norm(a[:, None] - b[None], axis=2)
    nearest_new, nearest_old = distance.argmin(axis=1), distance.argmin(axis=0)
    pairs = [(i, j) for i, j in enumerate(nearest_new)
             if nearest_old[j] == i and distance[i, j] <= gate]
    if len(pairs) < MIN_PAIRS:
        return np.zeros(3)
    return np.median([b[j] - a[i] for i, j in pairs], axis=0)


def match(queued: Sequence[LeafTarget], found: Sequence[LeafTarget | None], shift: np.ndarray,
          config: TargetConfig) -> list[int | None]:
    """For each queued target the index of the found target that is the same leaf, or None."""
    pairs = []
    for i, old in enumerate(queued):
        for j, new in enumerate(found):
            if new is None:
                continue
            distance = float(np.linalg.norm(new.center - old.center - shift))
            cos = float(np.clip(new.midrib @ old.midrib, -1.0, 1.0))
            if distance <= config.match_distance and np.arccos(cos) <= config.match_angle:
                pairs.append((distance, i, j))
    answer: list[int | None] = [None] * len(queued)
    taken: set[int] = set()
    for _, i, j in sorted(pairs):
        if answer[i] is None and j not in taken:
            answer[i] = j
            taken.add(j)
    return answer


def find_again(queue: Sequence[LeafAttempt], previous: Sequence[LeafTarget],
               detections: Sequence[Any], T_base_camera: np.ndarray, planner: ApproachPlanner,
               config: TargetConfig, cloud: np.ndarray | None = None,
               ) -> tuple[list[Found], list[Lost], np.ndarray, int]:
    """The queued leaves in a new capture: (found, lost with why, common shift [m], vanished).

    `vanished` counts the lost leaves that left (almost) none of their points in the new cloud
    (under `VANISHED` of them).

    Args:
        queue: the leaves still queued (their targets are the last capture's).
        previous: every usable leaf of the last capture (base frame), for the common shift.
        detections: the new capture's leaves (camera frame).
        T_base_camera: (4, 4) the new capture's camera pose in the base frame.
        planner: its workspace decides which found leaves are still candidates.
        config: the targets' checks and the match's gates.
        cloud: (N, 3) the new capture's points, camera frame [m], to find a leaf no detection
            matches where it was (None: detections only).
    """
    checked = [leaf_target(d, T_base_camera, planner, config) for d in detections]
    targets = [target for target, _ in checked]
    shift = scene_shift(previous, [t for t in targets if t is not None], config.shift_gate)
    queued = [a.target for a in queue]
    assert all(t is not None for t in queued), "a queued leaf has a target"
    matched = match(queued, targets, shift, config)  # type: ignore[arg-type]
    support = _Support(cloud, T_base_camera, config)
    found, lost, vanished = [], [], 0
    for attempt, j in zip(queue, matched, strict=True):
        if j is not None:
            found.append(_matched(attempt, detections[j], *checked[j], T_base_camera, planner))
        elif support.holds(attempt.points) and attempt.target is not None:
            found.append(Found(attempt, attempt.target, "", attempt.points, "in place"))
        else:
            lost.append((attempt, f"not found again within {config.match_distance * 1e3:.0f} mm "
                                  f"and {np.degrees(config.match_angle):.0f} deg after the "
                                  f"scene's shift of {np.linalg.norm(shift) * 1e3:.1f} mm, nor "
                                  f"in place ({support.last:.0%} of its points)"))
            vanished += support.last < VANISHED
    return found, lost, shift, vanished


def moved_to(target: LeafTarget, center: np.ndarray) -> LeafTarget:
    """The target translated so its blade centre is `center` (base frame) [m]."""
    shift = center - target.center
    petiole = None if target.petiole_base is None else target.petiole_base + shift
    return LeafTarget(center, target.R, target.length, target.width, target.blade_base + shift,
                      target.tip + shift, petiole)


def _matched(attempt: LeafAttempt, detection: Any, target: LeafTarget | None, why: str,
             T_base_camera: np.ndarray, planner: ApproachPlanner) -> Found:
    """A queued leaf matched by a new detection; an unsure new detection only moves it."""
    points = blade_points(detection, T_base_camera)
    if target is not None and not why.startswith(UNUSABLE):
        return Found(attempt, target, why, points, "detected")
    center = T_base_camera[:3, :3] @ np.asarray(detection.position) + T_base_camera[:3, 3]
    assert attempt.target is not None
    moved = moved_to(attempt.target, center)
    return Found(attempt, moved, candidate_check(planner, moved), points, "moved")


class _Support:
    """How much of a blade's points a new cloud still holds."""

    def __init__(self, cloud: np.ndarray | None, T_base_camera: np.ndarray,
                 config: TargetConfig) -> None:
        self.config, self.last, self.tree = config, 0.0, None
        if cloud is not None and len(cloud):
            self.tree = cKDTree(cloud @ T_base_camera[:3, :3].T + T_base_camera[:3, 3])

    def holds(self, points: np.ndarray) -> bool:
        if self.tree is None or not len(points):
            self.last = 0.0
            return False
        distance, _ = self.tree.query(points, distance_upper_bound=self.config.support_distance)
        self.last = float(np.mean(np.isfinite(distance)))
        return self.last >= self.config.min_support
