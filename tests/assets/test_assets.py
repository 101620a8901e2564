"""Menagerie-style checks of every MJCF model under assets/, and of the mechanisms they model."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path

import mujoco
import numpy as np
import pytest

ASSETS = Path(__file__).resolve().parents[2] / "assets"
XML_FILES = sorted(ASSETS.glob("*/*.xml"))
END_EFFECTORS = ("ee_electrical", "ee_pneumatic")
PRIMITIVES = {int(t) for t in (
    mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_ELLIPSOID, mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_BOX,
)}
NAMED = {
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody"), "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"), "site": (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    "actuator": (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    "tendon": (mujoco.mjtObj.mjOBJ_TENDON, "ntendon"),
    "equality": (mujoco.mjtObj.mjOBJ_EQUALITY, "neq"),
    "camera": (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
}


def _id(path: Path) -> str:
    return f"{path.parent.name}/{path.name}"


def _load(path: Path) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(path))


def _scene(name: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = _load(ASSETS / name / "scene.xml")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return model, data


def _warnings(data: mujoco.MjData) -> dict[str, int]:
    return {mujoco.mjtWarning(i).name: w.number for i, w in enumerate(data.warning) if w.number}


def _numeric(model: mujoco.MjModel, name: str) -> np.ndarray:
    return model.numeric(name).data


def _ctrl_bounds(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Control range of each actuator; unlimited servos get +-0.5 around their current command."""
    lo, hi = data.ctrl - 0.5, data.ctrl + 0.5
    limited = model.actuator_ctrlrange[:, 0] < model.actuator_ctrlrange[:, 1]
    lo[limited], hi[limited] = model.actuator_ctrlrange[limited].T
    return lo, hi


@pytest.mark.parametrize("path", XML_FILES, ids=_id)
def test_compiles_and_runs_with_random_control_without_warnings(path):
    model = _load(path)
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    lo, hi = _ctrl_bounds(model, data)
    rng = np.random.default_rng(0)
    while data.time < 0.1:
        data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)
    assert not _warnings(data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))


@pytest.mark.parametrize("path", XML_FILES, ids=_id)
def test_every_element_is_named(path):
    model = _load(path)
    for kind, (obj, count) in NAMED.items():
        first = 1 if kind == "body" else 0  # the world body
        unnamed = [i for i in range(first, getattr(model, count))
                   if not mujoco.mj_id2name(model, obj, i)]
        assert not unnamed, f"unnamed {kind} ids {unnamed}"


@pytest.mark.parametrize("path", XML_FILES, ids=_id)
def test_visual_and_collision_geoms_follow_the_house_classes(path):
    model = _load(path)
    for i in range(model.ngeom):
        if model.geom_bodyid[i] == 0:
            continue  # a scene's floor or target
        name = model.geom(i).name
        if model.geom_contype[i] == 0 and model.geom_conaffinity[i] == 0:
            assert model.geom_group[i] == 2, f"visual geom {name} not in group 2"
        else:
            assert model.geom_group[i] == 3, f"colliding geom {name} not in group 3"
            assert int(model.geom_type[i]) in PRIMITIVES, f"collision geom {name} not a primitive"
            assert (model.geom_contype[i], model.geom_conaffinity[i]) == (1, 15), name


@pytest.mark.parametrize("ee", END_EFFECTORS)
def test_end_effector_sites_and_axes(ee):
    model, data = _scene(ee)
    assert model.geom("blade").bodyid != model.body("ee_base").id  # the blade moves
    frame = {n: data.site(n).xmat.reshape(3, 3) for n in ("opening", "cutter", "camera_mount")}
    z_base = data.body("ee_base").xmat.reshape(3, 3)[:, 2]
    assert frame["opening"][:, 2] @ z_base > 0.999
    assert frame["opening"][:, 0] @ [1, 0, 0] > 0.999  # long side along ee_base x
    assert frame["cutter"][:, 2] @ frame["opening"][:, 2] > 0.999
    cam = frame["camera_mount"]
    assert np.allclose(cam.T @ cam, np.eye(3)) and np.linalg.det(cam) > 0
    pitch = np.degrees(np.arccos(cam[:, 2] @ frame["opening"][:, 2]))
    assert pitch == pytest.approx(45.0, abs=0.5)
    assert cam[1, 2] < 0 and cam[1, 1] < 0  # looks toward -y, image upright with +y up
    assert data.site("camera_mount").xpos[1] > data.site("opening").xpos[1]  # above the opening
    blade_offset = data.geom("blade").xpos - data.site("cutter").xpos
    assert abs(blade_offset @ frame["cutter"][:, 2]) < 1e-3  # the blade sweeps the cutting plane


def _ray_depth(model, data, start, direction) -> float:
    """Distance along a ray to the first collision geom (group 3) of the end-effector, or inf."""
    group = np.zeros(6, np.uint8)
    group[3] = 1
    geom = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(model, data, start, direction, group, 1, -1, geom)
    return np.inf if geom[0] < 0 else dist


INSIDE = [(0, 0), (0.45, 0.4), (-0.45, -0.4), (0.45, -0.4), (-0.45, 0.4)]  # of width, height
OUTSIDE = [(0.6, 0), (-0.6, 0), (0, 0.65), (0, -0.65)]


def _opening_rays(model, data, points) -> np.ndarray:
    """Ray depths [m] into the end-effector from 5 mm outside the opening, at `points`."""
    width, height = _numeric(model, "opening_size")
    R, p = data.site("opening").xmat.reshape(3, 3), data.site("opening").xpos
    return np.array([_ray_depth(model, data, p + R @ [u * width, v * height, 0.005], -R[:, 2])
                     for u, v in points])


@pytest.mark.parametrize("ee", END_EFFECTORS)
def test_opening_admits_one_average_leaf_into_a_deep_enough_cavity(ee):
    model, data = _scene(ee)
    width, height = _numeric(model, "opening_size")
    assert 0.048 <= width <= 0.070 and 0.010 <= height <= 0.025  # average leaf 48 mm wide
    assert np.all(_opening_rays(model, data, INSIDE) > 0.005 + 0.091)  # an average 91 mm blade
    assert np.all(_opening_rays(model, data, OUTSIDE) < 0.02)  # the body frames the opening


def _run(model, data, seconds, ctrl, until=None) -> float | None:
    """Steps `seconds` under constant `ctrl`; returns the first time `until(data)` held."""
    data.ctrl[:] = ctrl
    t0, reached = data.time, None
    while data.time - t0 < seconds:
        mujoco.mj_step(model, data)
        if reached is None and until is not None and until(data):
            reached = data.time - t0
    return reached


def test_electrical_gates_close_symmetrically_and_reopen():
    model, data = _scene("ee_electrical")
    travel = _numeric(model, "gate_travel")[0]
    top, bottom = data.joint("gate_top_joint"), data.joint("gate_bottom_joint")
    closed = _run(model, data, 0.6, _numeric(model, "servo_closed"),
                  until=lambda d: min(top.qpos[0], bottom.qpos[0]) > 0.95 * travel)
    assert closed is not None and 0.15 < closed < 0.4  # FT5335M: 0.16 s / 60 deg
    assert top.qpos[0] == pytest.approx(travel, abs=3e-4)
    assert bottom.qpos[0] == pytest.approx(top.qpos[0], abs=1e-4)
    assert np.all(_opening_rays(model, data, INSIDE) < 0.02)  # the gates shut the opening
    _run(model, data, 0.6, _numeric(model, "servo_open"))
    assert abs(top.qpos[0]) < 3e-4 and abs(bottom.qpos[0]) < 3e-4
    assert not _warnings(data)


def test_pneumatic_piston_pulls_the_cutter_across_and_springs_return_it():
    model, data = _scene("ee_pneumatic")
    cutter, piston = data.joint("cutter_slide"), data.joint("piston")
    height = _numeric(model, "opening_size")[1]
    R, p = data.site("opening").xmat.reshape(3, 3), data.site("opening").xpos
    def blade_v(d):  # blade centre along the opening's y [m]
        return (d.geom("blade").xpos - p) @ R[:, 1]
    assert blade_v(data) > height / 2  # open: the blade waits beyond the opening
    cut = _run(model, data, 0.3, _numeric(model, "piston_pressurised"),
               until=lambda d: blade_v(d) < -height / 2)
    assert cut is not None and cut < 0.15
    assert cutter.qpos[0] == pytest.approx(piston.qpos[0], abs=5e-4)  # the strings stay taut
    assert np.allclose(data.ten_length, model.tendon_length0, atol=1e-3)
    assert np.all(_opening_rays(model, data, INSIDE) < 0.02)  # the slider shuts the opening
    _run(model, data, 1.0, _numeric(model, "piston_released"))
    assert abs(cutter.qpos[0]) < 1e-3 and abs(piston.qpos[0]) < 1e-3
    assert blade_v(data) > height / 2
    assert not _warnings(data)


@pytest.mark.parametrize("left,right", [(0.5, 0.5), (-0.3, 0.3), (0.2, -0.2), (0.3, 0.6)])
def test_husky_diff_drive(left, right):
    model, data = _scene("husky")
    radius, track = _numeric(model, "wheel_radius")[0], _numeric(model, "wheel_separation")[0]
    sides = [left, right, left, right]  # front_left, front_right, rear_left, rear_right
    _run(model, data, 2.0, np.array(sides) / radius)
    R = data.body("base_link").xmat.reshape(3, 3)
    v_body = R.T @ data.qvel[:3]
    v, w = (left + right) / 2, (right - left) / track  # ideal diff drive
    assert v_body[0] == pytest.approx(v, abs=0.05)
    assert abs(v_body[1]) < 0.05
    # Skid-steer turns slower than a two-wheel diff drive: Clearpath's own separation multiplier
    # (1.875) calibrates the real robot; the model turns at 80-90 % of that.
    multiplier = _numeric(model, "wheel_separation_multiplier")[0]
    assert data.qvel[5] == pytest.approx(w / multiplier, rel=0.25, abs=0.01)
    assert data.body("base_link").xpos[2] == pytest.approx(0.13228, abs=0.003)
    assert not _warnings(data)


def test_husky_mount_and_mass():
    model, data = _scene("husky")
    assert model.body("base_link").pos[2] == pytest.approx(0.13228)
    assert data.site("arm_mount").xpos == pytest.approx([0.409, 0, 0.384], abs=2e-3)
    assert model.body_subtreemass[model.body("base_link").id] == pytest.approx(50, abs=2)
    assert _numeric(model, "max_linear_velocity")[0] == 1.0
    assert model.actuator_ctrlrange[0, 1] * _numeric(model, "wheel_radius")[0] == (
        pytest.approx(1.0))


def _probe_scene(point_cam: np.ndarray) -> tuple[mujoco.MjModel, mujoco.MjData, int]:
    """The D435i scene with a 4 mm sphere at `point_cam` (optical frame of the body `d435i`)."""
    spec = mujoco.MjSpec.from_file(str(ASSETS / "d435i" / "scene.xml"))
    spec.worldbody.add_geom(name="probe", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.004, 0, 0],
                            pos=point_cam, contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert np.allclose(data.body("d435i").xpos, 0) and np.allclose(data.body("d435i").xquat,
                                                                   [1, 0, 0, 0])
    return model, data, model.geom("probe").id


def _render_probe(model, data, probe, camera, width, height) -> tuple[np.ndarray, float]:
    """Centroid (u, v) [px, pixel centres at integers] of the probe, and depth at that pixel."""
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera=camera)
        renderer.enable_segmentation_rendering()
        seg = renderer.render()
        renderer.disable_segmentation_rendering()
        renderer.enable_depth_rendering()
        depth = renderer.render()
    rows, cols = np.nonzero((seg[..., 0] == probe) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM))
    assert len(rows) > 10
    u, v = cols.mean(), rows.mean()
    return np.array([u, v]), float(depth[int(round(v)), int(round(u))])


def test_d435i_depth_camera_projects_with_its_intrinsics():
    point = np.array([0.08, -0.05, 0.40])
    model, data, probe = _probe_scene(point)
    fx, fy, cx, cy, width, height = _numeric(model, "depth_intrinsics")
    assert (fx, cx, cy, width, height) == (423, 424, 240, 848, 480)
    uv, depth = _render_probe(model, data, probe, "depth", int(width), int(height))
    expected = [fx * point[0] / point[2] + cx, fy * point[1] / point[2] + cy]
    assert uv == pytest.approx(expected, abs=0.5)
    assert depth == pytest.approx(point[2] - 0.004, abs=1e-3)
    hfov = 2 * np.degrees(np.arctan(width / 2 / fx))
    assert hfov == pytest.approx(90, abs=1) and model.cam("depth").fovy[0] == pytest.approx(59.1,
                                                                                          abs=0.1)


def test_d435i_color_camera_sits_15mm_aside_with_its_intrinsics():
    point = np.array([0.05, 0.03, 0.35])
    model, data, probe = _probe_scene(point)
    fx, fy, cx, cy, width, height = _numeric(model, "color_intrinsics")
    assert data.cam("color").xpos == pytest.approx([-0.015, 0, 0])
    scale = 0.5  # render at 640 x 360: the intrinsics scale with the image
    uv, _ = _render_probe(model, data, probe, "color", int(width * scale), int(height * scale))
    x = point[0] + 0.015
    expected = [(fx * x / point[2] + cx + 0.5) * scale - 0.5,
                (fy * point[1] / point[2] + cy + 0.5) * scale - 0.5]
    assert uv == pytest.approx(expected, abs=0.5)
