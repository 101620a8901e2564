"""Driver interfaces that the twin (`sim`) and the real robot (`hardware`) both implement.

`control` talks to drivers only through these Protocols. Every driver is a context manager:
entering connects (or, in the twin, binds to the physics), leaving stops motion and releases it.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass, field
from enum import Enum
from types import TracebackType
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from control.approach import ApproachPlanner


@dataclass(frozen=True)
class RGBDFrame:
    """One aligned capture of the wrist camera.

    Attributes:
        depth: (H, W) float32 depth along the optical axis [m]; 0 where there was no return.
        rgb: (H, W, 3) uint8 colour registered to the depth pixels, or None when not captured.
        K: (3, 3) pinhole intrinsics of the depth image [px].
        T_base_camera: (4, 4) pose of the depth optical frame (x right, y down, z forward) in the
            arm's `base_link` frame [m].
        stamp: capture time [s] (simulation time in the twin, wall clock on hardware).
    """

    depth: np.ndarray
    rgb: np.ndarray | None
    K: np.ndarray
    T_base_camera: np.ndarray
    stamp: float

    def __post_init__(self) -> None:
        if self.depth.ndim != 2:
            raise ValueError(f"depth must be (H, W), got shape {self.depth.shape}")
        if self.rgb is not None and self.rgb.shape != (*self.depth.shape, 3):
            raise ValueError(f"rgb must be {(*self.depth.shape, 3)}, got {self.rgb.shape}")
        if self.K.shape != (3, 3) or self.T_base_camera.shape != (4, 4):
            raise ValueError("K must be (3, 3) and T_base_camera (4, 4)")

    @property
    def shape(self) -> tuple[int, int]:
        """Image size as (height, width) [px]."""
        return (int(self.depth.shape[0]), int(self.depth.shape[1]))


@dataclass(frozen=True)
class JointTrajectory:
    """A time-parameterised joint-space path.

    Attributes:
        times: (T,) strictly increasing time stamps from 0 [s].
        positions: (T, 6) joint angles in Kinova's convention [rad].
        velocities: (T, 6) joint velocities [rad/s].
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.times)
        if n < 1 or self.positions.shape[0] != n or self.velocities.shape != self.positions.shape:
            raise ValueError(
                f"trajectory arrays disagree: times {self.times.shape}, positions "
                f"{self.positions.shape}, velocities {self.velocities.shape}"
            )
        if n > 1 and np.any(np.diff(self.times) <= 0):
            raise ValueError("trajectory times must be strictly increasing")
        if not (np.all(np.isfinite(self.positions)) and np.all(np.isfinite(self.velocities))):
            raise ValueError("trajectory contains NaN or inf")

    @property
    def duration(self) -> float:
        """Duration of the trajectory [s]."""
        return float(self.times[-1] - self.times[0])


# The reason of a motion an arm driver stopped because it felt contact (its joint torques or
# the force at the tool passed the driver's threshold) starts with this; the arm holds there.
ARM_CONTACT = "arm_contact"


@dataclass(frozen=True)
class FollowResult:
    """What an arm driver did with a trajectory.

    Attributes:
        completed: True when the arm reached the last waypoint without being stopped.
        max_tracking_error: largest joint-space deviation from the commanded path [rad].
        final_positions: (6,) joint angles at the end [rad].
        reason: empty on success, otherwise why the motion ended early; a contact fault
            starts with `ARM_CONTACT`.
        contact_force: (3,) with a contact fault, the force the contact put on the tool when
            the arm stopped, in the arm's base frame [N] (it points away from what the tool
            touched: the way out of it); None when the driver has no estimate of it, or the
            motion did not end on contact.
    """

    completed: bool
    max_tracking_error: float
    final_positions: np.ndarray
    reason: str = ""
    contact_force: np.ndarray | None = None

    @property
    def contact_fault(self) -> bool:
        """Whether the motion stopped because the arm felt contact."""
        return self.reason.startswith(ARM_CONTACT)


class EndEffectorState(str, Enum):  # noqa: UP042 (StrEnum needs Python 3.11)
    """States of the end-effector firmware's state machine."""

    DISARMED = "disarmed"
    ARMED = "armed"
    READY = "ready"
    CUTTING = "cutting"
    RESETTING = "resetting"
    STOPPED = "stopped"
    FAULT = "fault"
    PURGING = "purging"


@dataclass(frozen=True)
class EndEffectorStatus:
    """A status report from the end-effector controller.

    Attributes:
        state: the firmware's state.
        ready: True when a cut may be commanded now.
        detail: free text from the device (fault reason, pressure, servo angle).
    """

    state: EndEffectorState
    ready: bool
    detail: str = ""


@dataclass(frozen=True)
class Odometry:
    """Planar pose and twist of the mobile base in its odometry frame.

    Attributes:
        x, y: position [m]; yaw: heading [rad]; v: forward speed [m/s]; w: yaw rate [rad/s].
        stamp: time [s].
    """

    x: float
    y: float
    yaw: float
    v: float
    w: float
    stamp: float


@dataclass(frozen=True)
class GnssFix:
    """A GNSS position fix (WGS-84).

    Attributes:
        latitude, longitude: [deg]; altitude: [m]; horizontal_std: 1-sigma error [m]; stamp: [s].
    """

    latitude: float
    longitude: float
    altitude: float
    horizontal_std: float
    stamp: float


@dataclass(frozen=True)
class ImuReading:
    """One inertial measurement of the mobile base (as sensor_msgs/Imu), base_link axes.

    Attributes:
        angular_velocity: (3,) body rates [rad/s].
        linear_acceleration: (3,) specific force [m/s^2].
        orientation: (4,) w, x, y, z quaternion of base_link in the map frame (heading from
            the magnetometer: yaw from east, counter-clockwise).
        yaw_std: 1-sigma of the heading [rad].
        stamp: time [s].
    """

    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray
    orientation: np.ndarray
    yaw_std: float
    stamp: float

    @property
    def yaw(self) -> float:
        """Heading from the orientation [rad]."""
        w, x, y, z = self.orientation
        return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


@runtime_checkable
class Clock(Protocol):
    """Time as the code that waits sees it: simulated in the twin, the wall clock on hardware."""

    def now(self) -> float:
        """Returns the current time [s]."""
        ...

    def sleep(self, seconds: float) -> None:
        """Lets `seconds` pass (in the twin, the physics is stepped meanwhile)."""
        ...


@runtime_checkable
class Driver(Protocol):
    """A device connection usable as a context manager."""

    def __enter__(self) -> Driver: ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None: ...


@runtime_checkable
class Camera(Driver, Protocol):
    """The wrist RGB-D camera."""

    def capture(self, with_rgb: bool = True) -> RGBDFrame:
        """Returns one aligned depth (and optionally colour) frame."""
        ...


@runtime_checkable
class Arm(Driver, Protocol):
    """The 6-DOF arm."""

    def joint_positions(self) -> np.ndarray:
        """Returns (6,) measured joint angles [rad]."""
        ...

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        """Executes a trajectory and blocks until it ends or is stopped."""
        ...

    def velocity(self, qd: np.ndarray, duration: float) -> FollowResult:
        """Moves at joint speeds qd (6,) [rad/s] for `duration` [s], then holds; blocks.

        The short, repeated command of a closed loop (visual servoing): no settling wait at
        the end, so the next command follows at once.
        """
        ...

    def stop(self) -> None:
        """Stops motion immediately and holds the current pose."""
        ...

    def named_pose(self, name: str) -> np.ndarray:
        """Returns (6,) joint angles of a named pose such as 'home' [rad]."""
        ...


@runtime_checkable
class EndEffector(Driver, Protocol):
    """A leaf-cutting end-effector behind its microcontroller."""

    def status(self) -> EndEffectorStatus:
        """Returns the current state as reported by the controller."""
        ...

    def arm(self) -> EndEffectorStatus:
        """Arms the cutter (safety interlock off)."""
        ...

    def disarm(self) -> EndEffectorStatus:
        """Disarms the cutter."""
        ...

    def cut(self) -> EndEffectorStatus:
        """Fires one cut; refused unless ready."""
        ...

    def stop(self) -> EndEffectorStatus:
        """Forces the safe stop state."""
        ...

    def purge(self) -> EndEffectorStatus:
        """Clears the retained leaves from the tool (refused where the tool cannot)."""
        ...


@runtime_checkable
class Base(Driver, Protocol):
    """The mobile base."""

    def command_velocity(self, v: float, w: float) -> tuple[float, float]:
        """Commands speed v [m/s] and yaw rate w [rad/s]; returns what was sent (clipped)."""
        ...

    def odometry(self) -> Odometry:
        """Returns the latest odometry."""
        ...

    def stop(self) -> None:
        """Brakes to standstill."""
        ...


@runtime_checkable
class Imu(Driver, Protocol):
    """The base's inertial measurement unit."""

    def reading(self) -> ImuReading | None:
        """Returns the latest measurement, or None before the first."""
        ...


@runtime_checkable
class Gnss(Driver, Protocol):
    """A GNSS receiver."""

    def fix(self) -> GnssFix | None:
        """Returns the latest fix, or None when there is none."""
        ...


__all__ = [
    "ARM_CONTACT",
    "Arm",
    "Base",
    "Camera",
    "Clock",
    "Driver",
    "EndEffector",
    "EndEffectorState",
    "EndEffectorStatus",
    "FollowResult",
    "Gnss",
    "GnssFix",
    "Imu",
    "ImuReading",
    "JointTrajectory",
    "Odometry",
    "RGBDFrame",
]


Detector = Callable[[np.ndarray, np.ndarray | None], list]
"""A leaf detector bound to its settings: `detect(points_cam, colors)` -> detections."""


@dataclass
class Rig:
    """Everything a run is handed: the drivers behind these Protocols, the detector, the planner.

    The twin's rig is built by `sim.drivers.twin_rig`, the robot's by
    `hardware.drivers.hardware_rig`; `leaftwin.rig` chooses between them. Entering the rig
    enters every driver; leaving it (also on Ctrl-C or a driver error) stops the arm, the base
    and the cutter first.

    Attributes:
        camera, arm, end_effector: the wrist camera, the arm and the cutter.
        clock: simulated time in the twin, the wall clock on hardware.
        detect: the leaf detector, `detect(points_cam, colors)`.
        planner: the approach planner (`control.approach.ApproachPlanner`) on the robot's own
            planning model, built once per run by `control.robot.planning.build_planner`.
        base, gnss, imu: the mobile base's drivers; None where a run keeps the base parked
            and needs none of them (their per-step hooks then never run in the twin).
        truth: the twin's scene, for the benchmark that scores from its ground truth (None on
            hardware); the sequencer and the planner never read it.
        close: releases what the rig holds beyond its drivers (the rosbridge link).
    """

    camera: Camera
    arm: Arm
    end_effector: EndEffector
    clock: Clock
    detect: Detector
    planner: ApproachPlanner
    base: Base | None = None
    gnss: Gnss | None = None
    imu: Imu | None = None
    truth: Any = None
    close: Callable[[], None] | None = None
    _stack: ExitStack = field(default_factory=ExitStack, init=False, repr=False)

    def __enter__(self) -> Rig:
        if self.close is not None:
            self._stack.callback(self.close)
        for driver in self.drivers():
            self._stack.enter_context(driver)
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            self.stop()
        finally:
            self._stack.close()

    def drivers(self) -> list[Driver]:
        """The rig's drivers, in the order they are entered."""
        found = (self.camera, self.arm, self.end_effector, self.base, self.gnss, self.imu)
        return [d for d in found if d is not None]

    def stop(self) -> None:
        """Stops the arm, the base and the cutter, each even if another one fails."""
        errors = []
        stops = [self.arm.stop, self.end_effector.stop]
        if self.base is not None:
            stops.insert(1, self.base.stop)
        for stop in stops:
            try:
                stop()
            except Exception as error:  # noqa: BLE001 (every device must get its stop)
                errors.append(error)
        if errors:
            raise errors[0]


def leaf_detector(config: Any = None) -> Detector:
    """The point-cloud leaf detector bound to `config` (a `perception.leaf.DetectorConfig`)."""
    import functools

    from perception.leaf import detect_leaves

    return functools.partial(detect_leaves, config=config)
