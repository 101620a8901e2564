"""An object scan as a depth camera beside it would see it: its visible points, camera frame.

A scan (phone photogrammetry or LiDAR apps) holds every side of a plant; a wrist camera sees one.
`side_view` puts a D435i `distance` from the scan's vertical axis at an azimuth, looking level at
the object's middle, and keeps the points inside its image that no nearer point hides: a
z-buffer on cells four point spacings wide seen from there, with a point visible when it lies
within two spacings of its cell's nearest depth (the same surface).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

# The D435i's depth stream at 848 x 480: fx = fy = 423 px, the principal point at the centre
# (reference/hardware.md, "Recommended depth mode 848 x 480").
D435_FX, D435_SIZE = 423.0, (848, 480)
# z-buffer cells this many point spacings wide [-]: points scattered at random with a median
# nearest-neighbour spacing s lie about 1 / (4 s^2) per unit area, so such a cell holds about
# four of a surface's points and is left empty, letting a hidden point through, 2 % of the time.
CELL_SPACINGS = 4.0
SURFACE_SPACINGS = 2.0  # a point more spacings than this behind its cell's nearest is hidden [-]


@dataclass(frozen=True)
class SideView:
    """One side view of a scan.

    Attributes:
        points: (M, 3) the visible points, camera frame (x right, y down, z forward) [m].
        index: (M,) their rows in the scan.
        T_scan_camera: (4, 4) the camera's pose in the scan's frame [m].
        azimuth: the camera's direction from the scan's axis, about +z from +x [deg].
    """

    points: np.ndarray
    index: np.ndarray
    T_scan_camera: np.ndarray
    azimuth: float


def camera_pose(points_scan: np.ndarray, azimuth: float, distance: float) -> np.ndarray:
    """T_scan_camera (4, 4) of a level camera `distance` [m] from the scan's vertical axis.

    The axis passes through the median x, y of the points; the camera looks at mid height.
    """
    lo, hi = points_scan.min(axis=0), points_scan.max(axis=0)
    centre = np.array([*np.median(points_scan[:, :2], axis=0), 0.5 * (lo[2] + hi[2])])
    a = math.radians(azimuth)
    outward = np.array([math.cos(a), math.sin(a), 0.0])
    forward, down = -outward, np.array([0.0, 0.0, -1.0])
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(down, forward), down, forward])
    T[:3, 3] = centre + distance * outward
    return T


def side_view(points_scan: np.ndarray, azimuth: float, distance: float) -> SideView:
    """The points of a z-up scan [m] that a D435i at `azimuth` [deg], `distance` [m] sees.

    Raises:
        ValueError: fewer than two points, or a distance that is not finite and > 0.
    """
    points_scan = np.asarray(points_scan, float)
    if points_scan.ndim != 2 or points_scan.shape[1] != 3 or len(points_scan) < 2:
        raise ValueError(f"side_view needs (N >= 2, 3) points; got shape {points_scan.shape}")
    if not (math.isfinite(distance) and distance > 0):
        raise ValueError(f"side_view distance must be finite and > 0 [m]; got {distance!r}")
    T = camera_pose(points_scan, azimuth, distance)
    points_cam = (points_scan - T[:3, 3]) @ T[:3, :3]
    ahead = np.flatnonzero(points_cam[:, 2] > 1e-6)
    ab = points_cam[ahead, :2] / points_cam[ahead, 2:3]
    half = np.array(D435_SIZE, float) / (2.0 * D435_FX)  # the image's half extent [-]
    seen = ahead[np.all(np.abs(ab) <= half, axis=1)]
    if len(seen) == 0:
        return SideView(np.zeros((0, 3)), seen, T, float(azimuth))
    spacing = float(np.median(cKDTree(points_scan).query(points_scan, k=2)[0][:, 1]))
    z = points_cam[seen, 2]
    cell = CELL_SPACINGS * spacing / float(np.median(z))
    ij = np.floor(points_cam[seen, :2] / points_cam[seen, 2:3] / cell).astype(np.int64)
    ij -= ij.min(axis=0)
    key = ij[:, 1] * (int(ij[:, 0].max()) + 1) + ij[:, 0]
    nearest = np.full(int(key.max()) + 1, np.inf)
    np.minimum.at(nearest, key, z)
    visible = seen[z <= nearest[key] + SURFACE_SPACINGS * spacing]
    return SideView(points_cam[visible], visible, T, float(azimuth))
