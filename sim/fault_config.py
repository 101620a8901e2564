"""What faults the twin injects into a run: the `[faults]` section and `--faults SPEC`.

Each rate is a probability per event opportunity, drawn from the trial's own named stream
(`faults`, one child per kind): a frame on the serial line (either way) for the serial faults
and a link loss, a frame reaching the cutter's controller for its reboot, a capture for the
camera's faults, a motion for the arm's, a physics step for the simulation diverging. All rates
0 (the default) injects nothing and builds the rig exactly as without faults. Importing this
module loads no MuJoCo.

    FaultConfig.parse("serial_corrupt=0.01,frame_drop=0.05,link_loss_s=1.0")
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

KINDS = ("serial_corrupt", "serial_drop", "link_loss", "frame_drop", "black_frame",
         "arm_fault", "firmware_reboot", "sim_diverge")


@dataclass(frozen=True)
class FaultConfig:
    """Rates of the injected faults and how each one plays out.

    Attributes:
        serial_corrupt: per frame on the serial line: one byte of it flipped [-].
        serial_drop: per frame on the serial line: one byte of it lost [-].
        link_loss: per frame on the serial line: the cable is lost both ways for
            `link_loss_s` (the frame and those in flight with it) [-].
        frame_drop: per capture: no frame arrives; the camera raises TimeoutError after
            `frame_timeout_s` [-].
        black_frame: per capture: a frame with no depth returns and a black image [-].
        arm_fault: per motion: the arm driver errs part way along it (20-80 % of its
            duration), stops and holds there; the motion reports the error [-].
        firmware_reboot: per frame reaching the cutter's controller: it reboots, its state
            and session lost, and must be greeted (HELLO) and armed again [-].
        sim_diverge: per physics step: the speed of one hinge of a hinged leaf turns
            non-finite (what an exploding contact leaves behind); MuJoCo warns and resets the
            state, the world raises `SimulationDiverged` and the trial ends with it. A rate of
            1e-5 is one divergence per 400 s of simulated time at the default 4 ms step
            (`sim.config.SceneConfig.timestep`) [-].
        start_s: no fault before this much simulated time has passed since the end-effector
            connected [s].
        link_loss_s: how long a link loss lasts [s].
        frame_timeout_s: how long a capture waits for a frame that does not come [s].
        max_per_trial: at most this many faults of each kind in one trial (0: no limit); with
            a rate of 1 it injects a kind at its first opportunities (the fault matrix).
    """

    serial_corrupt: float = 0.0
    serial_drop: float = 0.0
    link_loss: float = 0.0
    frame_drop: float = 0.0
    black_frame: float = 0.0
    arm_fault: float = 0.0
    firmware_reboot: float = 0.0
    sim_diverge: float = 0.0
    start_s: float = 0.0
    link_loss_s: float = 0.5
    frame_timeout_s: float = 0.1
    max_per_trial: int = 0

    def __post_init__(self) -> None:
        for kind in KINDS:
            rate = getattr(self, kind)
            if not (math.isfinite(rate) and 0.0 <= rate <= 1.0):
                raise ValueError(f"[faults] {kind} is a probability per opportunity, in "
                                 f"[0, 1]; got {rate}")
        if not (self.link_loss_s > 0 and self.frame_timeout_s > 0 and self.start_s >= 0):
            raise ValueError("[faults] link_loss_s and frame_timeout_s must be > 0 s, "
                             "start_s >= 0 s")
        if self.max_per_trial < 0:
            raise ValueError(f"[faults] max_per_trial must be >= 0, got {self.max_per_trial}")

    @property
    def active(self) -> bool:
        """True when any fault has a rate above 0."""
        return any(getattr(self, kind) > 0 for kind in KINDS)

    def rates(self) -> dict[str, float]:
        """The rate of each kind, in `KINDS` order."""
        return {kind: getattr(self, kind) for kind in KINDS}

    @classmethod
    def parse(cls, spec: str, base: FaultConfig | None = None) -> FaultConfig:
        """`base` (default: no faults) with the `name=value,...` settings of `spec`.

        Raises:
            ValueError: an unknown name (the message lists the valid ones), a value that is no
                number, or one out of range.
        """
        names = [f.name for f in dataclasses.fields(cls)]
        changes: dict[str, Any] = {}
        for item in filter(None, (part.strip() for part in spec.split(","))):
            name, sep, text = item.partition("=")
            name = name.strip()
            if not sep or name not in names:
                raise ValueError(f"--faults: {item!r} is not name=value with a name of "
                                 f"{names}")
            try:
                changes[name] = int(text) if name == "max_per_trial" else float(text)
            except ValueError:
                raise ValueError(f"--faults: {name} needs a number, got {text!r}") from None
        try:
            return dataclasses.replace(base or cls(), **changes)
        except ValueError as error:
            raise ValueError(f"--faults: {error}") from None
