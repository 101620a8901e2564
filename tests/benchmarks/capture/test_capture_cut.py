"""The capture-cut benchmark and its commands: a report of trials, clear errors, pictures."""

import json
import subprocess
import sys

import pytest

from benchmarks.capture.cut import CaptureCutConfig, format_report, rates, run
from benchmarks.capture.cut import report as capture_report
from leaftwin.cli import main
from sim.physics.outcome import OUTCOMES, AttemptRecord


@pytest.mark.slow
def test_one_attempt_in_the_twin_gives_a_complete_report():
    report = run(CaptureCutConfig(ee="electrical", trials=1, attempts_per_scene=1),
                 progress=False)
    assert set(report["outcomes"]) == set(OUTCOMES) and sum(report["outcomes"].values()) == 1
    attempt = report["attempts"][0]
    assert attempt["outcome"] in OUTCOMES and attempt["cause"]
    assert set(attempt["phase_times"]) == {"approach", "close", "drop"}
    assert attempt["hinged"] >= 1
    assert attempt["touchable"] <= attempt["hinged"] <= attempt["touchable"] + attempt["neighbours"]
    assert report["real_time_factor"] > 0 and report["time_per_attempt"]["simulated_s"] > 1.0
    assert report["dissertation"]["capture_rate"] == pytest.approx(27 / 39, abs=1e-3)
    json.dumps(report)  # JSON-safe
    assert "capture rate" in format_report(report)


def _record(target, outcome, stem=float("nan"), severed=(), collateral=()):
    return AttemptRecord(target=target, outcome=outcome, cause="pushed_away", captured=True,
                         stem_length=stem, severed=severed, impulse_target=0.0,
                         impulse_neighbours=0.0, impulse_leaf_on_target=0.0, impulse_wood=0.0,
                         collateral=collateral)


def test_the_report_counts_each_severed_leaf_once_in_words():
    records = [_record(1, "near_miss", 0.001, (1, 4), (4,)), _record(2, "not_captured"),
               _record(3, "clean", 0.009, (3,))]
    timing = {"simulated_s": 15.0, "wall_s": 5.0, "touchable": 3, "hinged": 3,
              "suction_flow_lpm": 230.0, "retained_before": 0, "scene": 0, "plan_wall_s": 0.1}
    plans = {"planned": 3, "not_viable": 0, "plan_wall_s": [0.1] * 3,
             "canopy": [{"scene": 0, "leaf_cover": 0.4, "ground_or_sky": 0.5,
                         "leaves_in_reach": 300, "candidates": 20}]}
    report = capture_report(CaptureCutConfig(ee="pneumatic", trials=3),
                            [(r, timing) for r in records], plans)
    assert report["rates"]["cut"] == 2 and report["collateral"] == 1
    assert report["stem_length"]["n"] == report["rates"]["cut"]  # the cut row's leaves
    text = format_report(report)
    assert "3 trials, one viable leaf each" in text and "attempt" not in text
    assert "near miss        1" in text and "not captured, pushed away: 1" in text
    assert "near_miss" not in text and "pushed_away" not in text
    assert "collateral       1" in text and "stem of the 2 cut leaves" in text


def test_rates_follow_the_seeds_definitions():
    table = rates({"clean": 4, "near_miss": 7, "mid_blade": 10, "not_captured": 12}, 39)
    assert table["captured"] == 27 and table["cut"] == 21
    assert table["capture_rate"] == pytest.approx(0.692, abs=1e-3)
    assert table["cut_rate"] == pytest.approx(0.778, abs=1e-3)
    assert table["clean_rate"] == pytest.approx(0.190, abs=1e-3)


def test_bad_arguments_and_outputs_fail_before_any_work(tmp_path, capsys):
    assert main(["capture-cut", "--json", str(tmp_path)]) == 2  # a folder, not a .json file
    assert main(["capture-cut", "--config", "no_such_preset", "--trials", "1"]) == 2
    assert "no config 'no_such_preset'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["capture-cut", "--trials", "0"])
    assert exit_info.value.code == 2
    (tmp_path / "file").write_text("x")
    assert main(["capture-pictures", "--out", str(tmp_path / "file")]) == 2
    assert list(tmp_path.iterdir()) == [tmp_path / "file"]


def test_the_module_entry_is_the_command():
    out = subprocess.run([sys.executable, "-m", "benchmarks.capture.cut", "--help"],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0 and "usage: leaftwin capture-cut" in out.stdout


@pytest.mark.slow
def test_the_pictures_are_written(tmp_path):
    assert main(["capture-pictures", "--out", str(tmp_path)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {"capture_electrical.png", "capture_pneumatic.png",
            "capture_severed_falling.png", "capture_pictures.json"} <= names
    assert all((tmp_path / n).stat().st_size > 20_000 for n in names if n.endswith(".png"))
