"""Targets that hold: resolved leaves of a plausible size, the petiole, a capture per attempt."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from planning_helpers import Q_FINAL, box_tool, leaf_at
from sequencer_fakes import (
    FakeArm,
    FakeCamera,
    FakeClock,
    FakeEndEffector,
    Scheduled,
    detection_of,
    far_detection,
    sure,
)

from control.approach import LeafTarget
from control.approach.build import build_planner
from control.approach.target import approach_frames
from control.sequencer import Operator, Outcome, Sequencer, SequencerConfig, State
from control.sequencer.config import TargetConfig
from control.sequencer.queueing import (
    build_queue,
    candidate_check,
    either_order_check,
    reversed_order,
)
from control.sequencer.tracking import find_again, scene_shift
from perception.leaf.types import LeafDetection


@pytest.fixture(scope="module")
def wood_planner():
    """The box tool's planner as `build_planner` makes it (it can take a capture's wood)."""
    return build_planner(box_tool)


def two_leaves(planning) -> tuple[LeafDetection, LeafDetection]:
    model, spec = planning
    q_b = Q_FINAL + np.array([0.12, 0.0, 0.0, 0.0, 0.0, 0.0])
    near = sure(detection_of(leaf_at(model, spec, Q_FINAL)))
    far = sure(detection_of(leaf_at(model, spec, q_b)))
    if np.linalg.norm(far.position) < np.linalg.norm(near.position):
        near, far = far, near
    return near, far


def run(planner, planning, captures, approach: str):
    result, camera, _ = run_tool(planner, planning, captures, approach)
    return result, camera


def run_tool(planner, planning, captures, approach: str = "second_look"):
    """As `run`, also returning the end-effector."""
    clock = FakeClock()
    camera = FakeCamera(clock)
    arm = FakeArm(clock, planning[1].q_home)
    ee = FakeEndEffector(clock)
    sequencer = Sequencer(camera, arm, ee, clock, Scheduled(camera, captures), planner,
                          SequencerConfig(approach=approach), Operator())
    return sequencer.run(), camera, ee


def test_a_stale_target_is_captured_again_before_it_is_planned(wood_planner, planning):
    first, second = two_leaves(planning)
    moved = sure(second, shift=(0.0, 0.0, 0.012))  # the first attempt brushed it 12 mm up
    result, camera = run(wood_planner, planning, [[first, second], [moved]], "second_look")
    assert result.state is State.DONE and camera.captures == 2
    assert [c.refresh for c in result.captures] == [False, True]
    done = {a.order: a for a in result.attempts}
    assert [done[k].outcome for k in (0, 1)] == [Outcome.CUT_DONE, Outcome.CUT_DONE]
    renewed = done[1]
    assert renewed.target_capture == 1 and not renewed.stale
    np.testing.assert_allclose(renewed.target.center, moved.position)
    T_final, _ = approach_frames(renewed.target, wood_planner.spec.cutter_depth,
                                 wood_planner.config.cut_margin, 1)
    T_planned = renewed.plan.T_base_opening_final
    assert np.linalg.norm(T_planned[:3, 3] - T_final[:3, 3]) < 1e-9  # planned on the new one
    # the paper's method plans the second leaf from the one capture: stale
    result, camera = run(wood_planner, planning, [[first, second], [moved]], "paper")
    assert camera.captures == 1 and [a.stale for a in result.attempts] == [False, True]


def test_a_queued_leaf_gone_from_the_new_capture_is_dropped(wood_planner, planning):
    first, second = two_leaves(planning)
    result, camera = run(wood_planner, planning, [[first, second], []], "second_look")
    done = {a.order: a for a in result.attempts}
    assert camera.captures == 2 and done[1].outcome is Outcome.LOST_ON_RECAPTURE
    assert "not found again" in done[1].detail and done[1].plan is None


def test_unresolved_fragments_and_partial_views_are_not_queued(wood_planner, planning):
    leaf = sure(detection_of(leaf_at(*planning, Q_FINAL)))
    guess = dataclasses.replace(leaf, score=0.2)
    fragment = dataclasses.replace(leaf, dimensions=(0.03, 0.02, 0.002))

    seen_in_part = dataclasses.replace(leaf, partial=True, petiole_points=0)  # no petiole seen
    held = build_queue([guess, fragment, seen_in_part, leaf], np.eye(4), wood_planner, 0,
                       targets=TargetConfig())
    assert [a.candidate for a in held] == [False, False, False, True]  # same distance: in order
    details = [a.detail for a in held[:3]]
    assert "stem end unresolved (stem/tip score 0.20 < 0.50)" in details[0]
    assert "implausible size 30 x 20 mm" in details[1]
    assert "partial view" in details[2]
    assert all(d.startswith("unusable detection: ") for d in details)
    paper = build_queue([guess, fragment, leaf], np.eye(4), wood_planner, 0)
    assert sum(a.candidate for a in paper) >= 2  # the paper's check is the workspace alone


def test_a_method_with_a_second_look_queues_a_leaf_unresolved_alone(wood_planner, planning):
    leaf = sure(detection_of(leaf_at(*planning, Q_FINAL)))
    guess, doubtful = dataclasses.replace(leaf, score=0.2), dataclasses.replace(leaf,
                                                                                 confidence=0.55)
    small_guess = dataclasses.replace(guess, dimensions=(0.03, 0.02, 0.002))
    far_guess = dataclasses.replace(far_detection(), score=0.2)
    held = build_queue([guess, doubtful, small_guess, far_guess], np.eye(4), wood_planner, 0,
                       targets=TargetConfig(), look=True)
    assert [a.candidate for a in held] == [True, True, False, False]
    assert held[0].unresolved == "stem end unresolved (stem/tip score 0.20 < 0.50)"
    assert held[1].unresolved == "stem end unresolved (confidence 0.55 < 0.70)"
    assert held[0].detail == "" and held[0].outcome is Outcome.PENDING
    assert all(a.detail.startswith("unusable detection: stem end unresolved") for a in held[2:])
    assert held[2].unresolved == held[3].unresolved == ""  # a fragment; outside the workspace
    flipped = reversed_order(held[0].target)
    np.testing.assert_allclose(flipped.blade_base, held[0].target.tip)
    np.testing.assert_allclose(flipped.R[:, 2], held[0].target.R[:, 2])
    np.testing.assert_allclose(flipped.midrib, -held[0].target.midrib)
    assert candidate_check(wood_planner, flipped)  # this order's offset pose is out of reach,
    assert either_order_check(wood_planner, flipped) == ""  # the other order's is in it
    far = held[3].target
    assert either_order_check(wood_planner, far) == candidate_check(wood_planner, far) != ""


def test_detections_less_confident_than_the_threshold_are_not_queued(wood_planner, planning):
    leaf = sure(detection_of(leaf_at(*planning, Q_FINAL)))
    doubtful, confident = (dataclasses.replace(leaf, confidence=c) for c in (0.55, 0.85))
    unjudged = dataclasses.replace(leaf, confidence=0.0)  # a preset that scores no confidence
    held = build_queue([doubtful, confident, unjudged], np.eye(4), wood_planner, 0,
                       targets=TargetConfig())
    assert [a.candidate for a in held] == [False, True, True]
    assert held[0].detail == "unusable detection: stem end unresolved (confidence 0.55 < 0.70)"
    looser = build_queue([doubtful], np.eye(4), wood_planner, 0,
                         targets=TargetConfig(min_confidence=0.5))
    assert looser[0].candidate
    assert build_queue([doubtful], np.eye(4), wood_planner, 0)[0].candidate  # the paper's
    with pytest.raises(ValueError, match="min_confidence"):
        TargetConfig(min_confidence=1.5)


def test_the_cut_is_aimed_along_the_petiole_the_detection_carries():
    @dataclasses.dataclass(frozen=True)
    class WithPetiole(LeafDetection):
        petiole: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))

    R = np.eye(3)
    stem = np.array([0.5, 0.0, 0.5])
    petiole = stem + np.outer(np.linspace(0.0, 0.03, 7), [0.0, 0.0, -1.0])  # hangs down
    leaf = WithPetiole(position=stem + [0.05, 0, 0], rotation=R, dimensions=(0.1, 0.05, 0.002),
                       stem=stem, tip=stem + [0.1, 0, 0], n_points=100, petiole=petiole)
    held = LeafTarget.from_detection(leaf, petiole=True)
    np.testing.assert_allclose(held.cut_point(0.01), stem + [0.0, 0.0, -0.01])
    paper = LeafTarget.from_detection(leaf)
    np.testing.assert_allclose(paper.cut_point(0.01), stem + [-0.01, 0.0, 0.0])
    bare = LeafTarget.from_detection(LeafDetection(**{f.name: getattr(leaf, f.name) for f in
                                                      dataclasses.fields(LeafDetection)}),
                                     petiole=True)
    assert bare.petiole_base is None


def test_a_shifted_scene_is_matched_leaf_by_leaf():
    rng = np.random.default_rng(0)
    centers = rng.uniform(-0.2, 0.2, (8, 3)) + [0.5, 0.0, 0.6]
    old = [LeafTarget(c, np.eye(3), 0.1, 0.05, c - [0.05, 0, 0], c + [0.05, 0, 0])
           for c in centers]
    shift = np.array([0.04, -0.01, 0.0])  # the base was pushed 4 cm
    new = [LeafTarget(t.center + shift, t.R, 0.1, 0.05, t.blade_base + shift, t.tip + shift)
           for t in old]
    np.testing.assert_allclose(scene_shift(old, new, 0.06), shift, atol=1e-9)
    assert np.all(scene_shift(old[:2], new[:2], 0.06) == 0.0)  # too few leaves to tell


def test_find_again_names_why_a_leaf_was_lost(wood_planner, planning):
    first, second = two_leaves(planning)
    queue = build_queue([first, second], np.eye(4), wood_planner, 0, targets=TargetConfig())
    previous = [a.target for a in queue]
    found, lost, shift, _ = find_again(queue, previous, [sure(second, (0.0, 0.0, 0.1))],
                                       np.eye(4), wood_planner, TargetConfig())
    assert found == [] and len(lost) == 2 and np.all(shift == 0.0)
    assert all("not found again within 25 mm" in why for _, why in lost)


def four_leaves(planning) -> list[LeafDetection]:
    """Four resolved leaves side by side (joint 1 turned 0-0.12 rad), nearest first."""
    model, spec = planning
    leaves = [sure(detection_of(leaf_at(model, spec, Q_FINAL + np.array([dq, 0, 0, 0, 0, 0]))))
              for dq in (0.0, 0.04, 0.08, 0.12)]
    return sorted(leaves, key=lambda d: float(np.linalg.norm(d.position)))


def test_a_blocked_view_is_cleared_and_captured_again(wood_planner, planning):
    leaves = four_leaves(planning)
    # after the first cut every queued leaf vanishes at once (a leaf held at the lens), then
    # the view is clear again
    result, camera, ee = run_tool(wood_planner, planning, [leaves, [], leaves[1:]])
    assert "purge" in ee.calls and camera.captures >= 3
    outcomes = [a.outcome for a in result.attempts]
    assert Outcome.LOST_ON_RECAPTURE not in outcomes
    assert outcomes.count(Outcome.CUT_DONE) == 4


def test_a_view_that_stays_blocked_drops_the_leaves(wood_planner, planning):
    leaves = four_leaves(planning)
    result, camera, ee = run_tool(wood_planner, planning, [leaves, [], []])
    assert ee.calls.count("purge") == 1  # one clearing (capture_retries), then dropped
    lost = [a for a in result.attempts if a.outcome is Outcome.LOST_ON_RECAPTURE]
    assert len(lost) == 3 and result.state is State.DONE
