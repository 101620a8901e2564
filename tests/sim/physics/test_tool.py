"""The tool plant, its driver, the capture measure, suction, clogging and purge, in testbeds."""

import mujoco
import numpy as np
import pytest
from outcome_scenes import SCENES, TWIG, H

from control.geometry import mat_to_quat
from control.interfaces import EndEffector, EndEffectorState
from hardware.endeffector import CommandRejected
from sim.config import PhysicsConfig, SceneConfig
from sim.drivers.firmware_io import PA_PER_PSI
from sim.physics.capture import measure_capture
from sim.physics.suction import SPEED_LIMIT
from sim.testbed import build_testbed, cut_when_ready, hanging_leaf, twig
from sim.tree import LeafSpec


@pytest.fixture(scope="module")
def leaf():
    return hanging_leaf(0, [0.0, 0.0, H])


def _bed(ee, leaf, physics=None, firmware=True):
    return build_testbed(ee, [leaf], [TWIG], physics, firmware=firmware)


def test_electrical_plant_drives_the_servo_and_reads_its_angle(leaf):
    bed = _bed("electrical", leaf, firmware=False)
    plant = bed.physics.plant
    assert plant.command_servo(10.0) == pytest.approx(plant.servo_closed)  # clipped
    bed.world.sleep(0.4)
    assert plant.servo_angle() == pytest.approx(plant.servo_closed, abs=0.02)
    assert plant.stroke_fraction() == pytest.approx(1.0, abs=0.03)
    plant.set_servo_torque_limit(1.0)
    assert bed.world.model.actuator_forcerange[plant.tool.actuator, 1] == 1.0
    with pytest.raises(ValueError, match="only the pneumatic"):
        plant.set_valve(True)


def test_pneumatic_plant_pressure_switch_and_flow(leaf):
    bed = _bed("pneumatic", leaf, PhysicsConfig(supply_pressure=400000), firmware=False)
    plant = bed.physics.plant
    assert plant.supply_pressure() == 400000 and plant.line_pressure() == 0.0
    plant.set_valve(True)
    bed.world.sleep(0.3)
    assert plant.line_pressure() == pytest.approx(400000, rel=0.01)  # 30 ms lag, settled
    assert plant.limit_switch() and plant.stroke() == pytest.approx(plant.stroke_closed, abs=2e-3)
    plant.set_valve(False)
    bed.world.sleep(0.5)
    assert not plant.limit_switch() and plant.line_pressure() < 1000
    assert 0.0065 < plant.suction_flow() < 0.008  # about 450 L/min through the 10 mm duct
    plant.set_suction(False)
    assert plant.suction_flow() == 0.0
    with pytest.raises(ValueError, match="only the electrical"):
        plant.servo_angle()


def test_the_firmware_cuts_when_ready_and_faults_when_the_stroke_stalls(leaf):
    bed = _bed("pneumatic", leaf, PhysicsConfig(supply_pressure=40000))  # below the springs
    ee = bed.end_effector
    assert isinstance(ee, EndEffector)
    with pytest.raises(CommandRejected):
        ee.cut()  # not armed
    _arm(bed)
    ee.cut()
    bed.world.sleep(0.8)
    status = ee.status()
    assert status.state is EndEffectorState.FAULT and "stall" in status.detail.lower()
    ee.firmware.io.regulator_psi = 700000 / PA_PER_PSI  # the regulator turned up
    _arm(bed)
    ee.cut()
    bed.world.sleep(0.8)
    assert ee.status().state is EndEffectorState.READY and ee.firmware.device.machine.retained == 1


def _arm(bed, seconds=3.0):
    """Arms the tool and waits (simulated time) until it is ready: the tank charges first."""
    bed.end_effector.arm()
    for _ in range(int(seconds / 0.01)):
        if bed.end_effector.status().ready:
            return
        bed.world.sleep(0.01)
    raise AssertionError(f"not ready: {bed.end_effector.status().detail}")


def test_capture_is_measured_from_the_leaf_line_in_the_opening(leaf):
    bed = _bed("electrical", leaf)
    cd = bed.physics.tool.cutter_depth
    bed.place(np.array([0.0, 0.0, leaf.blade_base[2] + 0.01 - cd]))
    state = measure_capture(bed.physics.tool, bed.leaves, bed.world.data, 0)
    assert state.captured and state.crossing == "petiole"
    assert state.stem_at_plane == pytest.approx(0.01, abs=1e-4)
    assert state.blade_inside_fraction == pytest.approx(1.0, abs=0.01)
    bed.place(np.array([0.05, 0.0, leaf.blade_base[2] + 0.01 - cd]))  # beside the leaf
    assert not measure_capture(bed.physics.tool, bed.leaves, bed.world.data, 0).captured
    bed.place(np.array([0.0, 0.0, leaf.tip[2] - 0.02]))  # below the tip
    away = measure_capture(bed.physics.tool, bed.leaves, bed.world.data, 0)
    assert away.crossing == "none" and not away.tip_inside and not away.captured


def _flat_leaf() -> LeafSpec:
    """A leaf sticking out along +x, blade face up, its tip half over the tool."""
    R = np.eye(3)  # midrib +x, across +y, normal +z
    p0 = np.array([-0.06, 0.0, H])
    base = p0 + [0.03, 0.0, 0.0]
    return LeafSpec(0, 0, p0, base, base + [0.045, 0.0, 0.0], R, 0.09, 0.048, 0.03, 0.0, 0.0,
                    "elliptic", "healthy", np.array([0.2, 0.45, 0.12]))


def test_suction_pulls_a_blade_broadside_to_the_inflow_toward_the_opening():
    leaf = _flat_leaf()
    drop = {}
    for on in (True, False):
        bed = build_testbed("pneumatic", [leaf], [twig(0, [-0.06, -0.03, H], [-0.06, 0.03, H])])
        bed.physics.plant.set_suction(on)
        bed.place(np.array([0.045, 0.0, H - 0.01]))  # 1 cm under the blade's tip half
        bed.world.sleep(0.5)
        drop[on] = leaf.tip[2] - bed.leaves.ground_truth(bed.world.data)[0].tip[2]
    assert drop[True] > 0.003 and abs(drop[False]) < 1e-4


def _tip_beside_the_opening(suction: bool):
    """A hanging leaf whose tip is 15 mm off the opening's axis (5 mm past its 20 mm side):
    the tool rises until the tip is 1 mm in front of the nose, waits, then rises 4 mm more.

    Returns the tip in the opening frame after the wait [m], and whether it is inside the
    chamber 0.5 s and 1.5 s after the last rise.
    """
    off = 0.015
    leaf = hanging_leaf(0, [0.0, off, H])
    bed = build_testbed("pneumatic", [leaf], [twig(0, [-0.06, off, H + 0.004],
                                                   [0.06, off, H + 0.004])])
    tool, data = bed.physics.tool, bed.world.data
    start = np.array([0.0, 0.0, leaf.tip[2] - 0.01])
    near = np.array([0.0, 0.0, leaf.tip[2] - 0.001])
    bed.place(start)
    bed.physics.plant.set_suction(suction)
    bed.move(start, near, 0.08, settle=1.0)

    def tip():
        return tool.to_opening(data, bed.leaves.ground_truth(data)[0].tip)

    waited = tip()
    bed.move(near, near + [0.0, 0.0, 0.004], 0.08, settle=0.5)
    held = [bool(tool.inside_chamber(tip()))]
    bed.world.sleep(1.0)
    return waited, held + [bool(tool.inside_chamber(tip()))]


def test_suction_draws_a_tip_15_mm_off_the_axis_over_the_opening_and_holds_it_inside():
    half_y = 0.010  # the opening's short side is 20 mm
    tip, held = _tip_beside_the_opening(True)
    assert abs(tip[1]) < half_y and held == [True, True]
    tip, held = _tip_beside_the_opening(False)
    assert abs(tip[1]) > half_y + 0.004 and held == [False, False]


def test_leaves_retained_at_the_back_of_the_cavity_clog_the_duct_and_a_purge_clears_it():
    """Four leaves cut one after another, the tool moving from one to the next: the tips of
    those retained stand on the back wall across the duct mouth's curtain."""
    xs = (-0.045, -0.015, 0.015, 0.045)
    leaves = [hanging_leaf(i, [x, 0.0, H], width=0.03) for i, x in enumerate(xs)]
    bed = build_testbed("pneumatic", leaves, [twig(0, [-0.09, 0, H + 0.004],
                                                   [0.09, 0, H + 0.004])])
    plant, depth = bed.physics.plant, bed.physics.tool.cutter_depth
    low = leaves[0].tip[2] - 0.02
    here = np.array([xs[0], 0.0, low])
    bed.place(here)
    ee = bed.end_effector
    ee.arm()
    flows = [plant.suction_flow()]
    for leaf, x in zip(leaves, xs, strict=True):
        below, cut = np.array([x, 0.0, low]), np.array([x, 0.0, leaf.blade_base[2] + 0.01 - depth])
        bed.move(here, below, 0.1, settle=0.1)
        bed.move(below, cut, 0.08, settle=0.2)
        cut_when_ready(ee, bed.world)
        bed.world.sleep(0.3)
        bed.move(cut, below, 0.1, settle=0.5)
        here = below
        flows.append(plant.suction_flow())
    assert len(plant.retained_leaves()) == 4
    assert flows[0] > flows[1] and min(flows[3:]) < 0.7 * flows[0]
    ee.purge()  # blown out of the cavity, the back wall clear (one may stick by the opening)
    bed.world.sleep(1.5)
    assert len(plant.retained_leaves()) <= 1
    assert plant.suction_flow() == pytest.approx(flows[0], rel=0.02)


def test_a_blade_across_the_duct_mouth_clogs_the_suction(leaf):
    bed = _bed("pneumatic", leaf)
    plant, suction, world = bed.physics.plant, bed.physics.suction, bed.world
    bed.place(np.array([0.0, 0.0, 0.5]))
    free = plant.suction_flow()
    k = bed.leaves.sever(world.data, 0, leaf.center)
    slot = bed.leaves.pool.ids[k]
    adr = world.model.jnt_qposadr[slot.free]
    port = world.data.site_xpos[bed.physics.tool.suction_port]
    for height, covered in ((0.001, True), (0.01, False)):  # on the mouth, or 1 cm above it
        world.data.qpos[adr:adr + 3] = port + [0.0, 0.0, height]
        world.data.qpos[adr + 3:adr + 7] = [1.0, 0.0, 0.0, 0.0]  # blade face-on to the duct
        mujoco.mj_forward(world.model, world.data)
        assert list(plant.retained_leaves()) == [0]
        assert (suction.mouth_covered() > 0.9) == covered
    world.data.qpos[adr:adr + 3] = port + [0.0, 0.0, 0.001]
    mujoco.mj_forward(world.model, world.data)
    suction._next = 0.0
    suction._update(world)
    assert plant.suction_flow() < 0.3 * free  # only the leak passes
    world.data.qpos[adr + 3:adr + 7] = mat_to_quat(np.array([[0, 0, 1.0], [0, 1.0, 0],
                                                             [-1.0, 0, 0]]))  # edge-on
    mujoco.mj_forward(world.model, world.data)
    assert suction.mouth_covered() < 0.1


def _deepest_into_a_wall(limit: float | None) -> float:
    """How far the clean scene's retained leaf's boxes went past the cavity's side walls'
    inner faces [m], the suction drawing it in at the twin's step (None: the twin's limit)."""
    bed, start, end = SCENES["clean"].build("pneumatic")
    assert bed.world.timestep == SceneConfig().timestep
    if limit is not None:
        bed.physics.air.limits[bed.physics.air.fields.index(bed.physics.suction.cavity_field)] \
            = limit
    tool, data, pool = bed.physics.tool, bed.world.data, bed.leaves.pool
    deepest = [0.0]

    def measure(world):
        for ids in (ids for ids, i in zip(pool.ids, pool.leaf_of_slot, strict=True) if i >= 0):
            local = tool.to_opening(data, data.geom_xpos[list(ids.boxes)])
            past = np.abs(local[:, 1]) - tool.chamber.inner_y
            within = (local[:, 2] < 0.0) & (np.abs(local[:, 0]) < tool.chamber.inner_x)
            if within.any():
                deepest[0] = max(deepest[0], float(past[within].max()))

    bed.world.add_hook(after=measure)
    record = bed.attempt(0, start, end)
    assert record.outcome == "clean" and record.retained
    return deepest[0]


def test_the_suction_draws_a_severed_leaf_in_no_faster_than_the_cavitys_walls_hold_it():
    # a box lies against a wall: its half thickness and the contact's give, about a millimetre
    assert _deepest_into_a_wall(None) < 0.0015
    # drawn in at the inflow's 6 m/s, a box passes the 4 mm bottom wall
    assert _deepest_into_a_wall(np.inf) > 0.005


def test_a_purge_blows_the_retained_leaf_out_of_the_cavity():
    bed, start, end = SCENES["clean"].build("pneumatic")
    record = bed.attempt(0, start, end)
    assert record.outcome == "clean" and record.retained
    bed.end_effector.purge()
    bed.world.sleep(1.0)
    assert len(bed.physics.plant.retained_leaves()) == 0


def test_a_purge_blows_a_leaf_lying_on_the_duct_mouth_out_at_a_bounded_speed():
    """The retained leaf moved along the cavity until its deepest box lies 1.5 mm off the back
    wall on the duct's axis, as bench trial 20 of the pneumatic preset had one: the purge's
    jet there is 600 m/s. Before the cavity's air had a speed limit this diverged."""
    bed, start, end = SCENES["clean"].build("pneumatic")
    assert bed.attempt(0, start, end).retained
    model, data, tool = bed.world.model, bed.world.data, bed.physics.tool
    slot = bed.leaves.pool.ids[int(np.flatnonzero(bed.leaves.pool.leaf_of_slot >= 0)[0])]
    boxes = list(slot.boxes)
    local = tool.to_opening(data, data.geom_xpos[boxes])
    deep = local[np.argmin(local[:, 2])]
    shift = np.array([-deep[0], -deep[1], 0.0015 - tool.chamber.depth - deep[2]])
    adr = model.jnt_qposadr[slot.free]
    data.qpos[adr:adr + 3] += data.site_xmat[tool.opening].reshape(3, 3) @ shift
    mujoco.mj_forward(model, data)
    bodies = sorted({int(model.geom_bodyid[g]) for g in boxes})
    mass = model.body_mass[bodies]
    fastest = [0.0]  # [m/s] the leaf's centre of mass while it is wholly in the cavity

    def measure(world):
        if tool.inside_chamber(tool.to_opening(data, data.geom_xpos[boxes])).all():
            cvel = data.cvel[bodies]  # about the root's subtree centre of mass
            offset = data.xipos[bodies] - data.subtree_com[model.body_rootid[bodies]]
            velocity = mass @ (cvel[:, 3:] + np.cross(cvel[:, :3], offset)) / mass.sum()
            fastest[0] = max(fastest[0], float(np.linalg.norm(velocity)))

    bed.world.add_hook(after=measure)
    bed.end_effector.purge()
    bed.world.sleep(1.0)
    assert len(bed.physics.plant.retained_leaves()) == 0
    # The limit bounds each box's push; the fold's swing and the walls add (3.2 m/s here).
    assert 0.5 < fastest[0] < 2.0 * SPEED_LIMIT


def test_an_air_field_needs_a_positive_speed_limit(leaf):
    bed = _bed("pneumatic", leaf, firmware=False)
    with pytest.raises(ValueError, match="speed limit must be > 0"):
        bed.physics.air.add(bed.physics.suction.cavity_field, 0.0)


def test_wind_sways_the_hinged_leaves_the_same_way_for_the_same_seed(leaf):
    from sim.config import WindConfig

    wind = PhysicsConfig(wind=WindConfig(mean_speed=3.0, gust_std=1.0))
    tips = []
    for seed in (0, 0, 1):
        bed = build_testbed("electrical", [leaf], [TWIG], wind, seed)
        bed.place(np.array([0.0, 0.0, 0.3]))  # the tool well out of the way
        bed.world.sleep(1.0)
        tips.append(bed.leaves.ground_truth(bed.world.data)[0].tip)
    assert np.linalg.norm(tips[0] - leaf.tip) > 0.002  # a 3 m/s breeze moves a leaf
    np.testing.assert_array_equal(tips[0], tips[1])
    assert np.linalg.norm(tips[0] - tips[2]) > 1e-5


@pytest.mark.parametrize("ee", ["electrical", "pneumatic"])
def test_the_razor_closes_the_whole_opening_against_its_support(leaf, ee):
    """The edge spans the opening's long side and, closed, passes the support's face: a part
    inside the opening cannot slide off the edge's end, and is cut against the support."""
    bed = _bed(ee, leaf, firmware=False)  # the leaf hangs above the tool: nothing to cut
    tool, cut, world, plant = bed.physics.tool, bed.physics.cut, bed.world, bed.physics.plant
    assert tool.razor_half_length >= tool.chamber.half_x
    if ee == "electrical":
        plant.command_servo(plant.servo_closed)
    else:
        plant.set_valve(True)
    world.sleep(0.4)
    centre, travel, _, _ = cut.edge(world.data)
    gap = (tool.support_face(world.model, world.data, travel) - centre) @ travel
    assert plant.stroke_fraction() > 0.95
    assert -0.005 < gap < 0.0  # past the face, into the bottom gate's slot or the blade cavity
