"""The second look: the camera brought close to a queued leaf, found again, its pose refined.

At the offset pose the wrist camera is nearer the leaf than the D435i's minimum depth, so the
look is taken from a pose of its own: the camera `look_distance` from the leaf's blade centre,
on the line along which the capture saw it (that line of sight was clear of wood, and the
same side of the blade faces the camera), its optical axis on the leaf. The camera's pose on
the tool (`T_opening_camera`) is measured from a capture, not read from a model: the same runs
on the robot. A leaf found again there, within `look_match` of where it was queued, takes the
close-range pose; one not found again is dropped. A leaf queued with its stem end unresolved
(`LeafAttempt.unresolved`) is looked at the same way (the line of sight to its blade centre
commits to no stem/tip order) and is kept only if the close view resolves it: a target that
holds (`target_check`) in the workspace; else it is dropped (`unresolved_on_second_look`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from control.approach import ApproachPlanner, LeafTarget
from control.sequencer.config import TargetConfig
from control.sequencer.queueing import UNUSABLE, blade_points, candidate_check, leaf_target
from control.sequencer.tracking import moved_to


def look_pose(target: LeafTarget, camera_at_capture: np.ndarray, T_opening_camera: np.ndarray,
              distance: float, roll_from: np.ndarray) -> np.ndarray:
    """(4, 4) opening pose that puts the camera `distance` [m] from the leaf's centre.

    Args:
        target: the queued leaf (base frame).
        camera_at_capture: (3,) where the camera was when it saw the leaf (base frame) [m].
        T_opening_camera: (4, 4) the camera's pose on the tool, in the opening frame.
        distance: the camera's distance to the blade centre [m].
        roll_from: (3, 3) the capture's camera orientation; the look keeps its image x axis
            as near as the new line of sight allows.
    """
    view = target.center - camera_at_capture
    view /= np.linalg.norm(view)
    x = roll_from[:, 0] - (roll_from[:, 0] @ view) * view
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(view, roll_from[:, 1])
    x /= np.linalg.norm(x)
    T_camera = np.eye(4)
    T_camera[:3, :3] = np.column_stack([x, np.cross(view, x), view])
    T_camera[:3, 3] = target.center - distance * view
    return T_camera @ np.linalg.inv(T_opening_camera)


UNRESOLVED = "still unresolved on the second look: "  # how the sequencer tells these apart


def refine(target: LeafTarget, detections: Sequence[Any], T_base_camera: np.ndarray,
           planner: ApproachPlanner, config: TargetConfig, resolve: bool = False
           ) -> tuple[LeafTarget | None, str, np.ndarray]:
    """The leaf in the close-range capture: (target, '', its blade's points) or (None, why, []).

    The detection whose blade centre lies nearest the queued one's, within `look_match`, is the
    leaf; a close view sure of its stem end and size gives the whole pose (its midrib may point
    either way), an unsure one only moves the queued pose to its blade centre. With `resolve`
    (a leaf queued unresolved, whose pose has no order to keep) an unsure one drops it, its why
    starting with `UNRESOLVED`.
    """
    best, best_distance = nearest(target, detections, T_base_camera)
    if best is None or best_distance > config.look_match:
        nearest_is = ("no leaf" if best is None
                      else f"the nearest {best_distance * 1e3:.0f} mm away")
        return None, (f"not found again within {config.look_match * 1e3:.0f} mm on the second "
                      f"look ({len(detections)} leaves seen, {nearest_is})"), np.zeros((0, 3))
    refined, why = leaf_target(best, T_base_camera, planner, config)  # `target_check` in it
    if resolve and (refined is None or why.startswith(UNUSABLE)):
        return None, UNRESOLVED + why.removeprefix(UNUSABLE), np.zeros((0, 3))
    if refined is None or why.startswith(UNUSABLE):  # unsure of its stem end or size: moved
        center = T_base_camera[:3, :3] @ np.asarray(best.position) + T_base_camera[:3, 3]
        refined = moved_to(target, center)
        why = candidate_check(planner, refined)
    if why:
        return None, f"found again on the second look, but {why}", np.zeros((0, 3))
    return refined, "", blade_points(best, T_base_camera)


def nearest(target: LeafTarget, detections: Sequence[Any], T_base_camera: np.ndarray
            ) -> tuple[Any, float]:
    """The detection whose blade centre lies nearest the target's, and that distance [m]."""
    best, best_distance = None, np.inf
    for detection in detections:
        center = T_base_camera[:3, :3] @ np.asarray(detection.position) + T_base_camera[:3, 3]
        distance = float(np.linalg.norm(center - target.center))
        if distance < best_distance:
            best, best_distance = detection, distance
    return best, best_distance
