"""Recorded data for the detectors: PLY/PCD clouds (Open3D) and RealSense .bag recordings.

Bags are played back with pyrealsense2 (imported here only), not in real time, with depth
aligned to colour, so each frame is an aligned RGB-D image as the classical detector wants and
deprojects to the cloud the point-cloud detector wants.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

CLOUD_SUFFIXES = (".ply", ".pcd")
BAG_SUFFIXES = (".bag", ".db3")  # ROS 1 bags; librealsense 2.56+ records rosbag2 .db3


@dataclass(frozen=True)
class RecordedFrame:
    """One aligned RGB-D frame from a recording.

    Attributes:
        depth: (H, W) float32 depth along the optical axis [m], 0 where none.
        rgb: (H, W, 3) uint8 colour registered to the depth pixels.
        K: (3, 3) intrinsics of the aligned images [px].
        stamp: the recording's timestamp [s].
    """

    depth: np.ndarray
    rgb: np.ndarray
    K: np.ndarray
    stamp: float


def depth_to_cloud(depth: np.ndarray, rgb: np.ndarray | None,
                   K: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Deprojects valid depth pixels (x right, y down, z forward).

    Args:
        depth: (H, W) depth [m]; <= 0 or non-finite pixels are skipped.
        rgb: (H, W, 3) uint8 registered colour, or None.
        K: (3, 3) intrinsics [px].

    Returns:
        points_cam (N, 3) [m] and their colours (N, 3) uint8 or None.
    """
    h, w = depth.shape
    flat = depth.reshape(-1)
    index = np.flatnonzero(np.isfinite(flat) & (flat > 0))
    z = flat[index].astype(np.float64)
    rows, cols = np.divmod(index, w)
    x, y = (cols - K[0, 2]) * z / K[0, 0], (rows - K[1, 2]) * z / K[1, 1]
    colors = rgb.reshape(-1, 3)[index] if rgb is not None else None
    return np.column_stack([x, y, z]), colors


def read_cloud(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Reads a PLY or PCD cloud in metres, camera frame.

    Returns:
        points (N, 3) [m] and colours (N, 3) uint8, or None when the file has none.

    Raises:
        FileNotFoundError: no such file.
        ValueError: an unsupported suffix, or a file Open3D cannot read.
    """
    path = Path(path)
    if path.suffix.lower() not in CLOUD_SUFFIXES:
        raise ValueError(f"{path.name}: clouds must be one of {', '.join(CLOUD_SUFFIXES)}")
    if not path.is_file():
        raise FileNotFoundError(path)
    import open3d as o3d

    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    cloud = o3d.io.read_point_cloud(str(path))  # type: ignore[arg-type]
    points = np.asarray(cloud.points, dtype=np.float64)
    if len(points) == 0 and path.stat().st_size > 0:
        raise ValueError(f"{path.name}: Open3D read no points (corrupt or not a cloud)")
    colors = None
    if cloud.has_colors():
        colors = np.rint(np.clip(np.asarray(cloud.colors), 0, 1) * 255).astype(np.uint8)
    return points, colors


def write_cloud(path: str | Path, points: np.ndarray, colors: np.ndarray | None = None) -> None:
    """Writes a PLY or PCD cloud (for hand-made test data and exports)."""
    import open3d as o3d

    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, float)))
    if colors is not None:
        cloud.colors = o3d.utility.Vector3dVector(np.asarray(colors, float) / 255.0)
    if not o3d.io.write_point_cloud(str(path), cloud):  # type: ignore[arg-type]
        raise ValueError(f"Open3D could not write {path}")


def _realsense():
    """pyrealsense2, or an ImportError naming the extra that installs it."""
    try:
        import pyrealsense2 as rs
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("reading .bag files needs pyrealsense2: pip install "
                          "'leaftwin[hardware]'") from error
    return rs


def _intrinsics(rs, frame) -> np.ndarray:
    """(3, 3) K of a pyrealsense2 video frame [px]."""
    intr = frame.profile.as_video_stream_profile().intrinsics
    return np.array([[intr.fx, 0.0, intr.ppx], [0.0, intr.fy, intr.ppy], [0.0, 0.0, 1.0]])


def read_bag(path: str | Path, max_frames: int | None = None,
             every: int = 1) -> Iterator[RecordedFrame]:
    """Plays a RealSense recording back, depth aligned to colour.

    Args:
        path: the .bag file.
        max_frames: stop after this many frames (None: the whole recording).
        every: keep one frame in `every`.

    Yields:
        Aligned frames in recording order.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(path)
    rs = _realsense()
    pipeline, config = rs.pipeline(), rs.config()
    config.enable_device_from_file(str(path), repeat_playback=False)
    profile = pipeline.start(config)
    try:
        profile.get_device().as_playback().set_real_time(False)
        scale = profile.get_device().first_depth_sensor().get_depth_scale()
        align = rs.align(rs.stream.color)
        kept = seen = 0
        while max_frames is None or kept < max_frames:
            ok, frames = pipeline.try_wait_for_frames(2000)
            if not ok:
                break
            seen += 1
            if (seen - 1) % every:
                continue
            aligned = align.process(frames)
            yield _frame(rs, aligned, scale)
            kept += 1
    finally:
        pipeline.stop()


def _frame(rs, aligned, scale: float) -> RecordedFrame:
    """An aligned frameset as depth [m], RGB and K."""
    depth_frame, color_frame = aligned.get_depth_frame(), aligned.get_color_frame()
    depth = np.asanyarray(depth_frame.get_data()).astype(np.float32) * scale
    color = np.asanyarray(color_frame.get_data())
    if color_frame.profile.format() == rs.format.bgr8:
        color = color[..., ::-1]
    return RecordedFrame(depth=depth, rgb=np.ascontiguousarray(color, dtype=np.uint8),
                         K=_intrinsics(rs, color_frame),
                         stamp=float(aligned.get_timestamp()) / 1000.0)
