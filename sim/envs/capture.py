"""Whether the target leaf is captured: the capture physics' measurement, as the task reads it.

The measurement is the twin's one (`sim.physics.capture.measure_capture`): the leaf's line
from its tip to its petiole base against the opening, the share of the blade inside the
chamber (or cavity) from the tip, and where the leaf crosses the cutting plane. The task asks
a little more than the physics does for an episode's success: at least `blade_share` of the
blade inside, so a policy learns to bring the leaf in, not only to touch the chamber with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.envs.physics import ApproachPhysics
from sim.physics.capture import measure_capture as measure_physics


@dataclass(frozen=True)
class CaptureReading:
    """The target's state relative to the opening.

    Attributes:
        blade_inside: share of the blade's length, from the tip, inside the chamber [-].
        crossing: (2,) where the leaf crosses the cutting plane, opening x and y [m]; NaN
            when it does not cross.
        stem_left: petiole length between the blade base and the crossing [m]; NaN when the
            petiole does not cross the plane.
        captured: the physics' capture, with at least the required share of blade inside.
    """

    blade_inside: float
    crossing: np.ndarray
    stem_left: float
    captured: bool


NO_CAPTURE = CaptureReading(0.0, np.full(2, np.nan), float("nan"), False)


def measure_capture(physics: ApproachPhysics, leaf: int, blade_share: float) -> CaptureReading:
    """Measures the capture of leaf `leaf` by the opening at the current state.

    Args:
        physics: the scene's readouts.
        leaf: the target's index.
        blade_share: share of the blade's length that must be inside the chamber [-].
    """
    scene = physics.scene
    state = measure_physics(scene.physics.tool, scene.leaves, physics.data, leaf)
    crossing = state.crossing_xy if state.crossing != "none" else np.full(2, np.nan)
    stem = state.stem_at_plane if state.crossing == "petiole" else float("nan")
    return CaptureReading(state.blade_inside_fraction, crossing, stem,
                          bool(state.captured and state.blade_inside_fraction >= blade_share))
