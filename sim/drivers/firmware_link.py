"""The twin's end-effector: the serial client over an in-process link to the firmware model.

All of it runs in the world's simulated time. `FirmwareLink` is a pyserial port whose bytes
take their time on the line (10 bits each at the baud rate) in simulated seconds; reading it
steps the world until the reply is there. A world hook runs the firmware model's loop every
physics step: it reads the tool's sensors, updates the model, hands it the bytes that have
arrived, sends its replies and drives the tool's actuators (`sim.drivers.firmware_io`). The
twin so exercises the real protocol and client, deterministically and faster than real time.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable

import serial

from hardware.endeffector import SerialEndEffector
from hardware.firmware.model import Device
from sim.drivers.firmware_io import ToolIO, tool_io
from sim.physics.plant import ToolPlant
from sim.world import World

MAX_BLOCK_S = 10.0  # [s] a read without timeout gives up after this much simulated time


class FirmwareLink(serial.SerialBase):
    """A serial line inside the twin, timed in the world's simulated seconds.

    Attributes:
        lost: the directions ("device", "host") in which bytes are lost: a broken wire.
        corrupt: applied to every chunk of bytes in flight (None: a clean line).
    """

    def __init__(self, world: World, baudrate: int = 115200,
                 name: str = "twin-firmware") -> None:
        super().__init__(port=None, baudrate=baudrate, timeout=0.0)
        self.world = world
        self.name = self.portstr = name
        self.lost: set[str] = set()
        self.corrupt: Callable[[bytes], bytes] | None = None
        self._to_device: deque[tuple[float, int]] = deque()
        self._to_host: deque[tuple[float, int]] = deque()
        self._line_free = {"device": 0.0, "host": 0.0}
        self.is_open = True

    def open(self) -> None:
        """Opens the line (it needs no device)."""
        self.is_open = True

    def close(self) -> None:
        """Closes the host's end."""
        self.is_open = False

    def _reconfigure_port(self, *args: object, **kwargs: object) -> None:
        """Nothing to configure on an in-process line."""

    @property
    def in_waiting(self) -> int:
        """Bytes that have arrived at the host."""
        now = self.world.time
        return sum(1 for t, _ in self._to_host if t <= now)

    def read(self, size: int = 1) -> bytes:
        """Up to `size` bytes; steps the world until they arrive or the timeout has passed."""
        wait = MAX_BLOCK_S if self.timeout is None else self.timeout
        deadline = self.world.time + wait - 0.5 * self.world.timestep
        out = bytearray(self._take(self._to_host, size))
        while len(out) < size and self.world.time < deadline:
            self.world.step(1)
            out += self._take(self._to_host, size - len(out))
        return bytes(out)

    def write(self, data: bytes) -> int:
        """Puts bytes on the line to the device."""
        self._send(self._to_device, "device", bytes(data))
        return len(data)

    def reset_input_buffer(self) -> None:
        """Discards what has arrived at the host."""
        now = self.world.time
        while self._to_host and self._to_host[0][0] <= now:
            self._to_host.popleft()

    def reset_output_buffer(self) -> None:
        """Nothing is buffered on the host's side."""

    def disconnect(self) -> None:
        """Pulls the cable: bytes in flight and later ones are lost both ways."""
        self.lost = {"device", "host"}
        self._to_device.clear()
        self._to_host.clear()

    def device_read(self) -> bytes:
        """The device's side: bytes that have arrived from the host."""
        line = self._to_device
        if not line or line[0][0] > self.world.data.time:  # nothing there yet (most loops)
            return b""
        return self._take(line, len(line))

    def device_write(self, data: bytes) -> None:
        """The device's side: puts reply bytes on the line to the host."""
        self._send(self._to_host, "host", data)

    def reset(self) -> None:
        """Empties the line (the world was reset)."""
        self._to_device.clear()
        self._to_host.clear()
        self._line_free = {"device": 0.0, "host": 0.0}

    def _send(self, line: deque[tuple[float, int]], end: str, data: bytes) -> None:
        if end in self.lost or not data:
            return
        if self.corrupt is not None:
            data = self.corrupt(data)
        byte_time = 10.0 / self.baudrate
        t = max(self.world.time, self._line_free[end])
        for byte in data:
            t += byte_time
            line.append((t, byte))
        self._line_free[end] = t

    def _take(self, line: deque[tuple[float, int]], size: int) -> bytes:
        now, out = self.world.time, bytearray()
        while line and len(out) < size and line[0][0] <= now:
            out.append(line.popleft()[1])
        return bytes(out)


class FirmwareInTheLoop:
    """The firmware model on the world's clock, wired to a tool and to a link.

    Args:
        world: the world; the firmware's loop runs after every physics step.
        io: the tool's sensors and actuators.
        baudrate: the link's speed [bit/s].
    """

    def __init__(self, world: World, io: ToolIO, baudrate: int = 115200) -> None:
        self.world, self.io = world, io
        self.device = Device(io.kind)
        self.link = FirmwareLink(world, baudrate)
        world.add_hook(after=self._loop, on_reset=self._reset)

    def now_ms(self) -> int:
        """The firmware's millisecond clock: simulated time, truncated [ms]."""
        return int(math.floor(self.world.time * 1000 + 1e-6))

    def _loop(self, world: World) -> None:
        now = self.now_ms()
        device, io, link = self.device, self.io, self.link
        io.step(world, device.outputs())
        device.update(now, io.read(world))
        received = link.device_read()
        if received:
            device.receive(received, now)
        reply = device.transmit()
        if reply:
            link.device_write(reply)
        io.apply(world, device.outputs())

    def _reset(self) -> None:
        self.device.boot(0)
        self.link.reset()
        self.io.reset()


class TwinEndEffector(SerialEndEffector):
    """`SerialEndEffector` on the in-process link, with the firmware in the loop.

    Tests reach the link and the device through `firmware` to pull the cable or corrupt the line.
    """

    def __init__(self, firmware: FirmwareInTheLoop, timeout: float = 0.05) -> None:
        super().__init__(firmware.link, baudrate=firmware.link.baudrate, timeout=timeout,
                         clock=firmware.world, heartbeat_thread=False,
                         expect_kind=firmware.io.kind)
        self.firmware = firmware
        firmware.world.add_hook(after=lambda _: self.keepalive())


def firmware_end_effector(plant: ToolPlant, timeout: float = 0.05) -> TwinEndEffector:
    """The twin's end-effector: the client over the in-process link to the firmware model.

    Args:
        plant: the tool's actuators and sensors in the world.
        timeout: the client's reply timeout, in simulated time [s].
    """
    return TwinEndEffector(FirmwareInTheLoop(plant.world, tool_io(plant)), timeout)
