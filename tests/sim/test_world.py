"""The world: one step for every part, the simulated clock, hooks, reset."""

import mujoco
import numpy as np
import pytest

from control.interfaces import Clock
from sim.world import SimulationDiverged, World

PENDULUM = """<mujoco><option timestep="0.01"/><worldbody>
<body name="bob" pos="0 0 1"><joint name="swing" type="hinge" axis="0 1 0"/>
<geom type="sphere" size="0.05" pos="0 0 -0.5" mass="1"/></body></worldbody></mujoco>"""


@pytest.fixture()
def world():
    return World(mujoco.MjModel.from_xml_string(PENDULUM))


def test_sleep_advances_the_clock_by_whole_steps(world):
    assert isinstance(world, Clock)
    world.sleep(0.25)
    assert world.now() == pytest.approx(0.25)
    world.step(5)
    assert world.time == pytest.approx(0.30)


def test_hooks_run_around_every_step_in_order(world):
    calls = []
    world.add_hook(before=lambda w: calls.append(("before", round(w.time, 3))),
                   after=lambda w: calls.append(("after", round(w.time, 3))))
    world.step(2)
    assert calls == [("before", 0.0), ("after", 0.01), ("before", 0.01), ("after", 0.02)]


def test_reset_restores_the_state_and_tells_the_parts(world):
    resets = []
    world.add_hook(on_reset=lambda: resets.append(world.time))
    world.data.qpos[0] = 0.4
    world.sleep(0.5)
    world.reset()
    assert world.time == 0.0 and resets == [0.0]
    np.testing.assert_array_equal(world.data.qpos, world.model.qpos0)


@pytest.mark.parametrize("seconds", [-0.1, float("nan"), float("inf")])
def test_sleep_rejects_a_bad_duration(world, seconds):
    with pytest.raises(ValueError, match="finite duration"):
        world.sleep(seconds)


def test_a_diverged_state_stops_the_world_until_reset(world):
    after = []
    world.add_hook(after=lambda w: after.append(w.time))
    world.sleep(0.1)
    world.data.qvel[0] = np.inf  # what an exploding contact leaves behind
    with pytest.raises(SimulationDiverged, match=r"0\.100 s.*speed.*'swing'") as raised:
        world.step()
    assert raised.value.time == pytest.approx(0.1) and raised.value.joint == "swing"
    assert len(after) == 10  # the after-hooks never saw the reset state
    with pytest.raises(SimulationDiverged):  # nothing goes on from the jumped state
        world.sleep(0.05)
    world.reset()
    world.step(3)
    assert world.time == pytest.approx(0.03)
