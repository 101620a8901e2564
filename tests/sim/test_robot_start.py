"""The robot at its start pose: its boxes, and a tree placed clear of it."""

from types import SimpleNamespace

import numpy as np
import pytest

from benchmarks.retrieval import RetrievalConfig
from benchmarks.retrieval.trial import TrialSpec
from leaftwin.config import load_preset
from sim.config import SceneConfig
from sim.drivers import twin_rig
from sim.robot_start import robot_at_start
from sim.tree.growth import Branch


@pytest.fixture(scope="module")
def robot():
    return robot_at_start(SceneConfig(setting="field", ee="pneumatic"))


def _tree(start, end, radius):
    branch = Branch(1, np.asarray(start, float), np.asarray(end, float), radius)
    return SimpleNamespace(branches=(branch,))


def test_a_branch_through_the_tool_is_not_clear_and_one_beside_it_is(robot):
    T_world_opening = robot.T_world_camera  # the camera rides on the tool
    p = T_world_opening[:3, 3]
    through = _tree(p - [0.0, 0.0, 0.3], p + [0.0, 0.0, 0.3], 0.02)
    assert not robot.clear_of(through)(np.eye(4))
    lower, upper = robot.boxes[0].min(axis=0), robot.boxes[0].max(axis=0)
    beyond = upper[0] + 0.5  # a vertical branch past everything the robot holds
    away = _tree([beyond, lower[1], 0.0], [beyond, upper[1], 1.0], 0.02)
    assert robot.clear_of(away)(np.eye(4))


def test_the_gap_is_a_spheres_distance_outside_the_nearest_box(robot):
    centers, rotations, halves = robot.boxes
    g = int(np.argmax(halves.prod(axis=1)))  # the largest box
    face = centers[g] + rotations[g][:, 0] * (halves[g, 0] + 0.05)  # 5 cm off its +x face
    gap = robot.wood_gap(face[None], np.array([0.01]))
    assert gap <= 0.04 + 1e-9  # no farther than from this box; another may be nearer
    assert robot.wood_gap(centers[g][None], np.array([0.01])) < 0


def test_the_field_bench_trial_starts_with_the_robot_free_of_the_tree():
    """Seed 0's first field trial: the tool once started inside three branches (10 kN)."""
    preset = load_preset("field")
    config = RetrievalConfig(**preset.components(), name=preset.name, bench=preset.bench)
    spec = TrialSpec.draw(config, 0)
    rig = twin_rig(config.with_scene(standoff=spec.standoff, tree_yaw=spec.tree_yaw),
                   spec.streams, tree_streams=spec.tree_streams)
    scene = rig.truth
    model, data = scene.model, scene.data
    scene.world.step()
    wood = np.array([model.geom(g).name.startswith(("branch_", "trunk")) for g in
                     range(model.ngeom)])
    robot = np.array([model.geom_bodyid[g] != 0 and not wood[g] and
                      not model.geom(g).name.startswith("leaf") for g in range(model.ngeom)])
    touching = [(model.geom(a).name, model.geom(b).name, data.contact[i].dist)
                for i, (a, b) in enumerate(data.contact.geom[: data.ncon])
                if (wood[a] and robot[b]) or (wood[b] and robot[a])]
    assert touching == []
    monitor = rig.arm.contact
    assert monitor.read(data).magnitude < config.drivers.contact_force


def test_the_field_pose_is_the_survey_pose_turned_to_the_robots_right():
    """The seed's field pose: the arm turned toward the right-hand side, the tool as indoors."""
    survey = robot_at_start(SceneConfig(setting="indoor", ee="pneumatic"))
    field = robot_at_start(SceneConfig(setting="field", ee="pneumatic"))
    camera_survey = survey.T_world_camera[:3, 3] - survey.p_world_base
    camera_field = field.T_world_camera[:3, 3] - field.p_world_base
    np.testing.assert_allclose(np.linalg.norm(camera_field[:2]),
                               np.linalg.norm(camera_survey[:2]), atol=0.01)
    np.testing.assert_allclose(camera_field[2], camera_survey[2], atol=0.01)
    assert field.T_world_camera[1, 2] < -0.99  # looks along -y, level as at the survey pose


def _workspace_share(config, index: int) -> float:
    """Share of the leaves the trial's camera sees within the detector's 0.75 m cut whose true
    approach poses lie in the arm's workspace (the queue's candidate check) [-]."""
    from control.approach import LeafTarget
    from control.sequencer.queueing import candidate_check

    spec = TrialSpec.draw(config, index)
    scene_config = config.with_scene(standoff=spec.standoff, tree_yaw=spec.tree_yaw)
    rig = twin_rig(scene_config, spec.streams, tree_streams=spec.tree_streams)
    scene, start = rig.truth, robot_at_start(scene_config.scene)
    T_base_tree = np.linalg.inv(scene.T_world_base()) @ scene.T_world_tree
    T_camera_tree = np.linalg.inv(start.T_world_camera) @ scene.T_world_tree
    tan_x, tan_y = start.view_tangents
    seen = candidates = 0
    for leaf in scene.tree.leaves:
        x, y, z = T_camera_tree[:3, :3] @ leaf.center + T_camera_tree[:3, 3]
        if not (0 < z < 0.75 and abs(x) < z * tan_x and abs(y) < z * tan_y):
            continue
        R, t = T_base_tree[:3, :3], T_base_tree[:3, 3]
        R_base_leaf = R @ leaf.R
        center = R @ leaf.center + t
        target = LeafTarget(center=center, R=R_base_leaf, length=leaf.length, width=leaf.width,
                            blade_base=R @ leaf.blade_base + t,
                            tip=center + 0.5 * leaf.length * R_base_leaf[:, 0],
                            petiole_base=R @ leaf.petiole_base + t)
        seen += 1
        candidates += candidate_check(rig.planner, target) == ""
    assert seen > 20
    return candidates / seen


@pytest.mark.slow
def test_the_leaves_the_field_camera_sees_lie_in_the_arms_workspace():
    """Seed 0's first field trial: the arm once reached the camera 0.54 m out to the side, and
    of the leaves it saw 1 % had approach poses in the workspace (indoors 44-48 %)."""
    preset = load_preset("field")
    config = RetrievalConfig(**preset.components(), name=preset.name, bench=preset.bench)
    assert _workspace_share(config, 0) > 0.3
