"""A trial whose run ended keeps its record when closing the rig meets one of the twin's limits.

Closing the rig stops the cutter over its serial link, which steps the world; a stroke that
finishes there with every severed-leaf slot in use raises from the twin. The run's record
must stand, with what the close met, and no exception may end the whole benchmark.
"""

from __future__ import annotations

import pytest
from small_twin import small_config, small_preset

from benchmarks.retrieval.trial import run_trial
from control.interfaces import Rig

FULL = "severed-leaf pool exhausted: all 8 slots hold leaves"


def test_a_twin_limit_met_while_closing_the_rig_keeps_the_trials_record(tmp_path, monkeypatch):
    original = Rig.__exit__

    def closing_meets_a_full_pool(self, *exc):
        original(self, *exc)
        raise RuntimeError(FULL)

    monkeypatch.setattr(Rig, "__exit__", closing_meets_a_full_pool)
    record = run_trial(small_config(small_preset(tmp_path)), 0)
    assert record["state"] in ("done", "fault") and record["attempts"]
    assert record["closing"] == f"RuntimeError: {FULL}"


def test_an_error_before_the_run_has_a_result_still_raises(tmp_path, monkeypatch):
    def broken(self):
        raise RuntimeError("the twin broke while entering the rig")

    monkeypatch.setattr(Rig, "__enter__", broken)
    with pytest.raises(RuntimeError, match="while entering"):
        run_trial(small_config(small_preset(tmp_path)), 0)
