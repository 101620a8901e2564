"""The twin's arm feels contact: torque-limited joints and a monitor that stops the motion."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from control.approach.trajectory import time_parameterize
from control.interfaces import ARM_CONTACT
from control.robot import collision
from control.robot.description import arm_description
from sim.drivers.arm import CONTACT_HOLD, SimArm
from sim.drivers.contact import SINGULAR_RCOND, ToolWrench
from sim.world import World

ARM_XML = Path(__file__).resolve().parents[3] / "assets" / "kinova_j2n6s300" / "j2n6s300.xml"
JOINTS = tuple(f"joint_{i}" for i in range(1, 7))
SWING = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # [rad] joint_1 swings the tool sideways
LIMIT = 20.0  # [N]


def _wall_in_the_way() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The arm at home with a block of wood where the wrist passes, 0.7 rad into the swing."""
    root = mjcf.from_path(str(ARM_XML))
    probe = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(probe)
    data.qpos[:] = probe.key("home").qpos + 0.7 * SWING
    mujoco.mj_kinematics(probe, data)
    centre = data.geom_xpos[probe.geom("link_6_collision").id]
    root.worldbody.add("geom", name="wood", type="box", size=[0.03, 0.03, 0.03], pos=centre,
                       contype=collision.WOOD_CONTYPE, conaffinity=collision.WOOD_CONAFFINITY)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return model, data


def _branch_swaying_in(speed: float) -> World:
    """The arm at home with a block of wood moving at `speed` [m/s] against the wrist's swing.

    The wood is a mocap body (moved by the world's hook: kinematic, no give), where the wrist
    passes 0.7 rad into the swing at time 0.
    """
    root = mjcf.from_path(str(ARM_XML))
    probe = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(probe)
    wrist = probe.geom("link_6_collision").id

    def wrist_at(swing: float) -> np.ndarray:
        data.qpos[:] = probe.key("home").qpos + swing * SWING
        mujoco.mj_kinematics(probe, data)
        return data.geom_xpos[wrist].copy()

    centre = wrist_at(0.7)
    against = wrist_at(0.69) - wrist_at(0.71)
    against /= np.linalg.norm(against)
    branch = root.worldbody.add("body", name="branch", mocap=True, pos=centre)
    branch.add("geom", name="wood", type="box", size=[0.03, 0.03, 0.03],
               contype=collision.WOOD_CONTYPE, conaffinity=collision.WOOD_CONAFFINITY)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    world = World(model, data)
    world.add_hook(before=lambda w: w.data.mocap_pos.__setitem__(
        0, centre + against * speed * w.data.time))
    return world


def _net_force_on_arm(model, data) -> float:
    """The magnitude of the wood's net contact force on the arm [N] (mj_contactForce)."""
    wood = model.geom("wood").id
    total = np.zeros(3)
    for c in range(data.ncon):
        con = data.contact[c]
        if wood not in con.geom:
            continue
        local = np.zeros(6)
        mujoco.mj_contactForce(model, data, c, local)
        force = con.frame.reshape(3, 3).T @ local[:3]  # on the second geom
        total += force if con.geom[0] == wood else -force
    return float(np.linalg.norm(total))


def _swing(arm: SimArm, q_from: np.ndarray, q_to: np.ndarray, speed: float = 0.628):
    """A straight joint-space motion at up to `speed` [rad/s] (the arm's limit by default)."""
    path = np.array([q_from, q_to])
    v_max = np.full(6, speed)
    return time_parameterize(path, v_max, np.array([1.0] * 3 + [1.5] * 3), dt=0.01)


def _arm(contact_force: float | None):
    model, data = _wall_in_the_way()
    world = World(model, data)
    forces: list[float] = []
    world.add_hook(after=lambda w: forces.append(_net_force_on_arm(w.model, w.data)))
    arm = SimArm(world, joint_names=JOINTS, contact_force=contact_force,
                 contact_site="attachment_site")
    return arm, forces


def test_the_actuators_are_limited_to_the_arms_joint_torques():
    model, _ = _wall_in_the_way()
    limits = model.actuator_forcerange[[model.actuator(j).id for j in JOINTS], 1]
    np.testing.assert_array_equal(limits, [40, 80, 40, 20, 20, 20])
    np.testing.assert_array_equal(arm_description().torque_max, limits)


def test_without_a_monitor_the_arm_presses_into_the_wood_to_its_torque_limit():
    arm, forces = _arm(None)
    q0 = arm.joint_positions()
    arm.follow(_swing(arm, q0, q0 + SWING))
    assert max(forces) > 3 * LIMIT


@pytest.mark.parametrize("speed", [0.628, 0.05])
def test_the_monitor_stops_the_arm_at_its_threshold_plus_one_step(speed):
    arm, forces = _arm(LIMIT)
    q0 = arm.joint_positions()
    result = arm.follow(_swing(arm, q0, q0 + SWING, speed))
    assert not result.completed and result.contact_fault
    assert result.reason.startswith(ARM_CONTACT) and "at the tool" in result.reason
    stop = len(forces) - 1 - int(round(CONTACT_HOLD / arm.world.timestep))
    assert forces[stop] > 0.5 * LIMIT  # it stopped in contact, not before
    step = forces[stop] - forces[stop - 1]
    assert max(forces[: stop + 1]) <= LIMIT + max(step, 0.0) + 1.0
    arm.world.step(500)  # held where it stopped: the push relaxes, nothing builds up
    assert max(forces[stop + 1:]) <= forces[stop] + 1.0
    assert forces[-1] < 0.5 * LIMIT


def test_a_branch_pressing_on_the_stopped_arm_moves_it_instead_of_loading_it():
    # A branch swaying in at 0.1 m/s presses on after the stop; an arm that held stiffly
    # against it took about 37 N from it during the hold.
    world = _branch_swaying_in(0.1)
    arm = SimArm(world, joint_names=JOINTS, contact_force=LIMIT, contact_site="attachment_site")
    forces: list[float] = []
    world.add_hook(after=lambda w: forces.append(_net_force_on_arm(w.model, w.data)))
    q0 = arm.joint_positions()
    result = arm.follow(_swing(arm, q0, q0 + SWING, 0.2))
    assert result.contact_fault, result.reason
    stop = len(forces) - 1 - int(round(CONTACT_HOLD / world.timestep))
    assert forces[stop] > 0.5 * LIMIT
    step = forces[stop] - forces[stop - 1]
    assert max(forces[stop + 1:]) > 0.9 * LIMIT  # the branch pressed on the held arm
    assert max(forces[stop + 1:]) <= LIMIT + max(step, 0.0) + 1.0


def test_after_the_fault_the_arm_can_back_out_of_the_contact():
    arm, forces = _arm(LIMIT)
    q0 = arm.joint_positions()
    assert arm.follow(_swing(arm, q0, q0 + SWING)).contact_fault
    back = arm.follow(_swing(arm, arm.joint_positions(), q0))
    assert back.completed, back.reason
    assert forces[-1] == pytest.approx(0.0, abs=1e-9)


def test_the_tool_wrench_is_the_least_squares_one_along_a_path_into_a_singularity():
    rng = np.random.default_rng(3)
    solve = ToolWrench()
    J = rng.normal(size=(6, 6))
    singular = J.copy()
    singular[5] = singular[4]  # two equal rows: rank 5
    for s in np.linspace(0.0, 1.0, 200):  # a smooth path from a regular J to a singular one
        Js = (1 - s) * J + s * singular
        tau = rng.normal(size=6)
        expected = np.linalg.lstsq(Js.T, tau, rcond=SINGULAR_RCOND)[0]
        np.testing.assert_allclose(solve(Js, tau), expected, rtol=1e-6, atol=1e-9)
    assert solve._reference is not None and solve._reference[1] < 1e-12  # ended singular


def test_a_motion_starts_from_the_target_the_servos_hold():
    arm, _ = _arm(LIMIT)
    q0 = arm.joint_positions()
    assert arm.follow(_swing(arm, q0, q0 + SWING)).contact_fault
    held = arm.data.ctrl[arm.ctrl_index].copy()  # where it stopped; the wood pushed it back
    gap = float(np.max(np.abs(held - arm.joint_positions())))
    assert gap > 5e-4  # a jump to the measured angles would move the arm this much
    first: list[np.ndarray] = []
    arm.world.add_hook(before=lambda w: first or first.append(w.data.ctrl[arm.ctrl_index].copy()))
    assert arm.follow(_swing(arm, arm.joint_positions(), q0)).completed
    assert float(np.max(np.abs(first[0] - held))) < 0.1 * gap


def test_the_contact_fault_reports_the_force_on_the_tool_pointing_away_from_the_wood():
    arm, _ = _arm(LIMIT)
    q0 = arm.joint_positions()
    result = arm.follow(_swing(arm, q0, q0 + SWING))
    assert result.contact_fault and result.contact_force is not None
    model, data = arm.model, arm.data
    base = model.body_parentid[model.jnt_bodyid[model.joint(JOINTS[0]).id]]
    force_world = data.xmat[base].reshape(3, 3) @ result.contact_force  # base frame -> world
    assert np.linalg.norm(force_world) > LIMIT  # the force that stopped it, not the relaxed one
    wood = data.geom_xpos[model.geom("wood").id]
    tool = data.geom_xpos[model.geom("link_6_collision").id]
    away = (tool - wood) / np.linalg.norm(tool - wood)
    assert force_world @ away > 0.5 * np.linalg.norm(force_world)  # away from the block
    assert arm.follow(_swing(arm, arm.joint_positions(), q0)).contact_force is None
