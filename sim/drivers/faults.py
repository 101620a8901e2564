"""Faults in the loop: the twin's drivers wrapped to fail the way the real robot's do.

`inject_faults` wraps a twin rig's camera and arm (`FaultyCamera`, `FaultyArm`, behind the
same Protocols) and taps the in-process serial line between the end-effector client and the
firmware model from outside (`SerialTap`: the line's `corrupt` hook and a world hook):
corrupted and lost bytes, whole link losses, the controller rebooting; and it makes the
physics diverge (`DivergenceTap`: a world hook before each step). Each kind draws from
its own named stream, at its own opportunities (`sim.fault_config`), from `start_s` after the
end-effector connected (a fault during the rig's start would end the trial before the
sequencer could meet it). `Faults` logs each fault with its simulated time, and counts the
cutter's strokes and those begun while the link was down (the protocol must prevent these).
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from types import TracebackType
from typing import Any

import numpy as np

from control.interfaces import FollowResult, JointTrajectory, RGBDFrame, Rig
from control.streams import Streams
from hardware.protocol import State
from sim.drivers.firmware_link import TwinEndEffector
from sim.fault_config import KINDS, FaultConfig

ARM_FAULT_SHARE = (0.2, 0.8)  # where along a motion's duration the arm driver errs [-]


class Faults:
    """The draws and the log of one rig's faults.

    Args:
        config: the rates.
        streams: the faults' streams (a child per kind, and `where` for what each hits).
        world: the twin's world (its simulated time stamps the log; waits pass in it).

    Attributes:
        armed_at: the simulated time from which faults happen (None: not yet armed) [s].
        strokes, strokes_while_link_down: the cutter's strokes, and those begun while the
            serial link was down (counted by the `SerialTap`).
    """

    def __init__(self, config: FaultConfig, streams: Streams, world: Any) -> None:
        self.config, self.world = config, world
        self.rngs = {kind: streams.rng(kind) for kind in KINDS}
        self.where = streams.rng("where")
        self.armed_at: float | None = None
        self.opportunities: Counter[str] = Counter()
        self.injected: Counter[str] = Counter()
        self.events: list[dict[str, Any]] = []
        self.strokes = self.strokes_while_link_down = 0

    def draw(self, kind: str) -> bool:
        """One opportunity of `kind`: True when its fault happens now."""
        rate = self.config.rates()[kind]
        if self.armed_at is None or rate <= 0 or self.world.time < self.armed_at:
            return False
        self.opportunities[kind] += 1
        limit = self.config.max_per_trial
        if (limit and self.injected[kind] >= limit) or self.rngs[kind].random() >= rate:
            return False
        self.injected[kind] += 1
        return True

    def log(self, kind: str, detail: str) -> None:
        """Notes an injected fault at the current simulated time."""
        self.events.append({"kind": kind, "time_s": self.world.time, "detail": detail})

    def record(self) -> dict[str, Any]:
        """The trial's faults as JSON data: counts by kind, each event, the cutter's strokes."""
        return {"opportunities": {k: self.opportunities[k] for k in KINDS},
                "injected": {k: self.injected[k] for k in KINDS}, "events": list(self.events),
                "strokes": self.strokes, "strokes_while_link_down": self.strokes_while_link_down}


class SerialTap:
    """The serial line and the controller of a twin end-effector, failing on the draws.

    It taps the in-process line's `corrupt` hook (every frame on it, either way) and runs
    after every physics step: it arms the faults once the client has connected, heals a lost
    link, reboots the controller when a frame reaches it, and counts the cutter's strokes.
    """

    def __init__(self, faults: Faults, end_effector: TwinEndEffector) -> None:
        self.faults, self.end_effector = faults, end_effector
        self.firmware, self.link = end_effector.firmware, end_effector.firmware.link
        self.link_down_until: float | None = None
        self._inner_corrupt = self.link.corrupt
        device = self.firmware.device
        self._last_rx, self._last_state = device.last_rx, device.state
        self.link.corrupt = self._on_frame
        self.firmware.world.add_hook(after=self._after_step)

    def _on_frame(self, data: bytes) -> bytes:
        faults = self.faults
        if self._inner_corrupt is not None:
            data = self._inner_corrupt(data)
        if faults.draw("link_loss"):
            self.link.disconnect()
            self.link_down_until = faults.world.time + faults.config.link_loss_s
            faults.log("link_loss", f"link lost for {faults.config.link_loss_s:.2f} s")
            return b""
        if len(data) > 1 and faults.draw("serial_drop"):
            k = int(faults.where.integers(len(data)))
            faults.log("serial_drop", f"byte {k} of a {len(data)}-byte frame lost")
            data = data[:k] + data[k + 1:]
        if data and faults.draw("serial_corrupt"):
            k = int(faults.where.integers(len(data)))
            flipped = bytearray(data)
            flipped[k] ^= int(faults.where.integers(1, 256))
            faults.log("serial_corrupt", f"byte {k} of a {len(data)}-byte frame flipped")
            data = bytes(flipped)
        return data

    def _after_step(self, world: Any) -> None:
        faults, device = self.faults, self.firmware.device
        if faults.armed_at is None:
            if not self.end_effector.connected:
                return
            faults.armed_at = world.time + faults.config.start_s
        if self.link_down_until is not None and world.time >= self.link_down_until:
            self.link.lost, self.link_down_until = set(), None
        if device.last_rx != self._last_rx:  # a frame reached the controller
            self._last_rx = device.last_rx
            if faults.draw("firmware_reboot"):
                faults.log("firmware_reboot", f"controller rebooted in {device.state.name.lower()}")
                device.boot(self.firmware.now_ms())
                self._last_rx = device.last_rx
        if device.state is State.CUTTING and self._last_state is not State.CUTTING:
            faults.strokes += 1
            faults.strokes_while_link_down += bool(self.link.lost)
        self._last_state = device.state


class DivergenceTap:
    """The twin's physics, diverging on the draws: one opportunity before every physics step.

    A fault sets the speed of one hinge of a hinged leaf (drawn from the kind's own stream
    among the slots carrying a leaf now, else all hinged slots; an awake one where there is
    one, as a contact that explodes wakes what it touches) to infinity, what an exploding
    contact leaves behind. The step that follows meets it as it meets a real one: MuJoCo warns
    of the bad state and resets it, and the world raises `SimulationDiverged`
    (`sim.world.World.step`): a bad speed at that joint, or where MuJoCo first finds it (a
    sleeping hinge's speed is checked only once it spreads to the acceleration).
    """

    def __init__(self, faults: Faults, scene: Any) -> None:
        self.faults, self.hinged = faults, scene.leaves.hinged
        if not len(self.hinged):
            raise ValueError("[faults] sim_diverge needs a scene with hinged leaf slots")
        self.rng = faults.rngs["sim_diverge"]
        scene.world.add_hook(before=self._before_step)

    def _before_step(self, world: Any) -> None:
        if not self.faults.draw("sim_diverge"):
            return
        dof = self._dof(world)
        name = world.model.joint(int(world.model.dof_jntid[dof])).name
        self.faults.log("sim_diverge", f"speed of joint {name!r} set non-finite")
        world.data.qvel[dof] = np.inf

    def _dof(self, world: Any) -> int:
        """The degree of freedom to break: a carried leaf's hinge, an awake one if any."""
        carrying = np.flatnonzero(self.hinged.leaf_of_slot >= 0)
        slots = carrying if len(carrying) else np.arange(len(self.hinged))
        dofs = np.concatenate([self.hinged.ids[int(k)].dofs(world.model) for k in slots])
        awake = dofs[world.data.tree_awake[world.model.dof_treeid[dofs]] != 0]
        dofs = awake if len(awake) else dofs
        return int(dofs[self.rng.integers(len(dofs))])


class _Wrapper:
    """A driver behind the same Protocol; what it does not change goes to the driver inside."""

    def __init__(self, inner: Any, faults: Faults) -> None:
        self.inner, self.faults = inner, faults

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def __enter__(self) -> _Wrapper:
        self.inner.__enter__()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.inner.__exit__(exc_type, exc, tb)


class FaultyCamera(_Wrapper):
    """`control.interfaces.Camera` that drops frames and delivers black ones."""

    def capture(self, with_rgb: bool = True) -> RGBDFrame:
        """A frame; TimeoutError after `frame_timeout_s` when it is dropped."""
        faults = self.faults
        if faults.draw("frame_drop"):
            timeout = faults.config.frame_timeout_s
            faults.world.sleep(timeout)
            faults.log("frame_drop", f"no frame within {timeout:.2f} s")
            raise TimeoutError(f"no depth frame within {timeout:.2f} s (injected fault)")
        frame = self.inner.capture(with_rgb)
        if faults.draw("black_frame"):
            faults.log("black_frame", "no depth returns, black image")
            rgb = None if frame.rgb is None else np.zeros_like(frame.rgb)
            return dataclasses.replace(frame, depth=np.zeros_like(frame.depth), rgb=rgb)
        return frame


class FaultyArm(_Wrapper):
    """`control.interfaces.Arm` whose driver errs part way along a motion."""

    def joint_positions(self) -> np.ndarray:
        """Returns (6,) joint angles [rad]."""
        return self.inner.joint_positions()

    def named_pose(self, name: str) -> np.ndarray:
        """Returns (6,) joint angles of a named pose [rad]."""
        return self.inner.named_pose(name)

    def stop(self) -> None:
        """Stops and holds."""
        self.inner.stop()

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        """Follows `trajectory`; a fault stops it part way and reports the driver's error."""
        times = trajectory.times
        if len(times) < 3 or not self.faults.draw("arm_fault"):
            return self.inner.follow(trajectory)
        share = float(self.faults.where.uniform(*ARM_FAULT_SHARE))
        k = max(1, int(np.searchsorted(times, times[0] + share * trajectory.duration)))
        k = min(k, len(times) - 2)
        part = JointTrajectory(times[:k + 1].copy(), trajectory.positions[:k + 1].copy(),
                               trajectory.velocities[:k + 1].copy())
        result = self.inner.follow(part)
        self.faults.log("arm_fault", f"{share:.0%} along a {trajectory.duration:.2f} s motion")
        return FollowResult(False, result.max_tracking_error, result.final_positions,
                            f"arm driver error {share:.0%} along the motion (injected fault)")


def inject_faults(rig: Rig, config: FaultConfig, streams: Streams) -> Rig:
    """Wraps a twin rig's camera and arm and taps its serial line (no faults: the rig as is).

    Args:
        rig: the twin's rig (its end-effector the firmware-driven `TwinEndEffector`).
        config: the rates; all 0 leaves the rig untouched.
        streams: the faults' own streams.
    """
    if not config.active:
        return rig
    if not isinstance(rig.end_effector, TwinEndEffector):
        raise TypeError("faults are injected into the twin's rig alone")
    faults = Faults(config, streams, rig.end_effector.firmware.world)
    SerialTap(faults, rig.end_effector)
    if config.sim_diverge > 0:
        DivergenceTap(faults, rig.truth)
    rig.camera = FaultyCamera(rig.camera, faults)
    rig.arm = FaultyArm(rig.arm, faults)
    return rig


def fault_record(rig: Rig) -> dict[str, Any] | None:
    """The faults injected into `rig` so far (see `Faults.record`), None without any."""
    faults = getattr(rig.camera, "faults", None)
    return faults.record() if isinstance(faults, Faults) else None
