"""The arm's motions around one leaf: the plan's two parts, their reversal, a way back home.

The retreat is the straight approach run backwards and the return the transit run backwards:
a time-reversed trajectory keeps its joint speed and acceleration limits and passes through the
same checked configurations. A motion the arm stopped part-way (it felt contact) is backed out
of along the path it came (`along`): from where the arm stands to the path's nearest waypoint,
then the path's waypoints back to its start, timed anew to start and end at rest. From anywhere
else (after a failed motion) the way back is the planner's transit to the start pose, checked
against the planner's obstacles (the robot, the ground and a capture's wood). A way out that
meets contact first gets free along the force the contact put on the tool (`escape`): a short
straight move of the opening, the straight approach's IK line and speed cap.
"""

from __future__ import annotations

import numpy as np

from control.approach import ApproachPlan, ApproachPlanner
from control.approach.trajectory import decimate, time_parameterize
from control.approach.transit import unwrap_near
from control.geometry import site_pose
from control.interfaces import JointTrajectory

AT_POSE = 1e-3  # joint distance below which the arm counts as at a pose [rad]
# Waypoint spacing of a path backed out along [rad]: the dense samples of a timed trajectory
# would make the new timing's spline wiggle; at 5 mrad a joint line between waypoints stays
# within a fraction of a millimetre of the path the arm came along.
PATH_SPACING = 0.005


def plan_parts(plan: ApproachPlan) -> tuple[JointTrajectory, JointTrajectory]:
    """Splits a successful plan into (transit to the offset pose, straight approach)."""
    if plan.trajectory is None:
        raise ValueError("a failed plan has no trajectory")
    trajectory, k = plan.trajectory, plan.approach_start
    return _slice(trajectory, 0, k + 1), _slice(trajectory, k, len(trajectory.times))


def reverse(trajectory: JointTrajectory) -> JointTrajectory:
    """The same path run backwards in time (speeds negated, same limits)."""
    times = trajectory.times[-1] - trajectory.times[::-1]
    return JointTrajectory(times, trajectory.positions[::-1].copy(),
                           -trajectory.velocities[::-1])


def is_motion(trajectory: JointTrajectory) -> bool:
    """True when the trajectory moves the arm at all."""
    span = np.ptp(trajectory.positions, axis=0) if len(trajectory.times) > 1 else np.zeros(1)
    return len(trajectory.times) > 1 and float(np.max(span)) > AT_POSE


def along(planner: ApproachPlanner, trajectory: JointTrajectory, q_now: np.ndarray,
          backwards: bool = True, slow: bool = False) -> JointTrajectory | None:
    """From q_now (6,) [rad] along `trajectory`'s path to its start (or its end), or None if there.

    The arm stands on or near the path (a motion stopped part-way): q_now is placed on the
    path's nearest segment, and the new path runs from that point to the segment's end behind
    it (ahead of it, forwards), then along the waypoints, thinned to `PATH_SPACING`. The arm's
    offset from the path (its servos' tracking error, the contact's push: tens of mrad) is
    kept at the start and shrinks linearly along the path to none at its end, so the first
    targets are where the arm stands: targets pulled back onto the path at once would jerk
    the tool into what it touched. It is timed to start and end at rest within the joint limits, as
    the planner times a transit; `slow` (a straight approach's line) keeps it no faster along
    the path than `trajectory` went (its peak joint-space speed), so the approach's Cartesian
    cap holds about as it did on the way in.
    """
    q_now = np.asarray(q_now, dtype=float)
    positions = np.asarray(trajectory.positions, dtype=float)
    if len(positions) < 2:
        return None
    k, on_path = _nearest_segment(positions, q_now)
    rest = positions[k::-1] if backwards else positions[k + 1:]
    offset = q_now - on_path
    path = decimate(np.vstack([on_path, rest]), PATH_SPACING)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    path = path + np.outer(1.0 - arc / max(float(arc[-1]), 1e-12), offset)
    if float(np.max(np.abs(path[-1] - q_now))) < AT_POSE:
        return None
    spec, dt = planner.spec, planner.config.control_dt
    if slow:
        peak = float(np.max(np.linalg.norm(trajectory.velocities, axis=1)))
        timed = time_parameterize(path, spec.v_max, spec.a_max, dt,
                                  s_dot_max=peak if peak > 0 else None, grid_step=0.002)
    else:
        timed = time_parameterize(path, spec.v_max, spec.a_max, dt, grid_step=0.02)
    return timed if is_motion(timed) else None


def _nearest_segment(positions: np.ndarray, q: np.ndarray) -> tuple[int, np.ndarray]:
    """(k, q_on): the segment (positions[k], positions[k + 1]) nearest to q, its point [rad]."""
    a, b = positions[:-1], positions[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                              1e-18), 0.0, 1.0)
    points = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(points - q, axis=1)))
    return k, points[k]


def path_home(planner: ApproachPlanner, q_now: np.ndarray,
              q_home: np.ndarray) -> JointTrajectory | None:
    """A checked trajectory from q_now to q_home [rad], or None when none is found.

    The planner's transit: the joint line, via poses (folded, or backed out along the
    opening's axis), then a collision-avoiding move.
    """
    q_now, q_home = np.asarray(q_now, dtype=float), np.asarray(q_home, dtype=float)
    if float(np.max(np.abs(q_now - q_home))) < AT_POSE:
        return None
    ik = planner.ik
    ik.configuration.update(q_now)
    T_opening = site_pose(ik.configuration.data, planner.spec.opening_id)
    transit = planner.transit.direct(q_now, q_home, T_opening)
    if transit is None:
        transit = planner.transit.avoiding(q_now, q_home)
    if not transit.converged:
        return None
    return planner.transit.timed(transit)


def path_to_pose(planner: ApproachPlanner, q_now: np.ndarray,
                 T_opening: np.ndarray) -> JointTrajectory | None:
    """A checked trajectory that brings the opening to `T_opening` (4, 4), or None.

    The pose IK from q_now, else from the reachability map's nearest samples, then the
    planner's transit (joint line, via poses, or a collision-avoiding move) to the
    configuration found.
    """
    q_now = np.asarray(q_now, dtype=float)
    cfg, ik = planner.config, planner.ik
    reach = ik.reach(q_now, T_opening, cfg.max_transit_iterations)
    for start in [] if reach.converged else planner.workspace.starts(T_opening, cfg.ik_start_count):
        reach = ik.reach(start, T_opening, cfg.ik_start_iterations)
        if reach.converged:
            break
    if not reach.converged:
        return None
    q_goal = unwrap_near(reach.path[-1], q_now, np.isinf(ik.upper))
    transit = planner.transit.direct(q_now, q_goal, T_opening)
    if transit is None:
        transit = planner.transit.avoiding(q_now, q_goal)
    if not transit.converged:
        return None
    return planner.transit.timed(transit)


def escape(planner: ApproachPlanner, q_now: np.ndarray, force_base: np.ndarray,
           distance: float) -> JointTrajectory | None:
    """The opening moved `distance` [m] along `force_base` (3,) [N], its orientation kept.

    The force is what the contact put on the tool, arm's base frame: it points away from what
    the tool touched. The move is planned as the straight approach is (`LineFollower`, IK
    targets on the segment, timed under `approach_speed`), without a clearance check: the tool
    touches what it leaves, and the planner's wood would flag it. None when there is no
    direction (no force) or the line cannot be followed (a joint limit, a singularity).
    """
    force_base = np.asarray(force_base, dtype=float)
    magnitude = float(np.linalg.norm(force_base))
    if not (magnitude > 0 and np.isfinite(magnitude)) or not distance > 0:
        return None
    q_now = np.asarray(q_now, dtype=float)
    ik, cfg, spec = planner.ik, planner.config, planner.spec
    ik.configuration.update(q_now)
    T_from = site_pose(ik.configuration.data, spec.opening_id)
    T_to = T_from.copy()
    T_to[:3, 3] += force_base / magnitude * distance
    ik.posture_task.set_target(q_now)
    line = planner.line.follow(q_now, T_from, T_to)
    if not line.converged:
        return None
    timed = time_parameterize(np.array(line.path), spec.v_max, spec.a_max, cfg.control_dt,
                              s=np.array(line.arc), s_dot_max=cfg.approach_speed,
                              grid_step=0.002)
    return timed if is_motion(timed) else None


def _slice(trajectory: JointTrajectory, start: int, stop: int) -> JointTrajectory:
    times = trajectory.times[start:stop]
    return JointTrajectory(times - times[0], trajectory.positions[start:stop].copy(),
                           trajectory.velocities[start:stop].copy())
