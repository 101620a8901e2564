"""`leaftwin profile`: a trial's CPU time by component, and the bare rate of its scene."""

import json

import mujoco
import numpy as np

from benchmarks.speed.profile import Timers, _hook_name, bare_rate, built_copy
from leaftwin.cli import main
from sim.world import World

PRESET = """
[scene]
setting = "indoor"
ee = "pneumatic"
camera_resolution = [424, 240]

[bench.sequencer]
max_queue = 1
"""


def test_a_profiled_trial_accounts_for_its_cpu_time(tmp_path, capsys):
    preset = tmp_path / "small.toml"
    preset.write_text(PRESET)
    path = tmp_path / "profile.json"
    assert main(["profile", "--config", str(preset), "--trials", "1", "--json", str(path)]) == 0
    report = json.loads(path.read_text())
    parts = report["components"]
    for name in ("physics step (mj_step)", "rendering", "detection", "planning", "scene build",
                 "contact monitor", "leaves along a motion"):
        assert parts[name]["cpu_s"] > 0 and parts[name]["calls"] >= 1, name
    assert any(name.startswith("hook: FirmwareInTheLoop") for name in parts)
    assert abs(sum(p["cpu_s"] for p in parts.values()) - report["cpu_s"]) < 1e-6
    assert report["bare_mj_step_real_time_factor"] > report["whole_trial_real_time_factor"] > 0
    inside = report["in_trial_mj_step"]
    assert inside["calls"] == parts["physics step (mj_step)"]["calls"]
    assert inside["real_time_factor"] > 0
    motions = report["motions"]
    assert motions["count"] >= 1
    assert 0 <= motions["hinged_mean"] <= motions["touchable_mean"] + motions["neighbours_mean"]
    out = capsys.readouterr().out
    assert "bare mj_step of the same scene as built" in out
    assert "mj_step inside the trial" in out and "goal 60 % of that bare rate" in out


_BALL = """<mujoco><worldbody><body><freejoint/><geom size=".1"/></body></worldbody></mujoco>"""


def test_the_bare_rate_steps_a_copy_of_the_scene_as_it_was():
    model = mujoco.MjModel.from_xml_string(_BALL)
    data = mujoco.MjData(model)
    built = built_copy(model, data)  # the ball at rest where it was built
    mujoco.mj_step(model, data)
    model.geom_size[0, 0] = 0.5  # the trial goes on changing the model and the state
    for _ in range(50):
        mujoco.mj_step(model, data)
    assert built[0].geom_size[0, 0] == 0.1 and built[1].time == 0.0
    rate = bare_rate(*built, steps=10)
    assert rate["steps"] == 10 and rate["real_time_factor"] > 0
    assert np.isclose(built[1].time, 10 * model.opt.timestep)  # stepped from where it was built


def test_timers_count_calls_and_keep_the_result():
    timers = Timers()
    add = timers.wrap("add", lambda a, b: a + b)
    assert add(2, 3) == 5 and add(1, 1) == 2
    assert timers.calls["add"] == 2 and timers.seconds["add"] >= 0


def test_hooks_are_named_by_their_owner():
    class Ledger:
        def record(self, world):
            return world

    assert _hook_name(Ledger().record).endswith("Ledger.record")


def test_wrap_hooks_wraps_every_step_hook_and_keeps_them_running():
    world = World(mujoco.MjModel.from_xml_string(_BALL))
    seen, wrapped = [], []
    world.add_hook(before=lambda w: seen.append("before"), after=lambda w: seen.append("after"))

    def wrap(hook):
        def counted(w):
            wrapped.append(hook)
            return hook(w)
        return counted

    world.wrap_hooks(wrap)
    world.step(2)
    assert seen == ["before", "after"] * 2 and len(wrapped) == 4
    assert np.isclose(world.time, 2 * world.timestep)
