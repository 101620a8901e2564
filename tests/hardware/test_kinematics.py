"""Pinocchio kinematics from the arm's MJCF agree with MuJoCo; the DLS IK converges."""

import mujoco
import numpy as np
import pytest

from hardware.kinematics import ARM_XML, ArmKinematics

HOME_FLANGE = np.array([0.2127, -0.2566, 0.5070])  # reference/hardware.md worked value [m]


@pytest.fixture(scope="module")
def mujoco_arm():
    model = mujoco.MjModel.from_xml_path(str(ARM_XML))
    return model, mujoco.MjData(model), model.site("attachment_site").id


def _random_q(model, rng):
    limited = model.jnt_limited.astype(bool)
    return rng.uniform(np.where(limited, model.jnt_range[:, 0], -2 * np.pi),
                       np.where(limited, model.jnt_range[:, 1], 2 * np.pi))


@pytest.mark.parametrize("tool_z", [0.0, 0.12])
def test_pinocchio_and_mujoco_agree(mujoco_arm, tool_z):
    model, data, site = mujoco_arm
    T_tool = np.eye(4)
    T_tool[2, 3] = tool_z
    kin = ArmKinematics.from_mjcf(T_frame_tool=T_tool)
    rng = np.random.default_rng(0)
    for _ in range(25):
        q = _random_q(model, rng)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        R = data.site_xmat[site].reshape(3, 3)
        p = data.site_xpos[site] + R @ T_tool[:3, 3]
        jac_p, jac_r = np.zeros((3, 6)), np.zeros((3, 6))
        mujoco.mj_jac(model, data, jac_p, jac_r, p, model.site_bodyid[site])
        T = kin.fk(q)
        np.testing.assert_allclose(T[:3, 3], p, atol=1e-6)
        np.testing.assert_allclose(T[:3, :3], R, atol=1e-6)
        np.testing.assert_allclose(kin.jacobian(q), np.vstack([jac_p, jac_r]), atol=1e-6)


def test_home_flange_matches_the_reference(mujoco_arm):
    model, _, _ = mujoco_arm
    kin = ArmKinematics.from_mjcf()
    np.testing.assert_allclose(kin.fk(model.key("home").qpos)[:3, 3], HOME_FLANGE, atol=1e-4)


def test_jacobian_matches_finite_differences(mujoco_arm):
    model, _, _ = mujoco_arm
    kin = ArmKinematics.from_mjcf()
    q = _random_q(model, np.random.default_rng(5))
    J = kin.jacobian(q)
    eps = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = eps
        dp = (kin.fk(q + dq)[:3, 3] - kin.fk(q - dq)[:3, 3]) / (2 * eps)
        np.testing.assert_allclose(J[:3, j], dp, atol=1e-6)


def test_dls_ik_reaches_a_reachable_pose_within_limits(mujoco_arm):
    model, _, _ = mujoco_arm
    kin = ArmKinematics.from_mjcf()
    q_goal = model.key("home").qpos + np.array([0.3, -0.2, 0.3, 0.2, -0.3, 0.4])
    solution = kin.dls_ik(kin.fk(q_goal), model.key("home").qpos)
    assert solution.success
    assert solution.position_error <= 2e-4
    assert np.all(solution.q >= kin.lower) and np.all(solution.q <= kin.upper)


def test_unknown_frame_lists_the_frames():
    with pytest.raises(ValueError, match="attachment_site"):
        ArmKinematics.from_mjcf(frame="gripper")
