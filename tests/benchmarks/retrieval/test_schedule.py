"""Every core busy: trials handed out one at a time, longest first, with the time left shown.

The order comes from each trial's estimate (`benchmarks.retrieval.estimate`: the leaves of its
tree in reach and view at its drawn pose); the records are the same in any order. The
progress says the trials done and the time left, on stderr without a terminal.
"""

from __future__ import annotations

import dataclasses
import io

import longrun_fakes
import pytest

from benchmarks.longrun.pool import run_pool
from benchmarks.retrieval import RetrievalConfig
from benchmarks.retrieval import parallel as parallel_module
from benchmarks.retrieval.estimate import (
    estimates,
    leaves_in_reach,
    longest_first,
    makespan,
    trial_cpu_s,
)
from benchmarks.retrieval.journal import TrialJournal
from benchmarks.retrieval.parallel import run_trials
from benchmarks.retrieval.progress import Forecast, Progress
from leaftwin.config import load_preset

COSTS = {0: 1.0, 1: 5.0, 2: 3.0, 3: 4.0}  # [s]: trial 1 the longest, 0 the shortest


def _config(workers: int, **bench) -> RetrievalConfig:
    base = RetrievalConfig()
    return RetrievalConfig(bench=dataclasses.replace(base.bench, trials=len(COSTS),
                                                     workers=workers, **bench))


def test_longest_first_and_the_time_they_take():
    assert longest_first(COSTS) == [1, 3, 2, 0]
    assert longest_first({0: 2.0, 1: 2.0}) == [0, 1]  # ties by number
    assert makespan(list(COSTS.values()), 1) == 13.0
    assert makespan(list(COSTS.values()), 2) == 7.0  # 5 + 1 beside 4 + 3
    assert makespan([], 2) == 0.0


def test_workers_are_handed_the_longest_trial_first(monkeypatch, tmp_path):
    monkeypatch.setattr(parallel_module, "run_trial", longrun_fakes.fake_trial)
    monkeypatch.setattr(parallel_module, "estimates", lambda config, todo: dict(COSTS))
    handed, pool = [], parallel_module.run_pool

    def run_pool(task, payload, indices, *args):
        handed.extend(indices)
        return pool(task, payload, indices, *args)

    monkeypatch.setattr(parallel_module, "run_pool", run_pool)
    pooled = run_trials(_config(workers=2), journal=TrialJournal(_config(2), tmp_path / "a"))
    assert handed == [1, 3, 2, 0]
    serial = run_trials(_config(workers=1))
    assert [r["trial"] for r in pooled] == [0, 1, 2, 3]
    assert [{k: v for k, v in r.items() if k != "picture"} for r in pooled] == \
        [{k: v for k, v in r.items() if k != "picture"} for r in serial]


def test_a_pool_hands_out_one_unit_at_a_time_in_its_order():
    done = []

    class Sink:
        def progress(self, message):
            pass

        def done(self, index, result):
            done.append((index, result))

        def lost(self, lost):
            raise AssertionError(lost)

    run_pool(longrun_fakes.square, None, [3, 1, 2, 0], 1, Sink(), set())
    assert done == [(3, 9), (1, 1), (2, 4), (0, 0)]  # one worker: each unit after the last


def test_the_estimate_follows_each_trials_pose_and_queue():
    preset = load_preset("indoor_pneumatic")
    config = RetrievalConfig(**preset.components(),
                             bench=dataclasses.replace(preset.bench, trials=6, seed=1))
    counts = leaves_in_reach(config, tuple(range(6)))
    leaves_in_reach.cache_clear()
    assert leaves_in_reach(config, tuple(range(6))) == counts  # from the draws alone
    assert len(set(counts.values())) > 1 and all(n > 0 for n in counts.values())
    costs = estimates(config, list(range(6)))
    assert longest_first(costs)[0] == max(counts, key=lambda i: (counts[i], -i))
    capped = dataclasses.replace(config, bench=dataclasses.replace(
        config.bench, sequencer=dataclasses.replace(config.bench.sequencer, max_queue=1)))
    most = max(counts.values())
    assert trial_cpu_s(capped, most) < trial_cpu_s(config, most)
    redrawn = dataclasses.replace(config, bench=dataclasses.replace(config.bench,
                                                                     tree="redraw"))
    assert leaves_in_reach(redrawn, tuple(range(6))) != counts  # a new tree for each trial


def test_the_time_left_scales_with_the_finished_trials():
    forecast = Forecast(dict(COSTS), at_once=1)
    assert forecast.left_s() == 13.0
    forecast.finished(1, wall_s=10.0)  # twice its estimate: the others will be too
    assert forecast.left_s() == pytest.approx(16.0)
    forecast.finished(3, wall_s=4.0)  # 14 s for 9 estimated
    assert forecast.left_s() == pytest.approx(4.0 * 14.0 / 9.0)
    for index in (0, 2):
        forecast.finished(index, wall_s=1.0)
    assert forecast.left() == "done"


class _Pipe(io.StringIO):
    def isatty(self):
        return False


def test_without_a_terminal_each_finished_trial_says_the_time_left():
    pipe = _Pipe()
    with Progress(6, Forecast({3: 600.0, 4: 600.0, 5: 120.0}, at_once=1), pipe) as progress:
        progress.show({"trial": 3, "stage": "approach", "leaves": "1/4"})
        progress.done({"trial": 3, "state": "done", "sim_time_s": 40.0, "wall_time_s": 300.0,
                       "attempts": [{"viable": True, "captured": True}]})
    assert pipe.getvalue() == ("trial 3 done: 1 detection, 1 viable, 1 captured, 40.0 s "
                               "simulated (4 of 6 trials, about 6 min left)\n")


def test_the_progress_bar_shows_the_trials_done_and_the_time_left():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    screen = Terminal()
    with Progress(2, Forecast({0: 120.0, 1: 120.0}, at_once=2), screen) as progress:
        progress.show({"trial": 1, "stage": "approach", "leaves": "1/3"})
        progress.done({"trial": 0, "state": "done", "wall_time_s": 120.0, "attempts": []})
    frames = screen.getvalue().split("\r")
    assert any(f.startswith("trials: 0/2 |") and f.endswith("elapsed, about 2 min left; "
                                                          "trial 1: approach, leaves 1/3")
               for f in frames), frames
    assert frames[-1].startswith("trials: 1/2 |") and "trial 1: approach" in frames[-1]


def test_a_resumed_run_counts_the_trials_already_done():
    pipe = _Pipe()
    with Progress(4, Forecast({2: 30.0, 3: 30.0}, at_once=1), pipe) as progress:
        progress.done({"trial": 2, "state": "done", "wall_time_s": 30.0, "attempts": []})
    assert "(3 of 4 trials, under 1 min left)" in pipe.getvalue()
