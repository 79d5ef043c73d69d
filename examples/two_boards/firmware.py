"""The firmware of the two-board example, written against the bench's HAL only.

``sensor``: every ``period_ms`` (default 10) its timer ISR samples ADC channel 0 (a 0.5 Hz
sine around 1.5 V, 12 bits over 3.0 V) and sends ``SensorValue`` (0x100): the raw code and a
rolling counter. ``controller``: every ``period_ms`` it reads the latest ``SensorValue`` from a
receive mailbox and sends ``ControllerCommand`` (0x200): a proportional command
``gain * (setpoint - code)`` and the counter it acted on; a ``Setpoint`` frame (0x080, from
a tester) changes the setpoint from the next ISR on. Both ISRs cost 5,000 CPU cycles.
"""

from __future__ import annotations

import math
from typing import Any

SENSOR_ID, COMMAND_ID, SETPOINT_ID = 0x100, 0x200, 0x080
ISR_CYCLES = 5_000


def sensor(board: Any) -> None:
    period_ns = int(board.param("period_ms", 10.0) * 1_000_000)
    can = board.can_module("A")
    can.configure_tx(0, SENSOR_ID)
    board.adc.connect(0, lambda t: 1.5 + 1.0 * math.sin(2 * math.pi * 0.5 * t / 1e9))
    counter = [0]

    def isr() -> None:
        code = board.adc.sample(board.node.now)[0]
        can.transmit(0, code.to_bytes(2, "little") + bytes((counter[0] & 0xFF,)))
        counter[0] += 1

    board.timer("sample", period_ns, isr, ISR_CYCLES, first_ns=period_ns)


def controller(board: Any) -> None:
    period_ns = int(board.param("period_ms", 10.0) * 1_000_000)
    setpoint, gain = board.param("setpoint", 2048), board.param("gain", 0.5)
    can = board.can_module("A")
    can.configure_rx(0, SENSOR_ID)
    can.configure_rx(2, SETPOINT_ID)
    can.configure_tx(1, COMMAND_ID)
    latest: list[bytes] = []

    def isr() -> None:
        nonlocal setpoint
        new = can.read(2)
        if new is not None:
            setpoint = int.from_bytes(new.data[0:2], "little")
        frame = can.read(0)
        if frame is not None:
            latest[:] = [frame.data]
        if not latest:
            return
        code, seen = int.from_bytes(latest[0][0:2], "little"), latest[0][2]
        command = max(-32768, min(32767, round(gain * (setpoint - code))))
        can.transmit(1, command.to_bytes(2, "little", signed=True) + bytes((seen,)))

    # half a period after the sensor: its frame is on the wire by then
    board.timer("control", period_ns, isr, ISR_CYCLES, first_ns=period_ns + period_ns // 2)
