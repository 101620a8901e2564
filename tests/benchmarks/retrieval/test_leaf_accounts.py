"""One account of every leaf, over a whole seeded trial: the table's counts are the world's.

A small twin (424 x 240 camera, the six nearest candidates queued, seed 2) whose trial cuts
targets and one neighbour besides: every leaf the twin's registry reports severed is in
exactly one count (a target's cut or collateral), no outcome contradicts the leaf's fate, and
the leaves the suction sees in the chamber are severed ones.
"""

from __future__ import annotations

import logging
import sys
from collections import Counter

import pytest
from small_twin import small_config, small_preset

from benchmarks.retrieval.accounting import summarize
from benchmarks.retrieval.fates import fate
from benchmarks.retrieval.logs import kept_log
from benchmarks.retrieval.trial import run_trial
from control.sequencer import Observer


class _World(Observer):
    """Keeps the trial's twin (the viewer's hook) to read the leaves' fates after the run."""

    scene = None

    def start_trial(self, index, scene, planner) -> None:
        self.scene = scene


@pytest.fixture(scope="module")
def trial(tmp_path_factory):
    # approach "paper": every workspace candidate attempted, so the trial reaches its leaves
    path = small_preset(tmp_path_factory.mktemp("preset"), "accounts", seed=2, max_queue=6,
                        approach="paper")
    config = small_config(path)
    world = _World()
    record = run_trial(config, 0, observers=[world])
    scene = world.scene
    severed = {t.index for t in scene.leaves.ground_truth(scene.data) if not t.attached}
    return record, severed, {int(i) for i in scene.physics.plant.retained_leaves()}


def test_every_severed_leaf_is_in_exactly_one_count(trial):
    record, severed, _ = trial
    rows = [a for a in record["attempts"] if a["viable"]]
    targets = [a["truth"]["leaf"] for a in rows if a["cut"]]
    collateral = [leaf for a in rows for leaf in a["collateral"]]
    assert targets and collateral  # the seeded trial cuts both kinds
    both = targets + collateral
    assert len(both) == len(set(both)) and set(both) == severed
    stages = summarize([record])["stages"]
    assert (stages["cut"], stages["collateral"]) == (len(targets), len(collateral))
    assert stages["cut"] + stages["collateral"] == record["severed"] == len(severed)


def test_no_outcome_contradicts_the_leafs_fate(trial):
    record, severed, _ = trial
    collateral = {leaf for a in record["attempts"] if a["viable"] for leaf in a["collateral"]}
    for a in record["attempts"]:
        if not a["viable"]:
            continue
        leaf = a["truth"]["leaf"]
        assert a["cut"] == (leaf in severed and leaf not in collateral), a
        assert (a["stem_length_mm"] is not None) == a["cut"]
        if a["retained"] or a["cut"]:
            assert a["captured"] and a["physics_outcome"] != "not_captured"
        if a["retained"]:
            assert a["cut"]


def test_the_table_counts_the_fates(trial):
    record, _, _ = trial
    stages = summarize([record])["stages"]
    tally = Counter(fate(a) for a in record["attempts"])
    assert stages["cut"] == tally["clean"] + tally["near_miss"] + tally["mid_blade"]
    assert stages["captured"] == stages["cut"] + tally["missed"]
    assert stages["viable"] == stages["captured"] + tally["not_captured"]
    assert (stages["clean"], stages["near_miss"]) == (tally["clean"], tally["near_miss"])


def test_the_suction_sees_only_severed_leaves_in_the_chamber(trial):
    _, severed, retained = trial
    assert retained <= severed


def test_the_runs_log_lines_are_kept_off_the_terminal(capfd):
    root = logging.getLogger()
    terminal = logging.StreamHandler(sys.stderr)
    root.addHandler(terminal)
    try:
        with kept_log() as lines:
            logging.getLogger("absl").warning("Nan, Inf or huge value in QACC at DOF 30.")
            logging.getLogger("control.sequencer").error("arm stop failed")
            logging.getLogger("control.sequencer").info("a transition")
    finally:
        root.removeHandler(terminal)
    assert lines == ["WARNING absl: Nan, Inf or huge value in QACC at DOF 30.",
                     "ERROR control.sequencer: arm stop failed"]
    assert capfd.readouterr().err == ""
    assert terminal not in root.handlers
