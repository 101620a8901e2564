"""The twin's world: the compiled model and its state, the one physics step, the simulated clock.

Every driver advances the same `World`: the arm while it follows a trajectory, the sequencer
while it waits (`sleep`), the end-effector while it cuts. Parts that act on the physics at
every step (suction, wind, the base's acceleration limits, cut detection, firmware clocks)
register hooks, so whoever steps the world steps all of them.

MuJoCo answers a state it cannot integrate (a non-finite position, speed or acceleration) with a
warning and a silent reset to the model's defaults; the world turns that into
`SimulationDiverged`, raised from that step and every later one until `reset`, so no part
carries on from a state that jumped.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import mujoco
import numpy as np

StepHook = Callable[["World"], None]
_SLEEP = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
_BAD_STATE = {int(mujoco.mjtWarning.mjWARN_BADQPOS): "position",  # warning -> what went bad
              int(mujoco.mjtWarning.mjWARN_BADQVEL): "speed",
              int(mujoco.mjtWarning.mjWARN_BADQACC): "acceleration"}


class SimulationDiverged(RuntimeError):
    """The physics produced a non-finite state; MuJoCo reset it, the world refuses to go on.

    Attributes:
        time: simulated time of the last good state [s].
        joint: name of the joint whose degree of freedom went bad ('' when unnamed).
    """

    def __init__(self, time: float, joint: str, quantity: str) -> None:
        self.time, self.joint = time, joint
        where = f"joint {joint!r}" if joint else "an unnamed joint"
        super().__init__(f"the simulation diverged at {time:.3f} s: non-finite {quantity} "
                         f"at {where}; MuJoCo reset the state, reset the world to go on")


@contextmanager
def without_sleep(model: mujoco.MjModel) -> Iterator[None]:
    """Sleeping switched off for the calls inside (every body, static ones too, is computed)."""
    flags = model.opt.enableflags
    model.opt.enableflags = flags & ~_SLEEP
    try:
        yield
    finally:
        model.opt.enableflags = flags


def forward_all(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """mj_forward that also recomputes the static bodies' geoms, cameras and lights.

    With sleeping enabled MuJoCo computes the world-fixed parts once; after moving one of them
    in the model (a stump on the static foliage, a world camera) run this instead.
    """
    with without_sleep(model):
        mujoco.mj_forward(model, data)


class World:
    """One MuJoCo model and state, stepped only through `step`.

    Attributes:
        model: the compiled scene.
        data: its state.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData | None = None) -> None:
        self.model = model
        self.data = mujoco.MjData(model) if data is None else data
        self._before: list[StepHook] = []
        self._after: list[StepHook] = []
        self._on_reset: list[Callable[[], None]] = []
        self.diverged: SimulationDiverged | None = None

    @property
    def timestep(self) -> float:
        """The physics step [s]."""
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        """Simulated time since the last reset [s]."""
        return float(self.data.time)

    def now(self) -> float:
        """The clock's reading: simulated time [s] (`control.interfaces.Clock`)."""
        return self.time

    def sleep(self, seconds: float) -> None:
        """Lets `seconds` of simulated time pass, stepping the physics (`Clock`)."""
        if seconds < 0 or not np.isfinite(seconds):
            raise ValueError(f"sleep needs a finite duration >= 0 s, got {seconds}")
        self.step(int(round(seconds / self.timestep)))

    def add_hook(self, before: StepHook | None = None, after: StepHook | None = None,
                 on_reset: Callable[[], None] | None = None) -> None:
        """Registers functions run before and after every physics step, and at reset."""
        if before is not None:
            self._before.append(before)
        if after is not None:
            self._after.append(after)
        if on_reset is not None:
            self._on_reset.append(on_reset)

    def wrap_hooks(self, wrap: Callable[[StepHook], StepHook]) -> None:
        """Replaces every registered step hook (before and after) by `wrap(hook)`, in place.

        For instrumenting the hooks (a profiler's timers); hooks added later are not wrapped.
        """
        self._before[:] = [wrap(hook) for hook in self._before]
        self._after[:] = [wrap(hook) for hook in self._after]

    def step(self, n: int = 1) -> None:
        """Advances the physics `n` steps, running the hooks around each.

        Raises:
            SimulationDiverged: a step produced a non-finite state (now, or since the last
                reset).
        """
        model, data = self.model, self.data
        before, after = self._before, self._after
        for _ in range(n):
            if self.diverged is not None:
                raise self.diverged
            for hook in before:
                hook(self)
            time = data.time
            mujoco.mj_step(model, data)
            if data.time <= time:  # MuJoCo's reset after a bad state set the clock back
                self._diverge(time)
            for hook in after:
                hook(self)

    def _diverge(self, time: float) -> None:
        """Records the divergence MuJoCo just warned of and raises it."""
        counts = self.data.warning.number
        warning = max(_BAD_STATE, key=lambda w: counts[w])
        dof = int(self.data.warning[warning].lastinfo)
        joint = ""
        if 0 <= dof < self.model.nv:
            joint = self.model.joint(int(self.model.dof_jntid[dof])).name
        self.diverged = SimulationDiverged(float(time), joint, _BAD_STATE[warning])
        raise self.diverged

    def forward(self) -> None:
        """Recomputes positions and derived quantities (static parts too), time unchanged."""
        forward_all(self.model, self.data)

    def reset(self) -> None:
        """Resets the state to the model's defaults and tells the registered parts."""
        mujoco.mj_resetData(self.model, self.data)
        self.diverged = None
        for hook in self._on_reset:
            hook()
