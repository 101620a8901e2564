"""`leaftwin capture-cut --faults SPEC` and `leaftwin field --faults SPEC`, as `bench` takes it.

The spec goes over the preset's `[faults]` into the run's config (the rig's drivers take it
from there, `sim.drivers.twin_rig`); a bad one is one line on stderr and exit 2, before any
output or work. capture-cut counts an attempt a fault cut short among its trials, so a run
whose scenes all fault still ends.
"""

from __future__ import annotations

import capture_fakes
import pytest

from benchmarks.capture import cut as cut_module
from leaftwin.cli import build_parser, main
from leaftwin.commands.field import _field_config
from leaftwin.config import load_preset
from sim.fault_config import KINDS


class _Ran(Exception):
    """Raised by the stand-in run once it has seen its config."""


def test_capture_cut_runs_with_the_parsed_faults(monkeypatch, tmp_path):
    seen = []

    def run(config, journal=None):
        seen.append(config)
        raise _Ran

    monkeypatch.setattr(cut_module, "run", run)
    with pytest.raises(_Ran):
        main(["capture-cut", "--trials", "1", "--faults", "sim_diverge=1e-5, link_loss=0.01",
              "--json", str(tmp_path / "cc.json")])
    faults = seen[0].faults
    assert (faults.sim_diverge, faults.link_loss, faults.frame_drop) == (1e-5, 0.01, 0.0)
    assert faults.active


def test_capture_cut_refuses_a_bad_fault_spec_in_one_line(tmp_path, capsys):
    out = tmp_path / "cc.json"
    assert main(["capture-cut", "--faults", "gremlins=1", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'gremlins=1' is not name=value" in err[0]
    assert main(["capture-cut", "--faults", "sim_diverge=2", "--json", str(out)]) == 2
    assert "sim_diverge is a probability" in capsys.readouterr().err
    assert not out.exists()


def test_field_takes_the_parsed_faults_over_the_presets():
    args = build_parser().parse_args(["field", "--out", "x", "--faults",
                                      "arm_fault=0.02,max_per_trial=1"])
    config = _field_config(args, load_preset("field"))
    assert (config.faults.arm_fault, config.faults.max_per_trial) == (0.02, 1)
    assert config.twin().faults == config.faults  # what each tree's rig is built with
    plain = _field_config(build_parser().parse_args(["field", "--out", "x"]),
                          load_preset("field"))
    assert not plain.faults.active


def test_field_refuses_a_bad_fault_spec_in_one_line_before_any_output(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["field", "--trees", "1", "--faults", "link_loss=nan", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "link_loss is a probability" in err[0]
    assert main(["field", "--faults", "link_loss", "--out", str(out)]) == 2
    assert "'link_loss' is not name=value" in capsys.readouterr().err
    assert not out.exists()


def _faulted_scene(scored: int):
    """A fake scene: `scored` attempts scored, then a fault ends the next and the scene."""
    def scene(config, index, left, bar):
        rows, plans = capture_fakes.fake_scene(config, index, min(left, scored), bar)
        ended = "SimulationDiverged: the simulation diverged" if len(rows) < left else None
        plans["faults"] = {"scene": index, "ended": ended, "strokes_while_link_down": 0,
                           "opportunities": dict.fromkeys(KINDS, 1),
                           "injected": {k: int(k == "sim_diverge") for k in KINDS}}
        return rows, plans
    return scene


def test_an_attempt_a_fault_cut_short_counts_among_the_trials(monkeypatch):
    monkeypatch.setattr(cut_module, "_scene", _faulted_scene(1))
    config = cut_module.CaptureCutConfig(trials=5, attempts_per_scene=3)
    report = cut_module.run(config, progress=False)  # ends: 3 scored, 2 cut short
    assert report["trials"] == 3 and len(report["faults"]["scenes_ended"]) == 2
    assert report["faults"]["injected"]["sim_diverge"] == 3
    assert "2 scenes ended by one" in cut_module.format_report(report)
    monkeypatch.setattr(cut_module, "_scene", _faulted_scene(0))
    with pytest.raises(ValueError, match="a fault ended each of the 5 trials"):
        cut_module.run(config, progress=False)
