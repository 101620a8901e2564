"""How far the parked base strayed: the largest displacement of the Husky from its start pose.

A hook after every physics step compares the Husky's free joint with its pose at the last
reset (position and orientation) and keeps the largest distance and turn since then. It reads
ground truth, as the benchmark's scorer does; nothing on the robot sees it.
"""

from __future__ import annotations

import math

from sim.world import World


class BaseDrift:
    """The base's largest displacement from its pose at the last reset (or `restart`).

    Attributes:
        distance: the largest translation so far [m].
        turn: the largest rotation so far [rad].
    """

    def __init__(self, world: World, qpos_address: int) -> None:
        """Watches the free joint whose position starts at `qpos_address` of `world`."""
        self.world, self._adr = world, int(qpos_address)
        self.distance, self.turn = 0.0, 0.0
        self._start: list[float] = []
        self.restart()
        world.add_hook(after=self._after, on_reset=self.restart)

    def restart(self) -> None:
        """Takes the base's pose now as the start and forgets the displacements."""
        a = self._adr
        self._start = [float(x) for x in self.world.data.qpos[a: a + 7]]
        self.distance, self.turn = 0.0, 0.0

    def _after(self, world: World) -> None:
        # Scalar arithmetic on Python floats, read in one call: this runs every physics step.
        a = self._adr
        x, y, z, qw, qx, qy, qz = world.data.qpos[a: a + 7].tolist()
        s = self._start
        distance = math.sqrt((x - s[0]) ** 2 + (y - s[1]) ** 2 + (z - s[2]) ** 2)
        dot = abs(qw * s[3] + qx * s[4] + qy * s[5] + qz * s[6])
        turn = 2.0 * math.acos(min(1.0, dot))
        if distance > self.distance:
            self.distance = distance
        if turn > self.turn:
            self.turn = turn

    def largest(self) -> tuple[float, float]:
        """The largest translation [m] and rotation [deg] since the start."""
        return self.distance, math.degrees(self.turn)
