"""A tool wedged on a twig gets free along the contact's measured force; the way out goes on."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from planning_helpers import Q_FINAL, leaf_at
from sequencer_fakes import (
    CONTACT,
    FakeCamera,
    FakeClock,
    FakeEndEffector,
    Scheduled,
    WedgeArm,
    detection_of,
)

from control.approach.workspace import opening_fk
from control.sequencer import Operator, Outcome, Sequencer, SequencerConfig, State, motions

# The twig's push on the tool, base frame [N]: sideways, across both the approach line backed
# out along and the way home's first climb (20.2 N, the force of seed 0's wedged trial), so
# neither of those gets the tool free, only a move along the push.
PUSH = np.array([6.0, 19.2, 2.0])


def two_leaves(planning):
    """Two resolved leaves in reach, nearest first."""
    model, spec = planning
    leaves = [dataclasses.replace(detection_of(leaf_at(model, spec, q)), score=1.0)
              for q in (Q_FINAL, Q_FINAL + np.array([0.12, 0.0, 0.0, 0.0, 0.0, 0.0]))]
    return sorted(leaves, key=lambda d: float(np.linalg.norm(d.position)))


def wedged_run(planner, planning, free_after: float, **config):
    """A run whose first approach wedges the tool; the arm frees it `free_after` along PUSH."""
    clock = FakeClock()
    camera = FakeCamera(clock)
    arm = WedgeArm(clock, planning[1].q_home, planner, PUSH, free_after)
    sequencer = Sequencer(camera, arm, FakeEndEffector(clock), clock,
                          Scheduled(camera, [two_leaves(planning)]), planner,
                          SequencerConfig(approach="paper", **config), Operator())
    wedged: list[int] = []

    def first_approach(index: int) -> bool:
        if sequencer.state is State.APPROACHING and not wedged:
            wedged.append(index)
            return True
        return False
    arm.wedge = first_approach
    return sequencer, arm


def test_a_wedged_tool_moves_along_the_force_gets_free_and_the_next_leaf_is_attempted(
        planner, planning):
    sequencer, arm = wedged_run(planner, planning, free_after=0.01)
    result = sequencer.run()
    assert result.state is State.DONE
    first, second = result.attempts
    assert first.outcome is Outcome.ARM_CONTACT and first.detail == f"approach: {CONTACT}"
    assert second.outcome is Outcome.CUT_DONE  # free, the next leaf was attempted and cut
    assert first.escapes == ["retreat: 20.2 N: moved 15 mm along it"]
    escape = arm.follows[arm.escapes[0] - 1]  # the follow that got the tool free
    model, spec = planning
    p, R = opening_fk(model, spec, escape.positions)
    move = p[-1] - p[0]
    np.testing.assert_allclose(move, PUSH / np.linalg.norm(PUSH) * 0.015, atol=1e-3)
    axis = move / np.linalg.norm(move)
    sideways = (p - p[0]) - np.outer((p - p[0]) @ axis, axis)
    assert np.linalg.norm(sideways, axis=1).max() < 2e-3  # a straight segment
    assert max(np.degrees(np.arccos(np.clip((np.trace(R[0].T @ Ri) - 1) / 2, -1, 1)))
               for Ri in R) < 2.0  # the orientation kept
    assert max(arm.gaps) < 1e-9  # every motion starts where the arm stands
    np.testing.assert_allclose(arm.q, planning[1].q_home, atol=1e-6)


def test_a_tool_that_stays_wedged_ends_the_run_in_fault_after_bounded_escapes(planner, planning):
    sequencer, arm = wedged_run(planner, planning, free_after=np.inf, contact_retries=2)
    result = sequencer.run()
    assert result.state is State.FAULT
    assert result.reason.startswith("return: the way to the start pose failed: arm_contact")
    assert result.reason.endswith("met contact 3 times, 0 of 2 escapes along its force moved "
                                  "the tool")
    first, second = result.attempts
    assert first.outcome is Outcome.ARM_CONTACT and second.outcome is Outcome.PENDING
    # two escapes backing out, two on the way home: bounded, each stopped on the twig
    assert len(first.escapes) == 4 and not arm.escapes
    assert all(e.endswith(f"stopped ({CONTACT})") for e in first.escapes)
    assert [e.split(":")[0] for e in first.escapes] == ["retreat"] * 2 + ["return"] * 2


def test_with_escapes_off_the_way_out_ends_as_before(planner, planning):
    sequencer, arm = wedged_run(planner, planning, free_after=0.01, escape_distance=0.0)
    result = sequencer.run()
    assert result.state is State.FAULT and result.reason.endswith("met contact 3 times")
    assert result.attempts[0].escapes == [] and not arm.escapes


def test_the_escape_is_a_straight_move_of_the_opening_along_the_force(planner, planning):
    model, spec = planning
    path = motions.escape(planner, Q_FINAL, PUSH, 0.02)
    assert path is not None
    p, _ = opening_fk(model, spec, path.positions)
    np.testing.assert_allclose(p[-1] - p[0], PUSH / np.linalg.norm(PUSH) * 0.02, atol=2e-3)
    np.testing.assert_allclose(path.velocities[[0, -1]], 0.0, atol=1e-9)  # from and to rest
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(path.times)
    assert speed.max() <= planner.config.approach_speed * 1.1
    assert motions.escape(planner, Q_FINAL, np.zeros(3), 0.02) is None  # no direction


def test_config_rejects_a_negative_escape_distance():
    with pytest.raises(ValueError, match="escape_distance"):
        SequencerConfig(escape_distance=-0.01)

