"""The dissertation's Tables 2.5-2.7 (and Figs 2.3-2.4) on generated infant-reaching data.

`run(InfantBenchConfig(...))` trains every model on the training subjects of the generator's
"varied" source (one CPU thread; dropout chosen on validation subjects), scores them on the
validation, test and held-out final subjects and, with the held-out-source protocol, on generator
families they never saw and on files carried through the CVAT and COCO importers, sweeps
E-BabyNet's batch and hidden size, and returns every number as a JSON-safe dict; `report`
formats it and `write_plots` draws it. The CLI is `leaftwin infant bench` (or
`python -m benchmarks.infant.bench`).
"""

from __future__ import annotations

import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from benchmarks.infant.images import ImageBenchConfig, run_images
from benchmarks.infant.sources import IMPORTED_FROM, held_out_sources, pooled, through_importers
from control.streams import Streams
from perception.files import atomic_path, json_plain
from perception.infant import dataset_summary, generate_dataset, subject_table
from perception.infant.data.features import FeatureConfig
from perception.infant.evaluation.keyframes import KeyframeConfig
from perception.infant.evaluation.report import (
    format_table,
    parameter_table,
    table_2_3,
    table_2_5,
    table_2_6,
    table_2_7,
)
from perception.infant.evaluation.rules import RULES, evaluate_rules, score_rules
from perception.infant.models.config import BOX_MODELS, ModelConfig
from perception.infant.models.pipeline import evaluate_split, fit_and_report, sweep
from perception.infant.models.select import select_and_report
from perception.infant.models.train import EpochCallback, TrainConfig
from perception.infant.synth.families import FAMILIES, HELD_OUT_SOURCES, TRAIN_SOURCE, family_config

PAPER_INPUTS = ("distance", "iou", "observed")
SELECTED = ("ebabynet", "mstcn")
"""Models whose dropout is chosen on the validation subjects (the others have none)."""


@dataclass(frozen=True)
class InfantBenchConfig:
    """What the benchmark runs.

    Attributes:
        videos: Generated videos of the training source ("varied").
        held_out_videos: Videos of each held-out source.
        seed: The run's seed: the training data, the held-out data and training draw from
            its named streams ("train_data", "held_out", "training"; `control.streams`).
        epochs: Most training epochs per model.
        models: Models to train, from `BOX_MODELS`.
        dropouts: Dropout candidates for E-BabyNet and MS-TCN, chosen on validation subjects.
        sweep: Whether to run the Table 2.6 sweep of E-BabyNet.
        sweep_epochs: Most epochs per sweep setting.
        images: Table 2.3's image baselines (None: left out).
        threads: Torch CPU threads (1: one-core figures).
        only_images: Run Table 2.3 alone (the box-model tables, held-out sources and sweep
            left out); needs `images`.
    """

    videos: int = 120
    held_out_videos: int = 30
    seed: int = 0
    epochs: int = 300
    models: tuple[str, ...] = field(default=BOX_MODELS)
    dropouts: tuple[float, ...] = (0.2, 0.4, 0.6)
    sweep: bool = True
    sweep_epochs: int = 150
    images: ImageBenchConfig | None = field(default_factory=ImageBenchConfig)
    threads: int = 1
    only_images: bool = False

    def __post_init__(self) -> None:
        if self.only_images and self.images is None:
            raise ValueError("only_images needs the image part (images is None)")
        unknown = [m for m in self.models if m not in BOX_MODELS]
        if unknown or not self.models:
            raise ValueError(f"models {unknown or '[]'}: choose from {list(BOX_MODELS)}")
        sizes = (self.videos, self.held_out_videos, self.epochs, self.sweep_epochs, self.threads)
        if min(sizes) < 1:
            raise ValueError("videos, held_out_videos, epochs, sweep_epochs, threads must be >= 1")
        if not self.dropouts or not all(0 <= d < 1 for d in self.dropouts):
            raise ValueError(f"dropouts must be in [0, 1), got {self.dropouts}")


def _fit(dataset, config: InfantBenchConfig, base: TrainConfig, name: str, on_epoch):
    model_config = replace(base, model=ModelConfig(name, hidden=base.model.hidden))
    if name in SELECTED and len(config.dropouts) > 1:
        grid = {"dropout": config.dropouts}
        return select_and_report(dataset, model_config, grid, on_epoch=on_epoch)
    return fit_and_report(dataset, model_config, on_epoch=on_epoch)


def _train_all(dataset, config: InfantBenchConfig, base: TrainConfig, on_epoch):
    reports, recognisers = [], {}
    for name in config.models:
        recognisers[name], report = _fit(dataset, config, base, name, on_epoch)
        reports.append(report)
    ablation_config = replace(base, model=ModelConfig("ebabynet", hidden=base.model.hidden))
    features = FeatureConfig(channels=PAPER_INPUTS)
    key = "ebabynet (dissertation's inputs)"
    recognisers[key], ablation = fit_and_report(
        dataset, ablation_config, features, on_epoch=on_epoch
    )
    ablation["model"] = key
    reports.append(ablation)
    return reports, recognisers


def _held_out(reports: list[dict], recognisers: dict, held: dict, rules_config) -> dict:
    """Every model on every held-out source and their pool; the rules with their fitted IoU."""
    for report in reports:
        name = report["model"]
        score = (
            (lambda d: score_rules(d, rules_config))
            if name == RULES
            else (lambda d, r=recognisers[name]: evaluate_split(r, d, "all"))
        )
        report["held_out"] = {source: score(data) for source, data in held.items()}
    return {s: dataset_summary(d) for s, d in held.items()}


def _held_out_data(config: InfantBenchConfig) -> tuple[dict, dict]:
    sources = held_out_sources(config.held_out_videos, Streams(config.seed).child("held_out"))
    imported, unchanged = through_importers(sources[IMPORTED_FROM])
    held = {**sources, **{f"{IMPORTED_FROM} via {k}": d for k, d in imported.items()}}
    held["all held-out"] = pooled(sources)
    return held, {"source": IMPORTED_FROM, "unchanged": unchanged}


def _run_images_only(config: InfantBenchConfig, on_epoch: EpochCallback | None) -> dict:
    """Table 2.3 alone: the "table_2_3" part exactly as `run` makes it, and the wall time."""
    assert config.images is not None  # checked by InfantBenchConfig
    start = time.perf_counter()
    result: dict = {"config": asdict(config)}
    result["table_2_3"] = run_images(replace(config.images, seed=config.seed), on_epoch)
    result["wall_time_s"] = time.perf_counter() - start
    return json_plain(result)


def run(config: InfantBenchConfig, on_epoch: EpochCallback | None = None) -> dict:
    """Every table's numbers, JSON-safe; `on_epoch` follows the training runs."""
    torch.set_num_threads(config.threads)
    if config.only_images:
        return _run_images_only(config, on_epoch)
    start = time.perf_counter()
    streams = Streams(config.seed)
    dataset = generate_dataset(
        family_config(TRAIN_SOURCE, config.videos, streams.seed("train_data"))
    )
    base = TrainConfig(epochs=config.epochs, seed=streams.seed("training"))
    reports, recognisers = _train_all(dataset, config, base, on_epoch)
    rules = evaluate_rules(dataset)
    reports.append(rules)
    held, importers = _held_out_data(config)
    result: dict = {
        "config": asdict(config),
        "train": asdict(base),
        "train_source": {"name": TRAIN_SOURCE, "settings": FAMILIES[TRAIN_SOURCE]},
        "dataset": dataset_summary(dataset),
        "subjects": subject_table(dataset),
        "models": reports,
        "held_out_settings": {k: FAMILIES[k] for k in HELD_OUT_SOURCES},
        "importers": importers,
    }
    keyframes = KeyframeConfig(**rules["keyframes"])
    result["held_out_sources"] = _held_out(reports, recognisers, held, keyframes)
    if config.sweep:
        result["sweep"] = sweep(
            dataset,
            replace(base, epochs=config.sweep_epochs),
            (16, 32, 64, None),
            (15, 20, 30, 100),
            on_epoch=on_epoch,
        )
    if config.images is not None:
        result["table_2_3"] = run_images(replace(config.images, seed=config.seed), on_epoch)
    result["wall_time_s"] = time.perf_counter() - start
    return json_plain(result)


def _subjects_text(result: dict) -> str:
    keys = ["subject", "age_months", "sex", "neurodivergent", "left", "right", "both", "total"]
    rows = [[row[k] for k in keys] for row in result["subjects"]]
    d = result["dataset"]
    counts = ", ".join(f"{k} {v}" for k, v in d["reach_counts"].items())
    return (
        f"Generated subjects (like Tables 2.1-2.2): {d['videos']} videos, {d['subjects']} "
        f"subjects, {d['reaches']} reaches ({counts}), {d['frames']} frames\n"
        + format_table(keys, rows)
    )


GOALS = {"precision": 0.80, "recall": 0.85, "auc": 0.92, "hand_accuracy": 0.90}
"""Issue goals for E-BabyNet on held-out-source data (keyframe errors at most 2 frames)."""


def _held_out_text(reports: list[dict]) -> str:
    headers = ["model", "final P", "R", "AUC", "on/off", "hand"]
    headers += ["held-out P", "R", "AUC", "on/off", "hand"]
    rows = []
    for r in reports:
        row: list = [r["model"]]
        for m in (r["splits"].get("final", {}), r["held_out"]["all held-out"]):
            on, off = m.get("onset_error_frames_median"), m.get("offset_error_frames_median")
            row += [m.get("precision"), m.get("recall"), m.get("auc"),
                    f"{_frames(on)} / {_frames(off)}"]
            row.append(m.get("hand_accuracy"))
        rows.append(row)
    return format_table(headers, rows)


def _frames(error: float | None) -> str:
    """A keyframe error [frames], "-" where no reach was matched to measure it."""
    return "-" if error is None else f"{error:g}"


def _prc(m: dict) -> str:
    return "/".join(
        "nan" if m[k] is None else f"{m[k]:.2f}" for k in ("precision", "recall", "auc")
    )


def _by_source_text(reports: list[dict]) -> str:
    sources = list(reports[0]["held_out"])
    rows = [[r["model"], *(_prc(r["held_out"][s]) for s in sources)] for r in reports]
    return format_table(["model (P/R/AUC)", *sources], rows)


def _table_2_3_text(part: dict) -> list[str]:
    d, frames = part["dataset"], part["frames"]
    source = part["held_out_source"]
    rows = [
        [r["label"], r["params"], r["train_time_s"], _prc(r["held_out"][source])]
        for r in part["models"]
    ]
    return [
        f"Table 2.3 (test subjects; {d['videos']} rendered videos, {d['reaches']} reaches, "
        f"frames {frames['px']} px; P/R of the per-frame no-reach / reach decision):",
        table_2_3(part["models"]),
        f"The same models: parameters, training time [s] and P/R/AUC on {source} (held out):",
        format_table(["model", "params", "train s", f"{source} P/R/AUC"], rows),
    ]


def goals_met(held_out: dict) -> dict[str, bool]:
    """Which of the issue's held-out-source goals a model's pooled held-out metrics reach."""
    met = {k: (held_out[k] or 0.0) >= v for k, v in GOALS.items()}
    for k in ("onset_error_frames_median", "offset_error_frames_median"):
        met[k] = held_out[k] is not None and held_out[k] <= 2
    return met


def report(result: dict) -> str:
    """The benchmark's tables as text, every number as in `result` (Table 2.3 alone if so run)."""
    if result["config"].get("only_images"):
        return "\n\n".join(_table_2_3_text(result["table_2_3"]))
    reports = result["models"]
    parts = [_subjects_text(result)]
    parts.append(parameter_table({r["model"]: r["params"] for r in reports if r["params"]}))
    for split in ("test", "final"):
        rows = [r for r in reports if split in r["splits"]]
        parts.append(f"Table 2.5 ({split} subjects; P/R/AUC of the per-frame reach decision):")
        parts.append(table_2_5(rows, split))
    ebabynet = next((r for r in reports if r["model"] == "ebabynet"), None)
    if ebabynet is not None and "final" in ebabynet["splits"]:
        parts.append("Table 2.7 (E-BabyNet, held-out final subjects):")
        parts.append(table_2_7(ebabynet["splits"]["final"]))
    parts.append(
        "In-distribution (final subjects of the training source) and held-out sources "
        "(pooled; never seen in training, no videos.csv):"
    )
    parts.append(_held_out_text(reports))
    parts.append("Each held-out source, and one carried through the CVAT and COCO importers:")
    parts.append(_by_source_text(reports))
    if ebabynet is not None:
        met = goals_met(ebabynet["held_out"]["all held-out"])
        parts.append(
            "E-BabyNet held-out goals met: " + ", ".join(f"{k} {v}" for k, v in met.items())
        )
    if "sweep" in result:
        parts.append("Table 2.6 (E-BabyNet batch and hidden size, test subjects):")
        parts.append(table_2_6(result["sweep"]))
    if "table_2_3" in result:
        parts += _table_2_3_text(result["table_2_3"])
    return "\n\n".join(parts)


def _save(plt, fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)


def _duration_plot(plt, path: Path, summary: dict, groups, theirs, ref: str) -> None:
    from perception.infant.synth.generator import DURATION_BINS_FRAMES

    labels = [f"{a}-{b}" for a, b in DURATION_BINS_FRAMES]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    x = np.arange(len(labels))
    for i, g in enumerate(groups):
        share = [100 * summary["duration_share"][g][k] for k in labels]
        n = summary["reach_counts"][g]
        ax.bar(x + (i - 0.5) * 0.38, share, 0.38, label=f"generated, {g} (n={n})")
    ax.plot(x, 100 * np.array(theirs), "k_", ms=20, mew=2, label=ref)
    ax.set(xticks=x, xticklabels=labels, xlabel="reach duration [frames]", ylabel="reaches [%]")
    ax.legend(fontsize=7)
    _save(plt, fig, path)


def _roc_plot(plt, path: Path, reports: list[dict]) -> None:
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    for r in reports:
        final = r["splits"]["final"]
        label = f"{r['model']} ({final['auc']:.2f})"
        ax.plot(final["roc"]["fpr"], final["roc"]["tpr"], label=label)
    ax.plot([0, 1], [0, 1], "k:", lw=0.8)
    ax.set(xlabel="false-positive rate", ylabel="true-positive rate")
    ax.set_title("reach vs no reach, final subjects (AUC)")
    ax.legend(fontsize=7)
    _save(plt, fig, path)


def write_plots(result: dict, out: Path) -> list[Path]:
    """Figs 2.3-2.4 (duration shares beside the dissertation's) and the ROC curves; their paths.

    A Table 2.3-only result has none of them.
    """
    if result["config"].get("only_images"):
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from perception.infant.synth.generator import DIVERGENT_BIN_P, TYPICAL_BIN_P

    out.mkdir(parents=True, exist_ok=True)
    paths = [out / n for n in ("fig2_3_durations_by_hand.png", "fig2_4_durations_by_diagnosis.png")]
    summary = result["dataset"]
    _duration_plot(
        plt, paths[0], summary, ("left", "right"), TYPICAL_BIN_P, "dissertation Fig 2.3, left hand"
    )
    _duration_plot(
        plt,
        paths[1],
        summary,
        ("neurotypical", "neurodivergent"),
        DIVERGENT_BIN_P,
        "dissertation Fig 2.4, neurodivergent",
    )
    with_roc = [r for r in result["models"] if "roc" in r["splits"].get("final", {})]
    if with_roc:
        paths.append(out / "roc_final.png")
        _roc_plot(plt, paths[-1], with_roc)
    return paths


if __name__ == "__main__":
    from leaftwin.cli import main

    raise SystemExit(main(["infant", "bench", *sys.argv[1:]]))
