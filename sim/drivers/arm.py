"""The twin's arm driver: follows joint trajectories with the arm's MuJoCo position actuators.

Its named poses are the project's one set, the arm asset's keyframes (`control.robot.poses`).
It advances the shared `World`, so everything else in the twin is simulated while it moves.
The actuators are limited to the j2n6s300's joint torques (the asset's `forcerange`). With a
contact monitor (`sim.drivers.contact`) it feels contact as the real arm's torque sensors do:
when the external torques or the force at the tool they imply pass the thresholds, the arm
stops where it is, holds there for `CONTACT_HOLD` while the contact relaxes (the servos stop
pushing, so the contact's own spring pushes the arm back off it; a contact that presses past
the thresholds while it holds, a bent twig springing back, moves the arm with it instead of
pressing harder against the held servos), and `follow` reports a
contact fault, a `FollowResult` whose reason starts with `control.interfaces.ARM_CONTACT`
('arm_contact: 23.4 N at the tool (limit 20.0 N)'), with the monitor's estimate of the force
on the tool at the stop in the arm's base frame (`FollowResult.contact_force`), the direction
a force-sensing arm gets free along.
"""

from __future__ import annotations

from collections.abc import Callable
from types import TracebackType

import numpy as np

from control.interfaces import FollowResult, JointTrajectory
from control.robot.poses import arm_pose
from sim.drivers.contact import ContactMonitor
from sim.world import World

DEFAULT_JOINTS = tuple(f"arm/joint_{i}" for i in range(1, 7))
CONTACT_HOLD = 0.1  # [s] held after a contact stop, a few periods of the joints' servo loops
# [s] a motion's first commands blend from the target the servos hold (bumpless transfer): the
# held target differs from the measured angles by the servo's steady-state error (gravity, a
# contact it relaxed from), and a command that jumped to the measured angles would move the arm
# by that error at once, back into what it stopped against.
BLEND_TIME = 0.1


class SimArm:
    """`control.interfaces.Arm` on MuJoCo position actuators; following a path steps the world."""

    def __init__(self, world: World, joint_names: tuple[str, ...] = DEFAULT_JOINTS,
                 actuator_names: tuple[str, ...] | None = None, settle_time: float = 0.3,
                 start_tolerance: float = 0.05,
                 before_motion: Callable[[np.ndarray, np.ndarray], object] | None = None,
                 contact_force: float | None = None, contact_site: str = "arm/ee/opening",
                 base_body: str | None = None) -> None:
        """Binds to the arm's joints and actuators by name.

        Args:
            world: the world the arm lives in; following a trajectory steps it.
            joint_names: the six arm joints.
            actuator_names: their position actuators (the joint names if None).
            settle_time: time held at the last waypoint after a trajectory [s].
            start_tolerance: largest accepted gap between the arm and a trajectory's start [rad].
            before_motion: called with the joints' qpos addresses (6,) and a trajectory's
                positions (T, 6) before the arm follows it (the twin hinges the leaves the
                tool can touch on the way: `sim.physics.install.CapturePhysics.hinge_along`).
            contact_force: the contact monitor's limit on the force at the tool [N]
                (`DriverConfig.contact_force`); None: no monitor, the arm pushes to its torque
                limits.
            contact_site: the site where the tool force is estimated (the tool's opening).
            base_body: the arm's base, whose frame a contact fault's force is given in (None:
                the body the first joint is mounted on).
        """
        self.world = world
        model, self.model, self.data = world.model, world.model, world.data
        joints = [model.joint(name) for name in joint_names]
        self.qpos_index = np.array([j.qposadr[0] for j in joints])
        self.dof_index = np.array([j.dofadr[0] for j in joints])
        actuators = [model.actuator(name).id for name in (actuator_names or joint_names)]
        self.ctrl_index = np.array(actuators)
        kp = model.actuator_gainprm[actuators, 0]
        kv = -model.actuator_biasprm[actuators, 2]
        # Velocity feed-forward through the position target cancels the actuator's and the
        # joint's viscous damping at the commanded speed, so the servo does not lag.
        self._feedforward = (kv + model.dof_damping[self.dof_index]) / kp
        self.settle_time, self.start_tolerance = settle_time, start_tolerance
        self.before_motion = before_motion
        self.contact = None if contact_force is None else ContactMonitor(
            model, self.dof_index, contact_site, contact_force,
            model.actuator_forcerange[actuators, 1])
        first = int(model.jnt_bodyid[joints[0].id])
        self._base_body = (int(model.body_parentid[first]) if base_body is None
                           else model.body(base_body).id)
        self._stopped = False
        self._velocity_target: np.ndarray | None = None

    def __enter__(self) -> SimArm:
        self._stopped = False
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.stop()

    def joint_positions(self) -> np.ndarray:
        """Returns (6,) joint angles [rad]."""
        return self.data.qpos[self.qpos_index].copy()

    def named_pose(self, name: str) -> np.ndarray:
        """Returns (6,) joint angles of a named pose ('home', 'survey', 'field_right', 'stow')."""
        return arm_pose(name)

    def stop(self) -> None:
        """Holds the current pose: position targets at the measured angles."""
        self._stopped, self._velocity_target = True, None
        self.data.ctrl[self.ctrl_index] = self.data.qpos[self.qpos_index]

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        """Steps the physics along `trajectory`, then settles; reports the tracking error."""
        gap = float(np.max(np.abs(self.joint_positions() - trajectory.positions[0])))
        if gap > self.start_tolerance:
            return FollowResult(False, gap, self.joint_positions(),
                                f"trajectory starts {gap:.3f} rad from the arm")
        self._stopped, self._velocity_target = False, None
        if self.before_motion is not None:
            self.before_motion(self.qpos_index, trajectory.positions)
        q_ref, qd_ref = self._references(trajectory)
        ctrl_ref = q_ref + self._feedforward * qd_ref  # (T, 6) every step's command, at once
        self._blend_from_held(ctrl_ref)
        measured = np.empty_like(q_ref)  # (T, 6) the joints after each step [rad]
        monitor = self.contact
        start = None if monitor is None else monitor.read(self.data)
        data, ctrl, qpos, step = self.data, self.ctrl_index, self.qpos_index, self.world.step
        for k in range(len(q_ref)):
            if self._stopped:
                return FollowResult(False, _worst(measured[:k], q_ref), self.joint_positions(),
                                    "stopped")
            data.ctrl[ctrl] = ctrl_ref[k]
            step()
            measured[k] = data.qpos[qpos]
            if monitor is None:
                continue
            reading = monitor.read(data)
            fault = monitor.fault(reading, start)
            if fault:
                self.stop()
                self._hold(monitor)
                return FollowResult(False, _worst(measured[: k + 1], q_ref),
                                    self.joint_positions(), fault, self._in_base(reading.force))
        return FollowResult(True, _worst(measured, q_ref), self.joint_positions())

    def _hold(self, monitor: ContactMonitor) -> None:
        """Holds where a contact stopped the arm for `CONTACT_HOLD`, giving way past the limit.

        The monitor reads on while the arm holds, as the arm's torque sensors do: while the
        contact presses past the thresholds (a bent twig springing back onto the stopped tool),
        the servos' targets follow the measured angles and speeds (the velocity feed-forward
        cancels their damping), so they neither push back nor brake and the arm moves with the
        contact; once it presses less, the arm holds where it has got to.
        """
        data, ctrl, qpos, dofs = self.data, self.ctrl_index, self.qpos_index, self.dof_index
        for _ in range(int(round(CONTACT_HOLD / self.model.opt.timestep))):
            self.world.step()
            if monitor.fault(monitor.read(data)):
                data.ctrl[ctrl] = data.qpos[qpos] + self._feedforward * data.qvel[dofs]

    def _in_base(self, force_world: np.ndarray) -> np.ndarray:
        """(3,) a world-frame force [N] in the arm's base frame."""
        R_world_base = self.data.xmat[self._base_body].reshape(3, 3)
        return R_world_base.T @ force_world

    def _blend_from_held(self, ctrl_ref: np.ndarray) -> None:
        """Shifts the first `BLEND_TIME` of commands (T, 6) so they start at the held target.

        The shift is the held target's offset from the first command, fading linearly to zero;
        a target farther than `start_tolerance` from it is no hold (nothing commanded yet).
        """
        offset = self.data.ctrl[self.ctrl_index] - ctrl_ref[0]
        if float(np.max(np.abs(offset))) > self.start_tolerance:
            return
        n = min(len(ctrl_ref), max(1, int(round(BLEND_TIME / self.model.opt.timestep))))
        fade = 1.0 - np.arange(n) / n  # (n,) 1 at the first step, towards 0
        ctrl_ref[:n] += fade[:, None] * offset

    def velocity(self, qd: np.ndarray, duration: float) -> FollowResult:
        """Steps the physics for `duration` [s] with targets moving at qd (6,) [rad/s].

        The targets start at the measured angles (or where the last such command left them,
        when the arm is near there); there is no settling wait at the end.
        """
        qd = np.asarray(qd, dtype=float)
        q0 = self.joint_positions()
        # Consecutive commands continue from the last target, so the position servo's
        # steady-state error (gravity) does not add up to a lag in the closed loop.
        last = self._velocity_target
        if last is not None and float(np.max(np.abs(q0 - last))) < self.start_tolerance:
            q0 = last
        if self.before_motion is not None:
            self.before_motion(self.qpos_index, np.stack([q0, q0 + qd * duration]))
        self._stopped = False
        dt = self.model.opt.timestep
        worst = 0.0
        for k in range(1, max(1, int(round(duration / dt))) + 1):
            if self._stopped:
                return FollowResult(False, worst, self.joint_positions(), "stopped")
            q_target = q0 + qd * k * dt
            self.data.ctrl[self.ctrl_index] = q_target + self._feedforward * qd
            self.world.step()
            worst = max(worst, float(np.abs(self.data.qpos[self.qpos_index] - q_target).max()))
        self.data.ctrl[self.ctrl_index] = q_target
        self._velocity_target = q_target
        return FollowResult(True, worst, self.joint_positions())

    def _references(self, trajectory: JointTrajectory) -> tuple[np.ndarray, np.ndarray]:
        """Targets at every physics step, the last held for `settle_time`.

        The target of a step is the reference at the step's end time, when the error is measured.
        """
        dt = self.model.opt.timestep
        n_track = int(np.ceil(trajectory.duration / dt))
        n_settle = int(np.ceil(self.settle_time / dt))
        times = trajectory.times[0] + np.minimum(np.arange(1, n_track + n_settle + 1) * dt,
                                                 trajectory.duration)
        q = np.column_stack([np.interp(times, trajectory.times, trajectory.positions[:, j])
                             for j in range(trajectory.positions.shape[1])])
        qd = np.column_stack([np.interp(times, trajectory.times, trajectory.velocities[:, j])
                              for j in range(trajectory.velocities.shape[1])])
        qd[n_track:] = 0.0
        return q, qd


def _worst(measured: np.ndarray, q_ref: np.ndarray) -> float:
    """The largest tracking error of the first len(`measured`) steps [rad] (0 for none)."""
    if not len(measured):
        return 0.0
    return float(np.abs(measured - q_ref[: len(measured)]).max())
