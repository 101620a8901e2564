"""What a new user meets: help that says what a command does and its defaults, a long run that
says what it will do and, without a terminal, a line per finished trial, and a hardware run
that names the flag it is missing."""

import argparse
import io

import pytest

from benchmarks.retrieval.progress import announce, plan_line
from leaftwin.cli import build_parser, main


def _commands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from _commands(sub, (*prefix, name))


def test_every_command_says_what_it_does_and_shows_its_defaults():
    commands = list(_commands(build_parser()))
    assert len(commands) > 30
    for name, sub in commands:
        assert sub.description, f"leaftwin {' '.join(name)} --help has no description"
        text = sub.format_help()
        for option in sub._actions:
            if option.option_strings and option.default not in (None, False, argparse.SUPPRESS):
                assert option.help and "default" in sub.formatter_class(
                    sub.prog)._get_help_string(option), (name, option.dest)
        assert "usage:" in text


def test_a_long_run_says_what_it_will_do():
    costs = {i: 60.0 for i in range(42)}  # a minute of CPU each
    line = plan_line(42, costs, 2, "", "indoor_pneumatic", "second_look")
    assert "42 trials of indoor_pneumatic" in line and "2 worker processes" in line
    assert "second_look" in line and "about 21 min" in line  # 42 minutes on 2 workers
    resumed = plan_line(42, {i: 60.0 for i in range(40)}, 1, "", "indoor_pneumatic", "paper")
    assert "40 trials" in resumed and "2 already finished" in resumed
    assert "about 40 min" in resumed


class _Pipe(io.StringIO):
    def isatty(self):
        return False


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_without_a_terminal_each_finished_trial_is_one_line():
    record = {"trial": 3, "state": "done", "sim_time_s": 12.5,
              "attempts": [{"viable": True, "captured": True}, {"viable": True, "captured": False},
                           {"viable": False, "captured": False}]}
    pipe, terminal = _Pipe(), _Terminal()
    announce(record, 4, 42, "about 12 min left", pipe)
    announce(record, 4, 42, "about 12 min left", terminal)
    assert pipe.getvalue() == ("trial 3 done: 3 detections, 2 viable, 1 captured, 12.5 s "
                               "simulated (4 of 42 trials, about 12 min left)\n")
    assert terminal.getvalue() == ""  # the progress bar shows it there


def test_run_hardware_without_a_hardware_preset_names_the_flag(capsys):
    assert main(["run", "--hardware"]) == 2
    err = capsys.readouterr().err
    assert "--config hardware" in err and "Traceback" not in err and err.count("\n") == 1


def test_the_named_hardware_preset_names_the_devices():
    from leaftwin.commands.field import _check_hardware_preset
    from leaftwin.config import load_preset

    _check_hardware_preset("hardware")  # the preset the error above sends the user to
    assert load_preset("hardware").hardware.rosbridge_url == "ws://localhost:9090"  # it parses


@pytest.mark.parametrize("command", [["bench"], ["capture-cut"], ["profile"]])
def test_help_opens_with_the_description(command, capsys):
    with pytest.raises(SystemExit):
        main([*command, "--help"])
    out = capsys.readouterr().out
    assert out.split("\n\n")[1].strip()  # the line after the usage


def test_perceive_eval_says_what_it_will_do_before_a_long_search():
    from benchmarks.perception.evaluate import EvalConfig
    from leaftwin.commands.perceive import _plan

    plain = _plan(EvalConfig(setting="indoor", frames=1))
    assert plain.startswith("perceive-eval: 1 view of the indoor twin") and "search" not in plain
    searched = _plan(EvalConfig(setting="field", frames=2, search=True, search_frames=3))
    assert "2 views" in searched and "3 views in each of 4 distance bands" in searched
