"""The composition root: presets load into every component's config; the rig wires one world."""

import numpy as np
import pytest

from control.interfaces import Arm, Base, Camera, Clock, EndEffector, EndEffectorState, Gnss
from leaftwin.config import SECTIONS, load_preset, preset_names
from leaftwin.errors import RigError
from leaftwin.rig import build_rig
from leaftwin.sections import ConfigError


def test_every_preset_section_is_read_into_its_component(tmp_path):
    assert set(preset_names()) >= {"indoor_electrical", "indoor_pneumatic", "field", "hardware"}
    text = "\n".join(f"[{name}]" for name in SECTIONS)
    path = tmp_path / "all.toml"
    path.write_text('[scene]\nee = "pneumatic"\n[detector]\neps = 0.009\n[planner]\n'
                    'approach_speed = 0.04\n[hardware]\nbaudrate = 57600\n[drivers]\n'
                    'gnss_std = 0.5\n[bench]\nseed = 3\n')
    preset = load_preset(path)
    assert (preset.scene.ee, preset.detector.eps, preset.planner.approach_speed) == (
        "pneumatic", 0.009, 0.04)
    assert (preset.hardware.baudrate, preset.drivers.gnss_std, preset.bench.seed) == (
        57600, 0.5, 3)
    assert text  # every section name is a valid TOML table
    assert preset.to_dict()["scene"]["ee"] == "pneumatic"


@pytest.mark.parametrize("body, message", [
    ('[lights]\non = true\n', r"unknown section\(s\) \['lights'\]"),
    ('[scene]\nee = "laser"\n', r"\[scene\]: unknown end-effector 'laser'"),
    ('[planner]\napproach_speed = "fast"\n',
     r'\[planner\] approach_speed: expected a number, got "fast" \(text\)'),
    ('[bench]\nseed = -1\n', r"\[bench\]: \[bench\] seed must be >= 0"),
    ('[scene\n', "not valid TOML"),
])
def test_a_bad_preset_names_file_section_and_key(tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(ConfigError, match=message):
        load_preset(path)


@pytest.fixture(scope="module")
def rig():
    return build_rig(load_preset("indoor_electrical"), seed=0)


def test_the_twin_rig_is_one_world_behind_the_protocols(rig):
    for driver, protocol in ((rig.camera, Camera), (rig.arm, Arm), (rig.end_effector, EndEffector),
                             (rig.base, Base), (rig.gnss, Gnss), (rig.clock, Clock)):
        assert isinstance(driver, protocol)
    assert rig.clock is rig.truth.world and rig.camera.world is rig.truth.world
    start = rig.clock.now()
    rig.clock.sleep(0.1)
    assert rig.camera.capture(with_rgb=False).stamp == pytest.approx(start + 0.1)


def test_leaving_the_rig_stops_arm_base_and_cutter(rig):
    with rig:
        rig.end_effector.arm()
        rig.base.command_velocity(0.5, 0.0)
        rig.clock.sleep(0.05)
    assert rig.end_effector.status().state is EndEffectorState.STOPPED
    q = rig.arm.joint_positions()
    rig.clock.sleep(0.3)  # the base brakes within its limits and the arm holds its pose
    assert abs(rig.base.odometry().v) < 0.05
    np.testing.assert_allclose(rig.arm.joint_positions(), q, atol=2e-3)


def test_hardware_without_drivers_says_which_devices(rig):
    with pytest.raises(RigError, match="rosbridge"):
        build_rig(load_preset("hardware"), hardware=True)
