"""`leaftwin profile`: a trial's CPU time by component, and the bare rate of its scene."""

import json

from benchmarks.speed.profile import Timers, _hook_name
from leaftwin.cli import main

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
    assert "bare mj_step of the same scene" in capsys.readouterr().out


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
