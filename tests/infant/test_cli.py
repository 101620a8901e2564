"""The `leaftwin infant` commands end to end on a tiny dataset; JSON holds what is printed."""

import argparse
import json

import pytest

from leaftwin.commands import infant


def _run(*argv):
    parser = argparse.ArgumentParser()
    infant.register(parser.add_subparsers())
    args = parser.parse_args(["infant", *argv])
    return args.func(args)


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("infant") / "data"
    assert _run("synth", "--out", str(out), "--videos", "8", "--seed", "1") == 0
    return out


def test_synth_writes_the_format_and_a_summary(data_dir):
    assert {p.name for p in data_dir.iterdir()} >= {
        "boxes.csv",
        "reaches.csv",
        "videos.csv",
        "summary.json",
    }
    summary = json.loads((data_dir / "summary.json").read_text())
    assert summary["summary"]["videos"] == 8 and summary["subjects"]


def test_train_then_evaluate(data_dir, tmp_path, capsys):
    model = tmp_path / "m.pt"
    assert (
        _run(
            "train",
            "--model",
            "babynet",
            "--data",
            str(data_dir),
            "--out",
            str(model),
            "--epochs",
            "3",
            "--seed",
            "0",
        )
        == 0
    )
    report = json.loads(model.with_suffix(".json").read_text())
    assert report["params"] > 0 and report["epochs_run"] == 3
    assert (
        _run(
            "evaluate",
            "--model",
            str(model),
            "--data",
            str(data_dir),
            "--json",
            str(tmp_path / "e.json"),
            "--split",
            "all",
        )
        == 0
    )
    printed = capsys.readouterr().out
    result = json.loads((tmp_path / "e.json").read_text())
    for key in (
        "accuracy",
        "precision",
        "recall",
        "auc",
        "onset_error_frames_median",
        "offset_error_frames_median",
        "hand_accuracy",
        "edit",
        "f1@10",
        "f1@25",
        "f1@50",
        "recall_by_duration",
        "params",
    ):
        assert key in result
    assert f"{result['params']}" in printed and result["frames"] > 0


def test_sweep_and_import(data_dir, tmp_path):
    assert (
        _run(
            "sweep",
            "--data",
            str(data_dir),
            "--out",
            str(tmp_path),
            "--epochs",
            "2",
            "--batches",
            "8",
            "full",
            "--hiddens",
            "4",
        )
        == 0
    )
    rows = json.loads((tmp_path / "sweep.json").read_text())["rows"]
    assert [(r["batch"], r["hidden"]) for r in rows] == [(8, 30), (None, 30), (None, 4)]
    from perception.infant import load_dataset, write_coco

    write_coco(load_dataset(data_dir), tmp_path / "a.json")
    assert (
        _run(
            "import",
            "--coco",
            str(tmp_path / "a.json"),
            "--videos",
            str(data_dir / "videos.csv"),
            "--out",
            str(tmp_path / "imported"),
        )
        == 0
    )
    assert load_dataset(tmp_path / "imported").reaches == load_dataset(data_dir).reaches


def test_bad_batch_is_refused():
    with pytest.raises(SystemExit):
        _run("train", "--model", "mlp", "--data", "x", "--out", "y", "--batch", "zero")
