"""The second look: from close range the leaf is found again and its pose refined, or dropped."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from planning_helpers import Q_FINAL, box_tool, leaf_at
from sequencer_fakes import (
    T_OPENING_CAMERA,
    FakeArm,
    FakeCamera,
    FakeClock,
    FakeEndEffector,
    Scheduled,
    ToolCamera,
    detection_of,
    sure,
)

from control.approach import LeafTarget
from control.approach.build import build_planner
from control.sequencer import Operator, Outcome, Sequencer, SequencerConfig, State, motions
from control.sequencer.looking import look_pose
from perception.leaf.types import LeafDetection


@pytest.fixture(scope="module")
def planner():
    return build_planner(box_tool)


def viewing_start(planner, detection: LeafDetection) -> np.ndarray:
    """(6,) a start pose whose camera sees the leaf from 0.4 m (below its blade, beyond its tip)."""
    leaf = LeafTarget.from_detection(detection)
    view = np.cos(-0.6) * leaf.midrib + np.sin(-0.6) * leaf.R[:, 2]
    T_home = ToolCamera(planner, FakeArm(FakeClock(), planner.spec.q_home))()
    T_opening = look_pose(leaf, leaf.center + 0.4 * view, T_OPENING_CAMERA, 0.4, T_home[:3, :3])
    path = motions.path_to_pose(planner, planner.spec.q_home, T_opening)
    assert path is not None
    return path.positions[-1]


def run(planner, captures, approach="second_look"):
    clock = FakeClock()
    arm = FakeArm(clock, viewing_start(planner, captures[0][0]))
    camera = FakeCamera(clock, pose=ToolCamera(planner, arm))
    sequencer = Sequencer(camera, arm, FakeEndEffector(clock), clock, Scheduled(camera, captures),
                          planner, SequencerConfig(approach=approach), Operator())
    return sequencer.run(), camera, arm


def test_a_second_look_drops_a_vanished_target(planner):
    leaf = sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL)))
    result, camera, arm = run(planner, [[leaf], []])
    attempt, = result.attempts
    assert attempt.outcome is Outcome.LOST_ON_SECOND_LOOK and "not found again" in attempt.detail
    assert attempt.viable and camera.captures == 2  # planned, then looked at, then dropped
    assert list(attempt.phases) == ["look", "return"] and result.state is State.DONE
    np.testing.assert_allclose(arm.q, viewing_start(planner, leaf), atol=1e-9)
    assert State.LOOKING in [t.target for t in result.transitions]


def test_a_second_look_refines_a_leaf_that_moved(planner):
    queued = sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL)))
    moved = sure(queued, shift=(0.0, 0.008, -0.004))
    result, camera, _ = run(planner, [[queued], [moved]])
    attempt, = result.attempts
    assert attempt.outcome is Outcome.CUT_DONE and camera.captures == 2
    np.testing.assert_allclose(attempt.target.center, moved.position, atol=1e-9)
    assert list(attempt.phases)[:3] == ["look", "offset", "approach"]
    assert any("second look found the leaf 8.9 mm" in t.reason for t in result.transitions)


def test_a_servo_that_cannot_see_the_leaf_takes_the_planned_line(planner):
    """The fake camera's depth holds no leaf: out of sight at the offset pose, no twist sent."""
    leaf = sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL)))
    result, camera, arm = run(planner, [[leaf], [leaf]], approach="servo")
    attempt, = result.attempts
    assert attempt.outcome is Outcome.CUT_DONE and arm.speeds == []
    assert "out of sight" in attempt.servo["reason"] and attempt.servo["frames"] == 1
    assert camera.captures == 3  # the capture, the second look, the servo's one frame


def unsure(detection: LeafDetection) -> LeafDetection:
    """The detection with its stem/tip order below the queue's 0.5 (a far view's)."""
    return dataclasses.replace(detection, score=0.2)


def test_an_unresolved_leaf_resolved_at_the_second_look_is_attempted(planner):
    leaf = sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL)))
    result, camera, _ = run(planner, [[unsure(leaf)], [leaf]])
    attempt, = result.attempts
    assert attempt.candidate and attempt.unresolved.startswith("stem end unresolved")
    assert attempt.outcome is Outcome.CUT_DONE and attempt.viable and camera.captures == 2
    assert list(attempt.phases)[:3] == ["look", "offset", "approach"]
    states = [t.target for t in result.transitions]
    assert State.PLANNING not in states  # planned first from the close view, not the far one
    assert any("to be resolved at the second look" in t.reason for t in result.transitions)


def test_a_leaf_still_unresolved_at_the_second_look_is_dropped(planner):
    leaf = unsure(sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL))))
    result, camera, arm = run(planner, [[leaf], [leaf]])
    attempt, = result.attempts
    assert attempt.outcome is Outcome.UNRESOLVED_ON_SECOND_LOOK and camera.captures == 2
    assert attempt.detail == ("still unresolved on the second look: stem end unresolved "
                              "(stem/tip score 0.20 < 0.50)")
    assert attempt.candidate and not attempt.viable and attempt.plan is None
    assert list(attempt.phases) == ["look", "return"] and result.state is State.DONE
    np.testing.assert_allclose(arm.q, viewing_start(planner, leaf), atol=1e-9)


def test_the_paper_method_takes_no_second_look_at_an_unresolved_leaf(planner):
    leaf = unsure(sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL))))
    result, camera, _ = run(planner, [[leaf]], approach="paper")
    attempt, = result.attempts
    assert attempt.unresolved == "" and attempt.outcome is Outcome.CUT_DONE
    assert camera.captures == 1 and "look" not in attempt.phases


class _DropsAFrame(FakeCamera):
    """A camera whose `drop`-th capture times out (a dropped frame), once."""

    def __init__(self, *args, drop: int, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.drop = drop

    def capture(self, with_rgb: bool = True):
        if self.captures + 1 == self.drop:
            self.drop = 0
            self.captures += 1
            raise TimeoutError("no depth frame within 0.10 s (injected fault)")
        return super().capture(with_rgb)


def test_a_frame_dropped_at_the_second_look_is_taken_again(planner):
    queued = sure(detection_of(leaf_at(planner.model, planner.spec, Q_FINAL)))
    clock = FakeClock()
    arm = FakeArm(clock, viewing_start(planner, queued))
    camera = _DropsAFrame(clock, pose=ToolCamera(planner, arm), drop=2)
    # the dropped frame counts as capture 2; the retried close look is capture 3
    sequencer = Sequencer(camera, arm, FakeEndEffector(clock), clock,
                          Scheduled(camera, [[queued], [], [queued]]), planner,
                          SequencerConfig(approach="second_look"), Operator())
    result = sequencer.run()
    attempt, = result.attempts
    assert result.state is State.DONE and attempt.outcome is Outcome.CUT_DONE
    assert camera.captures == 3
