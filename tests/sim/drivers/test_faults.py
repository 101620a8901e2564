"""Faults in the loop: the serial line, the controller, the camera, the arm and the physics fail
on cue.

The serial faults and the divergence run the real client and physics on a tool's testbed; the
camera and arm wrappers are checked around stand-in drivers (the physics is not the point).
"""

from __future__ import annotations

import numpy as np
import pytest

from control.interfaces import FollowResult, JointTrajectory, RGBDFrame
from control.streams import Streams
from hardware.endeffector import LinkLost
from hardware.protocol import State
from sim.drivers.faults import DivergenceTap, Faults, FaultyArm, FaultyCamera, SerialTap
from sim.drivers.firmware_link import firmware_end_effector
from sim.fault_config import FaultConfig
from sim.testbed import build_testbed, hanging_leaf, twig
from sim.world import SimulationDiverged


def _connected(config: FaultConfig, seed: int = 0, diverge: bool = False):
    """A pneumatic tool's client, connected and armed on its testbed, with the faults tapped."""
    leaf = hanging_leaf(0, [0.0, 0.0, 1.0])
    bed = build_testbed("pneumatic", [leaf], [twig(0, [-0.06, 0, 1.004], [0.06, 0, 1.004])],
                        firmware=False)
    ee = firmware_end_effector(bed.physics.plant)
    faults = Faults(config, Streams(seed).child("faults"), bed.world)
    SerialTap(faults, ee)
    if diverge:
        DivergenceTap(faults, bed)
    ee.connect()
    bed.world.step(1)  # the tap arms the faults once it sees the connection
    return bed.world, ee, faults


def test_the_spec_sets_rates_over_the_presets_and_names_bad_ones():
    base = FaultConfig(frame_drop=0.5)
    parsed = FaultConfig.parse("serial_corrupt=0.01, link_loss_s=2", base)
    assert (parsed.serial_corrupt, parsed.frame_drop, parsed.link_loss_s) == (0.01, 0.5, 2.0)
    assert parsed.active and not FaultConfig().active
    with pytest.raises(ValueError, match="'gremlins=1' is not name=value with a name of"):
        FaultConfig.parse("gremlins=1")
    with pytest.raises(ValueError, match="arm_fault is a probability"):
        FaultConfig.parse("arm_fault=2")
    with pytest.raises(ValueError, match="needs a number"):
        FaultConfig.parse("black_frame=often")


def test_corrupted_and_dropped_bytes_are_retried_by_the_client():
    world, ee, injector = _connected(FaultConfig(serial_corrupt=1.0, serial_drop=1.0,
                                                 max_per_trial=2))
    assert ee.arm().state is not None  # its frames and the replies were hit; retries got through
    assert injector.injected["serial_corrupt"] == injector.injected["serial_drop"] == 2
    assert [e["kind"] for e in injector.events].count("serial_drop") == 2


def test_a_link_loss_fails_requests_until_it_heals_then_the_client_greets_again():
    world, ee, injector = _connected(FaultConfig(link_loss=1.0, max_per_trial=1,
                                                 link_loss_s=0.5))
    with pytest.raises(LinkLost):
        ee.arm()
    with pytest.raises(LinkLost):
        ee.cut()  # no stroke can be asked for while the link is down
    world.sleep(0.5)
    assert ee.arm().state.value == "armed"  # a new hello, then the request
    assert injector.strokes == 0 and injector.record()["injected"]["link_loss"] == 1


def test_a_rebooted_controller_loses_its_state_and_is_greeted_again():
    world, ee, injector = _connected(FaultConfig(firmware_reboot=1.0, max_per_trial=1,
                                                 start_s=0.02))
    ee.arm()
    world.sleep(0.1)  # heartbeats reach the controller: the first one reboots it
    assert injector.injected["firmware_reboot"] == 1
    assert ee.firmware.device.state is State.DISARMED
    assert ee.arm().state.value == "armed"  # the client's NO_SESSION -> hello, then arm


def test_the_cutter_never_strokes_while_the_link_is_down():
    world, ee, injector = _connected(FaultConfig(link_loss=1.0, max_per_trial=1,
                                                 link_loss_s=1.0, start_s=0.3))
    ee.arm()
    for _ in range(40):
        try:
            if ee.status().ready:
                ee.cut()
        except LinkLost:
            pass
        world.sleep(0.05)
    record = injector.record()
    assert record["injected"]["link_loss"] == 1 and record["strokes"] >= 1
    assert record["strokes_while_link_down"] == 0


def test_an_injected_divergence_stops_the_world_as_a_real_one_does():
    world, ee, faults = _connected(FaultConfig(sim_diverge=1.0, max_per_trial=1, start_s=0.1),
                                   diverge=True)
    with pytest.raises(SimulationDiverged, match="non-finite acceleration") as raised:
        world.sleep(0.5)  # the resting leaf sleeps: MuJoCo finds its bad speed in the dynamics
    event = faults.events[0]
    assert faults.injected["sim_diverge"] == 1 and event["kind"] == "sim_diverge"
    assert "'hinged_0_" in event["detail"]
    assert event["time_s"] <= raised.value.time <= event["time_s"] + 2 * world.timestep
    assert world.diverged is raised.value and world.time < event["time_s"]  # MuJoCo reset it
    with pytest.raises(SimulationDiverged):  # nothing goes on from the jumped state
        world.step()


def test_a_divergence_rate_is_per_physics_step():
    world, ee, faults = _connected(FaultConfig(sim_diverge=1e-9), diverge=True)
    world.step(100)
    assert faults.opportunities["sim_diverge"] == 100 and world.diverged is None


def test_the_same_streams_give_the_same_faults():
    def events(seed):
        world, ee, injector = _connected(FaultConfig(serial_corrupt=0.2, serial_drop=0.2),
                                         seed)
        ee.arm()
        world.sleep(0.5)
        return injector.events

    assert events(3) == events(3) and events(3) != events(4)


class _Camera:
    def __init__(self) -> None:
        self.captures = 0

    def capture(self, with_rgb: bool = True) -> RGBDFrame:
        self.captures += 1
        return RGBDFrame(np.full((4, 6), 0.5, np.float32), np.full((4, 6, 3), 9, np.uint8),
                         np.eye(3), np.eye(4), 0.0)


class _Arm:
    def __init__(self) -> None:
        self.followed: list[JointTrajectory] = []

    def follow(self, trajectory: JointTrajectory) -> FollowResult:
        self.followed.append(trajectory)
        return FollowResult(True, 0.001, trajectory.positions[-1])


class _Clock:
    time = 0.0

    def sleep(self, seconds: float) -> None:
        self.time += seconds


def _armed(config: FaultConfig, clock: _Clock) -> Faults:
    faults = Faults(config, Streams(0).child("faults"), clock)
    faults.armed_at = 0.0
    return faults


def test_a_dropped_frame_times_out_and_a_black_one_has_no_depth():
    clock = _Clock()
    camera = FaultyCamera(_Camera(), _armed(FaultConfig(frame_drop=1.0, max_per_trial=1,
                                                        frame_timeout_s=0.2), clock))
    with pytest.raises(TimeoutError, match="no depth frame within 0.20 s"):
        camera.capture()
    assert clock.time == pytest.approx(0.2) and camera.inner.captures == 0
    assert camera.capture().depth.max() == 0.5  # the limit of one is spent
    black = FaultyCamera(_Camera(), _armed(FaultConfig(black_frame=1.0), clock)).capture()
    assert black.depth.max() == 0 and black.rgb.max() == 0


def test_an_arm_fault_stops_the_motion_part_way_and_says_so():
    arm = FaultyArm(_Arm(), _armed(FaultConfig(arm_fault=1.0), _Clock()))
    times = np.linspace(0.0, 2.0, 21)
    path = JointTrajectory(times, np.outer(times, np.ones(6)), np.ones((21, 6)))
    result = arm.follow(path)
    followed = arm.inner.followed[0]
    assert not result.completed and "arm driver error" in result.reason
    assert 0.2 * 2.0 <= followed.duration <= 0.8 * 2.0 + 0.1
    assert np.allclose(followed.positions, path.positions[:len(followed.times)])
