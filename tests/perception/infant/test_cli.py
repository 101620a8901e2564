"""The `leaftwin infant` commands end to end on a tiny dataset; JSON holds what is printed."""

import argparse
import io
import json
import sys
from pathlib import Path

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


def test_synth_prints_labelled_numbers(tmp_path, capsys):
    assert _run("synth", "--out", str(tmp_path), "--videos", "3", "--seed", "4") == 0
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())["summary"]
    assert f"videos: 3, subjects: {summary['subjects']}, reaches: {summary['reaches']}" in printed
    assert "reaches by hand: left" in printed and "duration shares" in printed
    assert "{" not in printed  # no raw JSON


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_training_shows_a_progress_bar_on_a_terminal_only(data_dir, tmp_path, capsys, monkeypatch):
    argv = ["train", "--model", "mlp", "--data", str(data_dir), "--epochs", "2", "--patience", "0"]
    assert _run(*argv, "--out", str(tmp_path / "a.pt")) == 0
    assert capsys.readouterr().err == ""  # not a terminal: no bar
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert _run(*argv, "--out", str(tmp_path / "b.pt")) == 0
    assert "run 1: mlp" in terminal.getvalue() and "/2 " in terminal.getvalue()
    assert "epoch/s" not in capsys.readouterr().out


def test_bench_prints_and_writes_the_same_numbers(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["bench", "--out", str(out), "--videos", "8", "--epochs", "1", "--models", "babynet"]
    assert _run(*argv, "--no-sweep", "--no-images") == 0  # the image baselines: test_image_models
    printed = capsys.readouterr().out
    result = json.loads((out / "results.json").read_text())
    babynet = next(r for r in result["models"] if r["model"] == "babynet")
    assert f"{babynet['params']}" in printed and "Table 2.5" in printed
    assert {p for p in result["plots"]} <= {p.name for p in out.iterdir()}
    assert result["config"]["models"] == ["babynet"] and "sweep" not in result
    assert "table_2_3" not in result


def test_benchmark_module_is_a_shim_over_the_cli():
    import benchmarks.infant.bench as bench

    source = Path(bench.__file__).read_text()
    assert "argparse" not in source
    assert 'main(["infant", "bench", *sys.argv[1:]])' in source


def test_bench_defaults_are_the_documented_run():
    parser = argparse.ArgumentParser()
    infant.register(parser.add_subparsers())
    args = parser.parse_args(["infant", "bench"])
    assert (args.videos, args.held_out_videos, args.epochs) == (120, 30, 300)
    assert args.dropouts == [0.2, 0.4, 0.6] and not args.no_images and args.image_px == 112
    assert (args.image_videos, args.image_held_out_videos) == (24, 8) and not args.only_images


def test_bench_runs_table_2_3_alone(tmp_path, capsys):
    out = tmp_path / "t23"
    sizes = ["--image-videos", "6", "--image-held-out-videos", "1", "--image-px", "32"]
    epochs = ["--cnn-epochs", "1", "--lstm-epochs", "1", "--epochs", "1"]
    assert _run("bench", "--out", str(out), "--only-images", *sizes, *epochs) == 0
    printed = capsys.readouterr().out
    result = json.loads((out / "results.json").read_text())
    assert set(result) == {"config", "table_2_3", "wall_time_s", "plots"}
    assert result["config"]["only_images"] and result["plots"] == []
    part = result["table_2_3"]
    assert part["frames"] == {"videos": 6, "px": 32} and part["config"]["held_out_videos"] == 1
    labels = [r["label"] for r in part["models"]]
    assert labels == [
        "resnet",
        "resnet_lstm",
        "resnet+DA",
        "resnet_lstm+DA",
        "olstm",
        "mlp",
        "babynet",
        "ebabynet",
    ]
    assert "Table 2.3" in printed and "Table 2.5" not in printed
    # The dissertation's row beside ours: ResNet+DA's accuracies, precision and recall.
    assert "94.6/53.6/58.2" in printed and "0.68 / 0.45" in printed and "0.62 / 0.52" in printed
    for r in part["models"]:
        assert f"{r['params']}" in printed and {"train", "val"} <= set(r["splits"])
    assert sorted(p.name for p in out.iterdir()) == ["results.json"]


def test_bench_refuses_only_and_no_images_together(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        _run("bench", "--out", str(tmp_path / "b"), "--only-images", "--no-images")
    assert exit_.value.code == 2 and "not allowed with" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()


def test_bench_table_reads_a_model_that_matched_no_reach():
    from benchmarks.infant.bench import _held_out_text

    none = {"precision": 0.1, "recall": 1.0, "auc": 0.4, "hand_accuracy": None,
            "onset_error_frames_median": None, "offset_error_frames_median": None}
    text = _held_out_text([{"model": "ebabynet", "splits": {"final": none},
                            "held_out": {"all held-out": none}}])
    assert text.splitlines()[-1].split().count("-") == 6  # on / off twice, hand twice
