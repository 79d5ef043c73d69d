"""The SCI (UART, 8N1) with the 16-level FIFOs of the C2000 parts.

Writes go into the transmit FIFO (``write`` returns how many bytes fitted: 16 minus the bytes
written and not yet sent); they leave at the end of the ISR that wrote them and then take 10
bit times each on the link. Received bytes wait in the 16-level receive FIFO; a byte that finds
it full is lost and counted as an **overrun**. If the SCI is configured for another baud rate
than the link runs at, every byte is garbled: counted as a **framing error** and dropped.
"""

from __future__ import annotations

from collections import deque

from bench.bus.client.participant import SerialEndpoint
from firmware_emulators.hal.cpu import Cpu

FIFO_DEPTH = 16


class Sci:
    def __init__(self, label: str, endpoint: SerialEndpoint, cpu: Cpu) -> None:
        self.label, self.endpoint, self.cpu = label, endpoint, cpu
        self.baud = endpoint.baud
        self.rx: deque[int] = deque()
        self.overruns = 0
        self.framing_errors = 0
        self.received = 0
        self._queued = 0  # written in the running ISR, not yet handed to the link
        endpoint.on_byte = self._on_byte

    def configure(self, baud: int) -> None:
        self.baud = baud

    @property
    def tx_level(self) -> int:
        return self.endpoint.in_flight + self._queued

    def write(self, data: bytes) -> int:
        """Put as much of ``data`` as fits into the transmit FIFO; return how much did."""
        accepted = bytes(data[: max(0, FIFO_DEPTH - self.tx_level)])
        if accepted:
            self._queued += len(accepted)

            def send(at: int, chunk: bytes = accepted) -> None:
                self._queued -= len(chunk)
                self.endpoint.write(chunk, at_ns=at)

            self.cpu.emit(send)
        return len(accepted)

    def read(self, limit: int = FIFO_DEPTH) -> bytes:
        out = bytearray()
        while self.rx and len(out) < limit:
            out.append(self.rx.popleft())
        return bytes(out)

    def _on_byte(self, _time_ns: int, byte: int) -> None:
        if self.baud != self.endpoint.baud:
            self.framing_errors += 1
            return
        if len(self.rx) >= FIFO_DEPTH:
            self.overruns += 1
            return
        self.rx.append(byte)
        self.received += 1

    def report(self) -> dict[str, int]:
        return {"received": self.received, "overruns": self.overruns,
                "framing_errors": self.framing_errors}
