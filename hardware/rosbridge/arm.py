"""The Kinova j2n6s300 through kinova-ros over rosbridge: joint states in, joint trajectories out.

Trajectories are streamed, not sent whole: every control period the driver sends the next
`horizon` seconds of the path, so if the link drops the arm's own trajectory controller runs
out of path within a horizon and holds. Losing the link (or the joint states going stale)
mid-trajectory ends `follow` at once; the driver then waits for roslibpy's reconnection and
calls the driver's stop service. Kinematics are Pinocchio's on the shared MJCF.

This driver reads no estimate of the force at the tool (the joint-state stream it subscribes to
carries none) and does not watch for contact, so its results carry no
`FollowResult.contact_force` (None): the sequencer then backs out without an escape.
"""

from __future__ import annotations

import time
from types import TracebackType

import numpy as np

from control.interfaces import FollowResult, JointTrajectory
from control.robot.poses import arm_pose
from hardware.errors import DeviceError
from hardware.rosbridge import messages
from hardware.rosbridge.connection import RosbridgeConnection
from hardware.rosbridge.topics import TYPES, RosTopics

JOINT_NAMES = [f"j2n6s300_joint_{i}" for i in range(1, 7)]
DEVICE = "Kinova j2n6s300 arm"


class KinovaArm:
    """`control.interfaces.Arm` over rosbridge.

    Args:
        connection: the checked rosbridge connection.
        topics: ROS names.
        period: streaming period [s]. horizon: path sent ahead each period [s].
        stale_after: joint states older than this mean the link is gone [s].
        goal_tolerance: largest joint error accepted at the end [rad].
    """

    def __init__(self, connection: RosbridgeConnection, topics: RosTopics | None = None,
                 period: float = 0.02, horizon: float = 0.2, stale_after: float = 0.25,
                 goal_tolerance: float = 0.02) -> None:
        self.connection, self.topics = connection, topics or RosTopics()
        self.period, self.horizon, self.stale_after = period, horizon, stale_after
        self.goal_tolerance = goal_tolerance
        self._state = connection.subscribe(self.topics.joint_states, TYPES["joint_states"], DEVICE)
        self._command = connection.publisher(self.topics.joint_command, TYPES["joint_command"])
        self._kinematics = None
        self._halted = False

    @property
    def kinematics(self):
        """Forward kinematics of the tool flange (Pinocchio on the arm's MJCF), built once."""
        if self._kinematics is None:
            from hardware.kinematics import ArmKinematics

            self._kinematics = ArmKinematics.from_mjcf()
        return self._kinematics

    def __enter__(self) -> KinovaArm:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.stop()

    def joint_positions(self) -> np.ndarray:
        """Returns (6,) the latest measured joint angles [rad]."""
        assert self._state.message is not None  # the connection check waited for one
        return messages.joint_positions(self._state.message, JOINT_NAMES)

    def named_pose(self, name: str) -> np.ndarray:
        """Returns a named pose of the arm asset's keyframes [rad]."""
        return arm_pose(name)

    def _link_alive(self) -> bool:
        return (self.connection.connected
                and time.monotonic() - self._state.stamp < self.stale_after)

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        """Streams `trajectory`; blocks until the end, a stop, or a lost link (then stops)."""
        gap = float(np.max(np.abs(self.joint_positions() - trajectory.positions[0])))
        if gap > 0.05:
            return FollowResult(False, gap, self.joint_positions(),
                                f"trajectory starts {gap:.3f} rad from the arm")
        if self._halted:
            self.connection.call(self.topics.arm_start, TYPES["arm_start"], 2.0)
            self._halted = False
        start, worst = time.monotonic(), 0.0
        while True:
            t = time.monotonic() - start
            if not self._link_alive():
                self.stop()
                return FollowResult(False, worst, self.joint_positions(),
                                    f"rosbridge link to the arm lost at t={t:.2f} s; stopped")
            if self._halted:
                return FollowResult(False, worst, self.joint_positions(), "stopped")
            reference = _at(trajectory, t - self.period)[0][0]
            worst = max(worst, float(np.max(np.abs(self.joint_positions() - reference))))
            ended = t > trajectory.duration
            if t > trajectory.duration + 1.0 or (ended and self._at_goal(trajectory)):
                break
            self._send(trajectory, t)
            time.sleep(self.period)
        done = self._at_goal(trajectory)
        return FollowResult(done, worst, self.joint_positions(),
                            "" if done else "did not settle at the last waypoint")

    def velocity(self, qd: np.ndarray, duration: float) -> FollowResult:
        """Moves at joint speeds qd (6,) [rad/s] for `duration` [s]: a short streamed line."""
        q0 = self.joint_positions()
        qd = np.asarray(qd, dtype=float)
        line = JointTrajectory(np.array([0.0, duration]), np.stack([q0, q0 + qd * duration]),
                               np.stack([qd, qd]))
        return self.follow(line)

    def _at_goal(self, trajectory: JointTrajectory) -> bool:
        error = np.abs(self.joint_positions() - trajectory.positions[-1])
        return bool(error.max() <= self.goal_tolerance)

    def _send(self, trajectory: JointTrajectory, t: float) -> None:
        times = np.array([self.period, self.horizon])
        q, qd = _at(trajectory, t + times)
        self._command.publish(self.connection.message(
            messages.joint_trajectory(JOINT_NAMES, times, q, qd)))

    def stop(self) -> None:
        """Holds the current pose and calls the driver's stop service (after a reconnect).

        Raises:
            DeviceError: the link did not come back within the connection timeout.
        """
        self._halted = True
        if not self.connection.wait_connected(self.connection.timeout):
            raise DeviceError(f"{DEVICE}: rosbridge at {self.connection.url} lost and not back "
                              f"within {self.connection.timeout:g} s; the arm's controller "
                              "holds at its last streamed point")
        q = self.joint_positions()
        self._command.publish(self.connection.message(messages.joint_trajectory(
            JOINT_NAMES, np.array([self.period]), q[None], np.zeros((1, 6)))))
        self.connection.call(self.topics.arm_stop, TYPES["arm_stop"], 2.0)


def _at(trajectory: JointTrajectory, t) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities of the trajectory at time(s) t, held past its end."""
    t = np.clip(np.atleast_1d(np.asarray(t, float)) + trajectory.times[0], trajectory.times[0],
                trajectory.times[-1])
    q = np.column_stack([np.interp(t, trajectory.times, trajectory.positions[:, j])
                         for j in range(6)])
    qd = np.column_stack([np.interp(t, trajectory.times, trajectory.velocities[:, j])
                          for j in range(6)])
    qd[t >= trajectory.times[-1]] = 0.0
    return q, qd
