"""`leaftwin capture-cut --faults SPEC` and `leaftwin field --faults SPEC`, as `bench` takes it.

The spec goes over the preset's `[faults]` into the run's config (the rig's drivers take it
from there, `sim.drivers.twin_rig`); a bad one is one line on stderr and exit 2, before any
output or work.
"""

from __future__ import annotations

import pytest

from benchmarks.capture import cut as cut_module
from leaftwin.cli import build_parser, main
from leaftwin.commands.field import _field_config
from leaftwin.config import load_preset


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
