"""Fake drivers behind the control.interfaces Protocols, for the sequencer's tests.

Each fake records the calls it got; the clock is advanced only by sleeps and motions, so every
run is deterministic. Hooks let a test act at a chosen moment (an operator signal mid-motion).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import mujoco
import numpy as np
from planning_helpers import Q_FINAL, leaf_at

from control.geometry import site_pose
from control.interfaces import (
    EndEffectorState,
    EndEffectorStatus,
    FollowResult,
    JointTrajectory,
    RGBDFrame,
)
from perception.leaf.types import LeafDetection


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.t += seconds


class FakeCamera:
    """Frames with a patch of valid depth; `failures` first captures fail (OSError or empty).

    The frames' camera pose is the base frame, or with `pose` whatever it returns (a camera
    on the tool: `ToolCamera`).
    """

    def __init__(self, clock: FakeClock, failures: int = 0, empty: bool = False,
                 pose: Callable[[], np.ndarray] | None = None) -> None:
        self.clock, self.failures, self.empty, self.captures = clock, failures, empty, 0
        self.pose = pose
        self.last: RGBDFrame | None = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def capture(self, with_rgb: bool = True) -> RGBDFrame:
        self.captures += 1
        depth = np.zeros((60, 80), np.float32)
        if self.captures > self.failures:
            depth[10:50, 10:70] = 0.3
        elif not self.empty:
            raise OSError("camera unplugged")
        K = np.array([[60.0, 0, 40], [0, 60.0, 30], [0, 0, 1]])
        T = np.eye(4) if self.pose is None else self.pose()
        self.last = RGBDFrame(depth, None, K, T, self.clock.now())
        return self.last


# The camera on a test tool: 5 cm above the opening, 2 cm behind it, looking 45 deg down its axis.
T_OPENING_CAMERA = np.eye(4)
T_OPENING_CAMERA[:3, 0] = [1.0, 0.0, 0.0]  # image right: the opening's long side
T_OPENING_CAMERA[:3, 2] = [0.0, -np.sqrt(0.5), np.sqrt(0.5)]  # forward and down
T_OPENING_CAMERA[:3, 1] = np.cross(T_OPENING_CAMERA[:3, 2], T_OPENING_CAMERA[:3, 0])
T_OPENING_CAMERA[:3, 3] = [0.0, 0.05, -0.02]


class ToolCamera:
    """`T_base_camera` of a camera fixed on the tool: the opening's pose at the arm's angles."""

    def __init__(self, planner, arm: FakeArm) -> None:
        self.planner, self.arm = planner, arm

    def __call__(self) -> np.ndarray:
        data = mujoco.MjData(self.planner.model)
        data.qpos[:] = self.arm.q
        mujoco.mj_kinematics(self.planner.model, data)
        return site_pose(data, self.planner.spec.opening_id) @ T_OPENING_CAMERA


class Scheduled:
    """A detector that sees `captures[k]` (leaves in the base frame) in the camera's k-th frame
    (the last list after), in that frame's camera frame."""

    def __init__(self, camera: FakeCamera, captures: list[list[LeafDetection]]) -> None:
        self.camera, self.captures = camera, captures

    def __call__(self, points, colors) -> list[LeafDetection]:
        assert self.camera.last is not None
        T = np.linalg.inv(self.camera.last.T_base_camera)
        seen = self.captures[min(self.camera.captures, len(self.captures)) - 1]
        return [in_frame(d, T) for d in seen]


def in_frame(detection: LeafDetection, T: np.ndarray) -> LeafDetection:
    """The detection moved by the (4, 4) transform T."""
    R, p = T[:3, :3], T[:3, 3]
    return dataclasses.replace(detection, position=R @ detection.position + p,
                               rotation=R @ detection.rotation, stem=R @ detection.stem + p,
                               tip=R @ detection.tip + p,
                               points=np.asarray(detection.points).reshape(-1, 3) @ R.T + p)


CONTACT = "arm_contact: 26.3 N at the tool (limit 20.0 N)"  # the twin's driver's words


class FakeArm:
    """Jumps to each trajectory's end, taking its duration; `fail_on` follows fail.

    With `contact`, the follows for which it returns True (given the follow's number) stop
    half-way with a contact fault, as the arm's contact monitor stops them. `gaps` holds each
    trajectory's start distance from the arm [rad].
    """

    def __init__(self, clock: FakeClock, q0: np.ndarray, fail_on: tuple[int, ...] = ()) -> None:
        self.clock, self.q, self.fail_on = clock, np.array(q0, float), fail_on
        self.follows: list[JointTrajectory] = []
        self.speeds: list[tuple[np.ndarray, float]] = []
        self.stops = 0
        self.during_follow: Callable[[int], None] | None = None
        self.contact: Callable[[int], bool] | None = None
        self.gaps: list[float] = []
        self._stopped = False

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def joint_positions(self) -> np.ndarray:
        return self.q.copy()

    def named_pose(self, name: str) -> np.ndarray:
        return self.q.copy()

    def stop(self) -> None:
        self.stops += 1
        self._stopped = True

    def velocity(self, qd: np.ndarray, duration: float) -> FollowResult:
        self.speeds.append((np.array(qd, float), duration))
        self.clock.sleep(duration)
        self.q = self.q + np.asarray(qd, float) * duration
        return FollowResult(True, 0.0, self.q.copy())

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        self.follows.append(trajectory)
        self.gaps.append(float(np.max(np.abs(trajectory.positions[0] - self.q))))
        index, self._stopped = len(self.follows), False
        if self.during_follow is not None:
            self.during_follow(index)
        if self._stopped:
            return FollowResult(False, 0.0, self.q.copy(), "stopped")
        if self.contact is not None and self.contact(index):
            self.clock.sleep(0.5 * trajectory.duration)
            self.q = trajectory.positions[len(trajectory.times) // 2].copy()
            return FollowResult(False, 0.001, self.q.copy(), CONTACT)
        if index in self.fail_on:
            self.clock.sleep(0.5 * trajectory.duration)
            self.q = trajectory.positions[len(trajectory.times) // 2].copy()
            return FollowResult(False, 0.2, self.q.copy(), "tracking error 0.2 rad")
        self.clock.sleep(trajectory.duration)
        self.q = trajectory.positions[-1].copy()
        return FollowResult(True, 0.001, self.q.copy())


class WedgeArm(FakeArm):
    """A tool wedged on a twig: from the follow `wedge` picks, contact with a measured force.

    The follow `wedge` returns True for (given its number) stops half-way on contact, as
    `FakeArm`'s do; from then on the tool is wedged: every follow stops where it starts with a
    contact fault that reports `force_base` (3,) [N], the twig's push on the tool in the base
    frame, until a follow's first `free_after` [m] of the opening's way go along that force
    (within `FREE_CONE` of it): the tool slips off the twig that way, and only that way. The
    opening's positions come from the planner's model.
    """

    FREE_CONE = np.radians(30.0)

    def __init__(self, clock: FakeClock, q0: np.ndarray, planner, force_base: np.ndarray,
                 free_after: float = 0.01) -> None:
        super().__init__(clock, q0)
        self.planner, self.free_after = planner, free_after
        self.force_base = np.asarray(force_base, dtype=float)
        self.wedge: Callable[[int], bool] = lambda index: False
        self.wedged = False
        self.escapes: list[int] = []  # the follows that moved the opening free
        self._data = mujoco.MjData(planner.model)

    def opening(self, q: np.ndarray) -> np.ndarray:
        """(3,) the opening's position at joint angles q, base frame [m]."""
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self.planner.model, self._data)
        return site_pose(self._data, self.planner.spec.opening_id)[:3, 3]

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        if not self.wedged:
            self.contact = self.wedge
            result = super().follow(trajectory)
            self.wedged = result.contact_fault
            return result
        self.follows.append(trajectory)
        self.gaps.append(float(np.max(np.abs(trajectory.positions[0] - self.q))))
        if not self._frees(trajectory.positions):
            self.clock.sleep(0.1)
            return FollowResult(False, 0.001, self.q.copy(), CONTACT, self.force_base.copy())
        self.wedged = False
        self.escapes.append(len(self.follows))
        self.clock.sleep(trajectory.duration)
        self.q = trajectory.positions[-1].copy()
        return FollowResult(True, 0.001, self.q.copy())

    def _frees(self, positions: np.ndarray) -> bool:
        """Whether the opening's first `free_after` along `positions` (T, 6) go the push's way."""
        p0 = self.opening(positions[0])
        for q in positions[1:]:
            move = self.opening(q) - p0
            distance = float(np.linalg.norm(move))
            if distance >= self.free_after:
                push = self.force_base / np.linalg.norm(self.force_base)
                return float(move @ push) >= np.cos(self.FREE_CONE) * distance
        return False


class FakeEndEffector:
    """A cutter: armed -> ready; a cut strokes for `stroke` s, then resets for `reset` s.

    Modes: 'ok', 'never_ready' (arming does nothing), 'refuse' (cut refused), 'stall' (the
    stroke ends in FAULT), 'link' (cut raises OSError).
    """

    def __init__(self, clock: FakeClock, mode: str = "ok", stroke: float = 0.1,
                 reset: float = 0.2) -> None:
        self.clock, self.mode, self.stroke, self.reset = clock, mode, stroke, reset
        self.state, self.since, self.calls = EndEffectorState.DISARMED, 0.0, []

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def status(self) -> EndEffectorStatus:
        elapsed = self.clock.now() - self.since
        if self.state is EndEffectorState.CUTTING and elapsed >= self.stroke:
            stalled = self.mode == "stall"
            self._set(EndEffectorState.FAULT if stalled else EndEffectorState.RESETTING)
            if stalled:
                self.mode = "ok"  # a re-arm clears the fault
        elif self.state is EndEffectorState.RESETTING and elapsed >= self.reset:
            self._set(EndEffectorState.READY)
        return EndEffectorStatus(self.state, self.state is EndEffectorState.READY, self.mode)

    def arm(self) -> EndEffectorStatus:
        self.calls.append("arm")
        if self.mode != "never_ready":
            self._set(EndEffectorState.READY)
        return self.status()

    def disarm(self) -> EndEffectorStatus:
        self.calls.append("disarm")
        self._set(EndEffectorState.DISARMED)
        return self.status()

    def cut(self) -> EndEffectorStatus:
        self.calls.append("cut")
        if self.mode == "link":
            raise OSError("serial link lost")
        if self.mode == "refuse" or self.state is not EndEffectorState.READY:
            return EndEffectorStatus(self.state, False, "cut refused")
        self._set(EndEffectorState.CUTTING)
        return self.status()

    def purge(self) -> EndEffectorStatus:
        self.calls.append("purge")
        return self.status()

    def stop(self) -> EndEffectorStatus:
        self.calls.append("stop")
        self._set(EndEffectorState.STOPPED)
        return self.status()

    def _set(self, state: EndEffectorState) -> None:
        self.state, self.since = state, self.clock.now()


def detection_of(leaf) -> LeafDetection:
    """A detection at a leaf target's pose (camera frame = base frame in these tests)."""
    return LeafDetection(position=leaf.center, rotation=leaf.R,
                         dimensions=(leaf.length, leaf.width, 0.002), stem=leaf.blade_base,
                         tip=leaf.tip, n_points=200)


def sure(detection: LeafDetection, shift=(0.0, 0.0, 0.0)) -> LeafDetection:
    """The detection with a resolved stem end, moved by `shift` [m]."""
    shift = np.asarray(shift, float)
    return dataclasses.replace(detection, position=detection.position + shift,
                               stem=detection.stem + shift, tip=detection.tip + shift,
                               score=1.0)


def reachable_detection(planning) -> LeafDetection:
    model, spec = planning
    return detection_of(leaf_at(model, spec, Q_FINAL))


def far_detection() -> LeafDetection:
    """A leaf 5 m away: outside the arm's workspace."""
    R = np.eye(3)
    center = np.array([5.0, 0.0, 0.5])
    return LeafDetection(position=center, rotation=R, dimensions=(0.1, 0.05, 0.002),
                         stem=center - [0.05, 0, 0], tip=center + [0.05, 0, 0], n_points=200)


def buried_detection(planning) -> LeafDetection:
    """A leaf in the workspace whose approach collides with the robot: no plan."""
    model, spec = planning
    q = Q_FINAL.copy()
    q[2] -= 1.0  # elbow folded down: the tool ends against the arm's own links
    return detection_of(leaf_at(model, spec, q))
