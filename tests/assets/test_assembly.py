"""PyMJCF assembly of the whole robot: Husky, arm, each end-effector and the wrist camera."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

ASSETS = Path(__file__).resolve().parents[2] / "assets"
ARM_HOME = (4.8046852, 2.92482, 1.002, 4.2031852, 1.4458, 1.3233)


def _load(folder: str, file: str, model_name: str | None = None) -> mjcf.RootElement:
    root = mjcf.from_path(str(ASSETS / folder / file))
    if model_name:
        root.model = model_name
    for key in root.find_all("key"):
        key.remove()  # keyframes of attached models do not line up with the assembled qpos
    return root


def _assemble(ee: str) -> mjcf.RootElement:
    robot = _load("husky", "husky.xml")
    arm = _load("kinova_j2n6s300", "j2n6s300.xml", "arm")
    tool = _load(ee, f"{ee}.xml", "ee")
    camera = _load("d435i", "d435i.xml", "camera")
    tool.find("site", "camera_mount").attach(camera)
    arm.find("site", "attachment_site").attach(tool)
    robot.find("site", "arm_mount").attach(arm)
    robot.worldbody.add("geom", name="floor", type="plane", size=[0, 0, 0.05])
    return robot


def _at_home(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    for i, q in enumerate(ARM_HOME, start=1):
        data.joint(f"arm/joint_{i}").qpos[0] = q
        data.actuator(f"arm/joint_{i}").ctrl[0] = q
    mujoco.mj_forward(model, data)
    return data


@pytest.fixture(scope="module", params=["ee_electrical", "ee_pneumatic"])
def assembled(request):
    root = _assemble(request.param)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    return model, _at_home(model)


def test_assembled_names_and_frames(assembled):
    model, data = assembled
    for site in ("arm_mount", "arm/attachment_site", "arm/ee/opening", "arm/ee/cutter",
                 "arm/ee/camera_mount"):
        model.site(site)
    for camera in ("arm/ee/camera/depth", "arm/ee/camera/color"):
        model.camera(camera)
    model.geom("arm/ee/blade")
    assert data.body("arm/base_link").xpos[2] == pytest.approx(0.384, abs=1e-3)
    # The end-effector's frame is the flange frame; the camera's body frame is the mount's.
    for parent, child in [("arm/attachment_site", "arm/ee/ee_base"),
                          ("arm/ee/camera_mount", "arm/ee/camera/d435i")]:
        assert np.allclose(data.site(parent).xpos, data.body(child).xpos, atol=1e-9)
        assert np.allclose(data.site(parent).xmat, data.body(child).xmat.reshape(-1), atol=1e-9)
    # At home the camera looks down (the arm's home pose holds the tool axis about level).
    assert data.site("arm/ee/camera_mount").xmat.reshape(3, 3)[2, 2] < -0.5


def test_no_contacts_between_robot_parts_at_home(assembled):
    model, data = assembled
    floor = model.geom("floor").id
    pairs = [(model.geom(c.geom1).name, model.geom(c.geom2).name)
             for c in data.contact[: data.ncon] if floor not in (c.geom1, c.geom2)]
    assert not pairs


def test_assembled_robot_runs_without_warnings(assembled):
    model, data = assembled
    while data.time < 0.1:
        mujoco.mj_step(model, data)
    assert not [w.number for w in data.warning if w.number]
    for i, q in enumerate(ARM_HOME, start=1):
        assert data.joint(f"arm/joint_{i}").qpos[0] == pytest.approx(q, abs=2e-3)
