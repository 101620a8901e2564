"""Hooks through which viewers, progress bars and the benchmark's scorer follow a run.

The sequencer calls every registered observer at each event; the default methods do nothing,
so an observer overrides only what it needs. Observers may read the drivers' world (the
benchmark owns the twin); the sequencer itself never does.
"""

from __future__ import annotations

from control.interfaces import EndEffectorStatus, FollowResult, JointTrajectory
from control.sequencer.records import CaptureRecord, LeafAttempt
from control.sequencer.states import Transition


class Observer:
    """A listener to a sequencer run; every method is optional."""

    def on_transition(self, transition: Transition) -> None:
        """A state change, with its reason."""

    def on_capture(self, capture: CaptureRecord, queue: list[LeafAttempt]) -> None:
        """A capture was processed; `queue` holds every detection's attempt, in queue order."""

    def on_plan(self, attempt: LeafAttempt) -> None:
        """The leaf was planned (`attempt.plan` holds the answer)."""

    def on_motion(self, attempt: LeafAttempt | None, phase: str, trajectory: JointTrajectory,
                  result: FollowResult) -> None:
        """A motion ended: 'start', 'offset', 'approach', 'retreat', 'return' or 'escape'."""

    def on_cut(self, attempt: LeafAttempt, status: EndEffectorStatus) -> None:
        """The cut command ended (completed, refused or faulted: see `attempt.outcome`)."""

    def on_attempt(self, attempt: LeafAttempt) -> None:
        """The leaf is finished; `attempt.outcome` is final."""
