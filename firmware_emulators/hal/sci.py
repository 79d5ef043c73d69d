"""The SCI (UART, 8N1) with the 16-level FIFOs of the C2000 parts: the board model's
(``firmware_emulators/c_board/src/model_sci.c``, which C boards run too), bound here.

Writes go into the transmit FIFO (``write`` returns how many bytes fitted: 16 minus the bytes
written and not yet gone); they leave at the end of the ISR that wrote them and then take 10
bit times each on the link. Received bytes wait in the 16-level receive FIFO; a byte that finds
it full is lost and counted as an **overrun**. If the SCI is configured for another baud rate
than the link runs at, every byte is garbled: counted as a **framing error** and dropped.
"""

from __future__ import annotations

from bench.bus.client.participant import SerialEndpoint
from firmware_emulators.hal.cpu import SCI_LINE, Cpu

FIFO_DEPTH = 16


class Sci:
    def __init__(self, label: str, module: int, endpoint: SerialEndpoint, cpu: Cpu) -> None:
        self.label, self.module, self.endpoint, self.cpu = label, module, endpoint, cpu
        self.baud = endpoint.baud
        self._model = cpu.model
        cpu.serial[SCI_LINE + module] = endpoint
        self._model.sci_attach(module, SCI_LINE + module, endpoint.baud)
        endpoint.on_byte = lambda _t, byte: self._model.sci_byte(module, byte)

    def configure(self, baud: int) -> None:
        self.baud = baud
        self._model.sci_config(self.module, baud)

    @property
    def tx_level(self) -> int:
        return self._model.sci_levels(self.module, self.cpu.node.now)[0]

    @property
    def rx_level(self) -> int:
        return self._model.sci_levels(self.module, self.cpu.node.now)[1]

    def write(self, data: bytes) -> int:
        """Put as much of ``data`` as fits into the transmit FIFO; return how much did."""
        return self._model.sci_write(self.module, bytes(data[:FIFO_DEPTH]), self.cpu.node.now)

    def read(self, limit: int = FIFO_DEPTH) -> bytes:
        return self._model.sci_read(self.module, limit)

    def report(self) -> dict[str, int]:
        return self._model.sci_report(self.module)
