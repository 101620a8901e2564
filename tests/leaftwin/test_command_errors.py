"""A user mistake is one line naming what is wrong, exit 2, before any work, nothing written."""

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest

from leaftwin.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, env=None):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
                          timeout=300)


def test_help_works_where_mujoco_cannot_render():
    env = {"MUJOCO_GL": "glfw", "DISPLAY": "", "WAYLAND_DISPLAY": ""}
    done = _run("leaftwin", "--help", env=env)
    assert done.returncode == 0, done.stderr
    assert "infant" in done.stdout and "bench" in done.stdout


def test_a_benchmark_module_hands_over_to_the_cli():
    done = _run("benchmarks.approach.plan", "--help")
    assert done.returncode == 0 and "usage: leaftwin plan-bench" in done.stdout


def test_a_bad_preset_value_fails_before_the_benchmark(tmp_path, capsys):
    bad = tmp_path / "laser.toml"
    bad.write_text('[scene]\nee = "laser"\n')
    assert main(["bench", "--config", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "laser.toml [scene]" in err and "laser" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_an_unknown_preset_key_is_named(tmp_path, capsys):
    bad = tmp_path / "typo.toml"
    bad.write_text("[bench]\nsed = 1\n")
    assert main(["bench", "--config", str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "unknown key(s) ['sed']" in capsys.readouterr().err


@pytest.mark.parametrize("body, message", [
    ('[planner]\napproach_speed = "fast"\n',
     '[planner] approach_speed: expected a number, got "fast" (text)'),
    ("[bench]\ntrials = 2.5\n", "[bench] trials: expected a whole number, got 2.5 (a number)"),
    ("[bench]\nseed = true\n", "[bench] seed: expected a whole number, got true (true or false)"),
    ("[scene]\nee = 3\n", "[scene] ee: expected text, got 3 (a whole number)"),
    ("[bench]\ndistance = 0.3\n", "[bench] distance: expected a list of 2 numbers, got 0.3"),
    ('[bench]\ndistance = ["near", 0.3]\n',
     '[bench] distance: expected a list of 2 numbers, got ["near", 0.3] (a list of 2)'),
    ("[scene]\ncamera_resolution = [424.5, 240]\n",
     "[scene] camera_resolution: expected a list of 2 whole numbers"),
    ("[bench]\nsequencer = 3\n", "[bench] sequencer: expected a table, got 3 (a whole number)"),
    ('[bench.sequencer]\ncaptures = "two"\n',
     '[bench.sequencer] captures: expected a whole number, got "two" (text)'),
    ("[physics]\nsupply_pressure = \"high\"\n",
     '[physics] supply_pressure: expected a number or nothing (leave the key out), got "high"'),
    ("[physics]\nwind = 2\n", "[physics] wind: expected a table or nothing (leave the key out)"),
])
def test_a_config_type_error_says_in_words_what_was_expected_and_given(tmp_path, capsys,
                                                                         body, message):
    bad = tmp_path / "typed.toml"
    bad.write_text(body)
    assert main(["bench", "--config", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("leaftwin bench: error: typed.toml ") and message in err, err
    assert err.count("\n") == 1 and "Traceback" not in err and "NoneType" not in err


def test_a_negative_seed_names_the_argument(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "--seed", "-1"])
    assert exit_info.value.code == 2
    assert "argument --seed: must be >= 0" in capsys.readouterr().err


def test_an_argument_mistake_is_one_line(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "--trials", "x"])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == ("leaftwin bench: error: argument --trials: expected an "
                                       "integer, got 'x' (see leaftwin bench --help)\n")


def _commands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from _commands(sub, (*prefix, name))


@pytest.mark.parametrize("name", [" ".join(n) for n, _ in _commands(build_parser())])
def test_every_command_reports_a_usage_mistake_in_one_line(name, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([*name.split(), "--no-such-option"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"leaftwin {name}: error: ") and err.count("\n") == 1, err
    assert err.endswith(f"(see leaftwin {name} --help)\n") and "usage:" not in err


@pytest.mark.parametrize("argv, message", [
    (["scene", "--export", "{dir}"], "is a folder"),
    (["scene", "--export", "{dir}/scene.mjb"], "ending in .xml"),
    (["snapshot", "--out", "{dir}/s.npz", "--overview", "{dir}/o.jpg"], "ending in .png"),
    (["snapshot", "--out", "{file}/s.npz"], "is a file, not a folder"),
    (["plan-bench", "--n", "1", "--json", "{dir}"], "is a folder"),
    (["bench", "--out", "{file}"], "is a file; give a folder"),
])
def test_output_mistakes_are_reported_before_the_work(tmp_path, capsys, argv, message):
    a_file = tmp_path / "taken.txt"
    a_file.write_text("keep")
    argv = [a.format(dir=tmp_path, file=a_file) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken.txt"]
    assert a_file.read_text() == "keep"


@pytest.mark.parametrize("argv", [
    ["perceive", "{ply}", "--out", "/proc/leaftwin-out"],
    ["perceive", "{ply}", "--out", "/proc/self"],
    ["plan-bench", "--n", "1", "--json", "/proc/leaftwin.json"],
    ["bench", "--out", "/proc/leaftwin-out"],
])
def test_an_unwritable_output_fails_in_one_line_before_the_work(tmp_path, capsys, argv):
    if not Path("/proc").is_dir():
        pytest.skip("needs /proc: a folder even root cannot write in")
    ply = tmp_path / "tiny.ply"
    ply.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n0 0 0.3\n")
    assert main([a.format(ply=ply) for a in argv]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert "cannot write in" in err and "\n" not in err and "Traceback" not in err
    assert captured.out == "" and sorted(p.name for p in tmp_path.iterdir()) == ["tiny.ply"]


def test_sim_speed_runs_the_chosen_robot_and_records_its_config(tmp_path, capsys):
    path = tmp_path / "speed.json"
    assert main(["sim-speed", "--ee", "pneumatic", "--repeats", "1", "--seconds", "0.05",
                 "--frames", "1", "--json", str(path)]) == 0
    import json

    report = json.loads(path.read_text())
    assert {row["ee"] for row in report["settings"].values()} == {"pneumatic"}
    assert report["config"]["scene"]["ee"] == "pneumatic" and report["config"]["repeats"] == 1
    assert "pneumatic" in capsys.readouterr().out
