"""Named joint configurations of the arm [rad], in Kinova's angle convention.

`home` is Kinova's own home position (the keyframe of the arm model). `survey` holds the wrist
camera level, looking ahead over the Husky's front at canopy height, for indoor captures.
`field_right` turns the arm toward the robot's right-hand side, as in the seed's field runs, so
the camera sees the canopy beside the robot as it drives along a row. `stow` folds the arm over
the base for driving: joints 1 and 6 as at home, the upper arm leaning back over the base, the
forearm folded onto it (joint_3 0.27 rad off its limit) and the wrist tucked in; it is the
lowest-profile configuration of an 8 000-sample search over joints 2-5 (score: the largest
horizontal radius of the robot's collision geoms plus half their height) that keeps 12 mm
clearance with either end-effector.
"""

from __future__ import annotations

import numpy as np

ARM_POSES: dict[str, tuple[float, ...]] = {
    "home": (4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233),
    "stow": (4.8047, 3.3752, 0.6061, 3.7221, 5.6615, 1.3233),
    # Found by minimising, with both end-effectors, the camera's distance from (0.62, 0, 1.0) m
    # in the Husky frame, its view from +x and its image from upright, keeping joints 2-3 at
    # least 0.35 rad inside their limits and the robot free of self-contact.
    "survey": (4.1406, 1.5196, 0.6816, 4.342, 0.6255, 0.7864),
    # As above for the camera at (0.42, -0.5, 0.9) m looking along -y (the robot's right).
    "field_right": (5.1181, 3.6724, 0.751, 2.2656, 2.9794, 1.8672),
}


def arm_pose(name: str) -> np.ndarray:
    """Returns the (6,) joint angles of a named pose [rad]."""
    if name not in ARM_POSES:
        raise ValueError(f"unknown arm pose {name!r}; choose one of {tuple(ARM_POSES)}")
    return np.array(ARM_POSES[name], dtype=float)
