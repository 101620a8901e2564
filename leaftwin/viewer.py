"""Rerun logging of bench trials, at the edge: the viewer follows a run as a sequencer observer.

On a timeline of simulated time (`sim_time`, with the trial as `trial`), per trial under
`trial_N/`: the wrist camera's colour and depth images with its intrinsics and pose, the point
cloud coloured by detected leaf (grey: not a leaf), each leaf's box and frame labelled with its
queue order and outcome, the wood the planner plans around after each capture (its capsules
in the arm's base frame, under `world/base/wood`), the planned and the executed paths of the
end-effector's opening, the robot's arm-base pose and joint angles over time, the sequencer's
state changes with their reasons, and the cut events with their outcomes. `leaftwin bench
--rerun` spawns the viewer; `--rerun-save FILE.rrd` writes a recording (`rerun FILE.rrd`
opens it).
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from control.geometry import site_pose
from control.sequencer import CaptureRecord, LeafAttempt, Observer, Transition

LOG_PERIOD_S = 0.05  # robot pose and opening position logged every 50 ms of simulated time


def _rerun() -> Any:
    try:
        import rerun
    except ImportError:
        raise ValueError("--rerun needs the Rerun SDK: pip install 'rerun-sdk>=0.23'") from None
    return rerun


def _quaternions_xyzw(rotations: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rotations).as_quat()


def _z_to_xyzw(axis: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w) turning +z onto each row of `axis` (N, 3)."""
    from scipy.spatial.transform import Rotation

    z = np.array([0.0, 0.0, 1.0])
    unit = np.where(lengths[:, None] > 1e-12, axis / np.maximum(lengths, 1e-12)[:, None], z)
    turn = np.cross(z, unit)
    sin, cos = np.linalg.norm(turn, axis=1), unit @ z
    angle = np.arctan2(sin, cos)
    about = np.where(sin[:, None] > 1e-12, turn / np.maximum(sin, 1e-12)[:, None],
                     np.array([1.0, 0.0, 0.0]))  # parallel: any axis across z (0 or pi)
    return Rotation.from_rotvec(about * angle[:, None]).as_quat()


class RerunViewer(Observer):
    """Logs bench trials to Rerun: spawns the viewer, or saves a recording to `save`."""

    def __init__(self, spawn: bool = False, save: Path | None = None) -> None:
        self.spawn, self.save = spawn, save
        self.rr: Any = None
        self.rec: Any = None
        self.scene: Any = None
        self.planner: Any = None
        self.prefix = "trial_0"
        self._path: list[np.ndarray] = []
        self._next_log = 0.0

    def __enter__(self) -> RerunViewer:
        self.rr = _rerun()
        self.rec = self.rr.RecordingStream("leaftwin_bench")
        if self.save is not None:
            self.rec.save(str(self.save))
        elif self.spawn:
            self.rec.spawn()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.rec.flush()
        self.rec.disconnect()

    # ---- the trial and its clock ----------------------------------------------------------

    def start_trial(self, index: int, scene: Any, planner: Any) -> None:
        """Binds to a trial's twin: its clock, robot and opening are logged as it steps."""
        self.scene, self.planner, self.prefix = scene, planner, f"trial_{index}"
        self._trial, self._path, self._next_log = index, [], 0.0
        self._opening = scene.model.site(scene.names.opening_site).id
        self._cutter = scene.model.site(scene.names.cutter_site).id
        scene.world.add_hook(after=self._tick)
        self._time()
        self._log("world", self.rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    def _time(self) -> None:
        self.rec.set_time("trial", sequence=self._trial)
        self.rec.set_time("sim_time", duration=self.scene.world.time)

    def _log(self, path: str, archetype: Any, static: bool = False) -> None:
        self.rec.log(f"{self.prefix}/{path}", archetype, static=static)

    def _tick(self, world: Any) -> None:
        """Every LOG_PERIOD_S: the arm base's pose, joint angles and the opening's position."""
        if world.time + 1e-9 < self._next_log:
            return
        self._next_log = world.time + LOG_PERIOD_S
        self._time()
        data = world.data
        self._path.append(data.site_xpos[self._opening].copy())
        T = self.scene.T_world_base()
        self._log("world/base", self.rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]))
        for i, q in enumerate(data.qpos[self.scene.arm_qpos_index], start=1):
            self._log(f"robot/joint_{i}", self.rr.Scalars(float(q)))

    # ---- sequencer events -----------------------------------------------------------------

    def on_transition(self, transition: Transition) -> None:
        """The sequencer's state, with the reason of the change."""
        self._time()
        leaf = f" [leaf {transition.leaf}]" if transition.leaf >= 0 else ""
        self._log("sequencer", self.rr.TextLog(
            f"{transition.source.value} -> {transition.target.value}{leaf}: {transition.reason}"))

    def on_capture(self, capture: CaptureRecord, queue: list[LeafAttempt]) -> None:
        """Images, the cloud by detected leaf, the leaf boxes and frames."""
        rr, frame = self.rr, capture.frame
        self._time()
        T = self.scene.T_world_base() @ frame.T_base_camera
        camera = f"world/capture_{capture.index}/camera"
        h, w = frame.shape
        self._log(camera, rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]))
        self._log(camera, rr.Pinhole(image_from_camera=frame.K, resolution=[w, h],
                                     camera_xyz=rr.ViewCoordinates.RDF))
        if frame.rgb is not None:
            self._log(f"{camera}/rgb", rr.Image(frame.rgb))
        self._log(f"{camera}/depth", rr.DepthImage(frame.depth, meter=1.0))
        self._log_cloud(camera, frame, queue)
        self._log_leaves(camera, queue)
        self._log_wood(capture)

    def _log_wood(self, capture: CaptureRecord) -> None:
        """The capture's wood as capsules in the arm's base frame (cleared when it has none)."""
        rr = self.rr
        capsules = [c for c in capture.wood if hasattr(c, "p_from")]
        if not capsules:
            self._log("world/base/wood", rr.Clear(recursive=False))
            return
        start = np.array([c.p_from for c in capsules], dtype=float)
        axis = np.array([c.p_to for c in capsules], dtype=float) - start
        lengths = np.linalg.norm(axis, axis=1)
        self._log("world/base/wood", rr.Capsules3D(
            lengths=lengths, radii=[c.radius for c in capsules], translations=start,
            quaternions=[rr.Quaternion(xyzw=q) for q in _z_to_xyzw(axis, lengths)],
            colors=[(140, 90, 45)] * len(capsules), labels=[c.name for c in capsules]))

    def _log_cloud(self, camera: str, frame: Any, queue: list[LeafAttempt]) -> None:
        """The whole cloud in grey (every 4th point), each detected leaf's points in its colour."""
        from perception.leaf.readers.clouds import depth_to_cloud

        cloud, _ = depth_to_cloud(frame.depth, None, frame.K)
        self._log(f"{camera}/cloud", self.rr.Points3D(cloud[::4], colors=(150, 150, 150),
                                                      radii=0.001))
        points = [a.detection.points for a in queue if len(a.detection.points)]
        if not points:
            return
        colours = np.concatenate([np.tile(_colour(a.order), (len(a.detection.points), 1))
                                  for a in queue if len(a.detection.points)])
        self._log(f"{camera}/leaf_points", self.rr.Points3D(np.concatenate(points),
                                                            colors=colours, radii=0.0015))

    def _log_leaves(self, camera: str, queue: list[LeafAttempt]) -> None:
        rr = self.rr
        if not queue:
            return
        centers = np.array([a.detection.position for a in queue])
        rotations = np.array([a.detection.rotation for a in queue])
        sizes = np.array([a.detection.dimensions for a in queue])
        labels = [f"{a.order}" + ("" if a.candidate else " (not candidate)") for a in queue]
        self._log(f"{camera}/leaves", rr.Boxes3D(
            centers=centers, half_sizes=0.5 * sizes,
            quaternions=[rr.Quaternion(xyzw=q) for q in _quaternions_xyzw(rotations)],
            colors=[_colour(a.order) for a in queue], labels=labels))
        axes = np.concatenate([rotations[:, :, k] * 0.03 for k in range(3)])
        self._log(f"{camera}/leaf_frames", rr.Arrows3D(
            origins=np.tile(centers, (3, 1)), vectors=axes,
            colors=[(230, 40, 40)] * len(queue) + [(40, 200, 40)] * len(queue)
            + [(40, 80, 230)] * len(queue)))

    def on_plan(self, attempt: LeafAttempt) -> None:
        """The planned path of the opening (arm base frame)."""
        from control.approach.workspace import opening_fk

        plan = attempt.plan
        if plan is None or plan.trajectory is None:
            return
        self._time()
        p_open, _ = opening_fk(self.planner.model, self.planner.spec, plan.trajectory.positions)
        self._log(f"world/base/planned/leaf_{attempt.capture}_{attempt.order}",
                  self.rr.LineStrips3D([p_open], colors=[(255, 221, 0)],
                                       labels=[f"plan {attempt.order}"]))

    def on_motion(self, attempt: LeafAttempt | None, phase: str, trajectory: Any,
                  result: Any) -> None:
        """The executed path of the opening during that motion (world frame)."""
        self._time()
        path, self._path = self._path, [self.scene.data.site_xpos[self._opening].copy()]
        if len(path) < 2:
            return
        name = "start" if attempt is None else f"leaf_{attempt.capture}_{attempt.order}"
        self._log(f"world/executed/{name}/{phase}", self.rr.LineStrips3D(
            [np.array(path)], colors=[(0, 200, 255)], labels=[f"{phase}: {result.reason or 'ok'}"]))

    def on_cut(self, attempt: LeafAttempt, status: Any) -> None:
        """A cut event at the cutter's position, with its outcome."""
        self._time()
        T = site_pose(self.scene.data, self._cutter)
        label = f"leaf {attempt.order}: {attempt.outcome.value}"
        self._log("world/cuts", self.rr.Points3D([T[:3, 3]], radii=0.006,
                                                 colors=[(255, 60, 60)], labels=[label]))
        self._log("events", self.rr.TextLog(f"cut {label}: {attempt.detail}"))

    def on_attempt(self, attempt: LeafAttempt) -> None:
        """The leaf's final outcome."""
        self._time()
        self._log("events", self.rr.TextLog(
            f"leaf {attempt.order} of capture {attempt.capture}: {attempt.outcome.value} "
            f"({attempt.detail})"))


def _colour(order: int) -> tuple[int, int, int]:
    """A distinct colour per queue position (golden-angle hues)."""
    import colorsys

    r, g, b = colorsys.hsv_to_rgb((order * 0.618034) % 1.0, 0.75, 0.95)
    return int(255 * r), int(255 * g), int(255 * b)
