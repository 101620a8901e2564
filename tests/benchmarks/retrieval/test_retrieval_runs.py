"""The retrieval benchmark end to end on a small twin (two trials, the nearest leaf of each).

`leaftwin bench` runs them serially with a Rerun recording and writes the tables, results.json
and the figures; the same config then runs in worker processes and as Ray tasks, which must give
the identical stages, rates and failure reasons (and the recording must not change them):

    leaftwin bench --config small.toml --seed 0 --out DIR --rerun-save DIR/run.rrd
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from small_twin import small_config, small_preset

from benchmarks.retrieval import run
from leaftwin.cli import main

COMPARED = ("stages", "rates", "failure_reasons")


def _outcomes(results):
    return [[(a["outcome"], a["plan_reason"], a["truth"]["leaf"]) for a in t["attempts"]]
            for t in results["per_trial"]]


@pytest.fixture(scope="module")
def preset(tmp_path_factory):
    return small_preset(tmp_path_factory.mktemp("preset"), trials=2)


@pytest.fixture(scope="module")
def config(preset):
    return small_config(preset)


@pytest.fixture(scope="module")
def serial(preset, tmp_path_factory):
    pytest.importorskip("rerun", reason="the Rerun SDK is not installed (the viz extra)")
    folder = tmp_path_factory.mktemp("bench")
    out, rrd = folder / "out", folder / "run.rrd"
    code = main(["bench", "--config", str(preset), "--out", str(out), "--rerun-save", str(rrd)])
    assert code == 0
    return json.loads((out / "results.json").read_text()), out, rrd


def test_the_command_writes_results_and_figures(serial):
    results, out, _ = serial
    for key in ("stages", "rates", "timing", "failure_reasons", "sim_time_s", "wall_time_s",
                "config", "seed", "prediction", "per_trial"):
        assert key in results
    assert results["stages"]["potential"] == sum(len(t["attempts"])
                                                 for t in results["per_trial"]) == 2
    assert results["pending"] == []  # the capture and cut stages come from the physics
    stages = results["stages"]
    assert stages["viable"] >= stages["captured"] >= stages["cut"] >= stages["clean"]
    scored = [a for t in results["per_trial"] for a in t["attempts"] if a["viable"]]
    assert all(a["physics_outcome"] and a["physics_cause"] is not None for a in scored)
    assert results["timing"]["clock"]["motion"] == "simulated time"
    assert [t["trial"] for t in results["per_trial"]] == [0, 1] and results["sim_time_s"] > 0
    for name in ("funnel", "times", "trials", "prediction", "trial"):
        assert (out / f"{name}.png").stat().st_size > 5_000


def test_the_recording_passes_rerun_verify(serial):
    rrd = serial[2]
    cli = Path(sys.executable).with_name("rerun")
    cli = str(cli) if cli.exists() else shutil.which("rerun")
    if cli is None:
        pytest.skip("the rerun command line is not installed (the viz extra)")
    done = subprocess.run([cli, "rrd", "verify", str(rrd)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and rrd.stat().st_size > 10_000, done.stderr


@pytest.mark.slow
def test_workers_give_the_serial_results(serial, config):
    results, _ = run(dataclasses.replace(config, bench=dataclasses.replace(config.bench,
                                                                           workers=2)))
    for key in COMPARED:
        assert results[key] == serial[0][key]
    assert _outcomes(results) == _outcomes(serial[0])


@pytest.mark.slow
def test_ray_tasks_give_the_serial_results(serial, config):
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'ray>=2.9')")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results, _ = run(dataclasses.replace(config, ray="auto"))
    finally:
        ray.shutdown()
    for key in COMPARED:
        assert results[key] == serial[0][key]
    assert _outcomes(results) == _outcomes(serial[0])


def test_a_viewer_with_workers_is_refused_before_any_work(tmp_path, capsys):
    code = main(["bench", "--trials", "1", "--workers", "2", "--rerun-save",
                 str(tmp_path / "x.rrd"), "--out", str(tmp_path / "out")])
    assert code == 2 and "without --workers" in capsys.readouterr().err
    assert not (tmp_path / "out").exists() and not (tmp_path / "x.rrd").exists()


def test_a_bad_bench_section_names_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[bench]\ndistance = [0.4, 0.2]\n")
    assert main(["bench", "--config", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "bad.toml [bench]" in capsys.readouterr().err and not (tmp_path / "o").exists()


def _keys(value, path=""):
    if isinstance(value, dict):
        for k, v in value.items():
            yield f"{path}/{k}", k
            yield from _keys(v, f"{path}/{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _keys(v, f"{path}/{i}")


def test_seed_means_the_random_seed_alone_in_the_results(serial):
    results = serial[0]
    assert results["seed"] == 0
    named = [path for path, key in _keys(results) if "seed" in key.lower() and key != "seed"]
    assert named == []
    assert any("paper" in key for _, key in _keys(results["prediction"]))
