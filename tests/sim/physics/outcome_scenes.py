"""One small scene per outcome class, each built to cause it (geometry and settings only).

Every scene hangs the target leaf 0 (90 x 48 mm blade, 30 mm petiole) from a twig at 1 m and
drives the tool's opening straight up toward it, from 1 cm below the tip to a cutting plane
`margin` past the blade base (negative: into the blade), at 0.08 m/s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim.config import PhysicsConfig, SuctionConfig
from sim.testbed import build_testbed, hanging_leaf, twig
from sim.tree import LeafSpec

H = 1.0  # [m] height of the twig
TWIG = twig(0, [-0.06, 0.0, H + 0.004], [0.06, 0.0, H + 0.004])


def tilted_leaf(index: int, petiole_base, tilt: float) -> LeafSpec:
    """A leaf hanging from `petiole_base`, its midrib tilted by `tilt` [rad] toward -y."""
    leaf = hanging_leaf(index, petiole_base)
    m = np.array([0.0, -np.sin(tilt), -np.cos(tilt)])
    a = np.array([1.0, 0.0, 0.0])
    R = np.column_stack([m, a, np.cross(m, a)])
    base = leaf.petiole_base + leaf.petiole_length * m
    return LeafSpec(index, 0, leaf.petiole_base, base, base + 0.5 * leaf.length * m, R,
                    leaf.length, leaf.width, leaf.petiole_length, 0.0, 0.0, leaf.template,
                    leaf.color_class, leaf.rgb)


@dataclass(frozen=True)
class OutcomeScene:
    """A scene and the attempt that should end in `outcome` (and `cause`, when given)."""

    outcome: str
    leaves: tuple[LeafSpec, ...]
    wood: tuple = (TWIG,)
    margin: float = 0.01
    start_below: float = 0.01  # [m] the opening starts this far below the lowest tip
    physics: dict[str, PhysicsConfig] = field(default_factory=dict)
    extra_wood: dict[str, tuple] = field(default_factory=dict)
    cause: str = ""

    def build(self, ee: str, seed: int = 0):
        """The scene for tool `ee`, and where its attempt starts and ends (the opening) [m]."""
        wood = [*self.wood, *self.extra_wood.get(ee, ())]
        bed = build_testbed(ee, list(self.leaves), wood, self.physics.get(ee), seed)
        target = self.leaves[0]
        lowest = min(leaf.tip[2] for leaf in self.leaves)
        start = np.array([0.0, 0.0, lowest - self.start_below])
        end = np.array([0.0, 0.0, target.blade_base[2] + self.margin
                        - bed.physics.tool.cutter_depth])
        return bed, start, end

    def run(self, ee: str, seed: int = 0):
        """Builds the scene for tool `ee` and runs the attempt; returns the record."""
        bed, start, end = self.build(ee, seed)
        return bed.attempt(0, start, end)


def _target(**kwargs) -> LeafSpec:
    return hanging_leaf(0, [0.0, 0.0, H], **kwargs)


SCENES = {
    # the leaf right on the axis, the cut planned 10 mm up the petiole
    "clean": OutcomeScene("clean", (_target(),)),
    # the petiole 1 mm past the line where the electrical tool's gates meet, toward the bottom
    # gate: the razor passes that gate's edge by only 1.5 mm, a petiole's radius, so the
    # petiole is cut through because the bottom gate holds it at its edge
    "past_the_meeting_line": OutcomeScene("clean", (hanging_leaf(0, [0.0, -0.001, H]),)),
    # the approach ends at the blade base, 2 mm into the blade
    "near_miss": OutcomeScene("near_miss", (_target(),), margin=-0.002),
    # the approach ends 35 mm into the blade
    "mid_blade": OutcomeScene("mid_blade", (_target(),), margin=-0.035),
    # a stalled cutter: the piston at 0.16 MPa cannot cut the petiole; a twig through the
    # opening stops the electrical tool's gates (its servo cuts any petiole)
    "missed": OutcomeScene(
        "missed", (_target(),),
        extra_wood={"electrical": (twig(1, [0.018, 0.0, H - 0.025], [0.018, 0.0, H + 0.004],
                                        radius=0.003),)},
        physics={"pneumatic": PhysicsConfig(supply_pressure=160000)}),
    # two petioles in the opening, 30 mm apart, narrow blades that both fit: the target cut
    # clean, its neighbour the attempt's collateral
    "collateral": OutcomeScene("clean", (
        hanging_leaf(0, [-0.015, 0.0, H], width=0.025),
        hanging_leaf(1, [0.015, 0.0, H], width=0.025))),
    # a neighbour in front of the face: lower down, leaning toward the target; the face pushes
    # it into the target, which swings off the opening (the pneumatic tool's suction off: it
    # draws the target back in, `test_tool`'s suction tests)
    "pushed_away": OutcomeScene("not_captured", (_target(), tilted_leaf(1, [0, 0.03, H - 0.1],
                                                                       0.5)),
                                cause="pushed_away",
                                physics={"pneumatic": PhysicsConfig(
                                    suction=SuctionConfig(enabled=False))}),
    # a branch across the approach, 2 cm below the target's tip
    "blocked_by_branch": OutcomeScene(
        "not_captured", (_target(),),
        wood=(TWIG, twig(1, [-0.08, 0, H - 0.14], [0.08, 0, H - 0.14])), start_below=0.07,
        cause="blocked_by_branch"),
    # the approach stops 2 cm before the tip reaches the opening: nothing pushes the leaf
    "tip_outside": OutcomeScene("not_captured", (_target(),), margin=-0.11,
                                cause="tip_outside"),
}
