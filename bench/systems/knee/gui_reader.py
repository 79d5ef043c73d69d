"""Reading the KNEE telemetry from any pyserial port: ``simserial://LINK`` on the bench's
links, the pty of ``hil-bench serial-pty``, or a real COM port; the same code for each.

The port is opened with pyserial's ``serial_for_url`` and read without blocking for longer than
``poll_s``; every byte goes through one
:class:`~firmware_emulators.firmware.knee.telemetry.StreamDecoder`, so a reader that starts
mid-frame, garbage and truncated frames resynchronise at the next delimiter and are counted.
``latest`` holds the newest sample for a live view.
"""

from __future__ import annotations

import time
from typing import Any

import serial

from bench.errors import BenchError
from firmware_emulators.firmware.knee.telemetry import BAUD, StreamDecoder, Telemetry


class PortError(BenchError, OSError):
    """The port cannot be opened or read."""


class TelemetryReader:
    def __init__(self, url: str, baud: int = BAUD, poll_s: float = 0.1) -> None:
        try:
            self.port: Any = serial.serial_for_url(url, baudrate=baud, timeout=poll_s)
        except (serial.SerialException, ValueError) as exc:
            raise PortError(f"{url}: {exc}") from exc
        self.url = url
        self.decoder = StreamDecoder()
        self.latest: Telemetry | None = None
        self.bytes_read = 0

    @property
    def ended(self) -> str | None:
        """Why the port has gone quiet for good (the bench's run ended), else None."""
        return getattr(self.port, "ended", None)

    def poll(self) -> list[tuple[float, Telemetry]]:
        """What arrived since the last poll, each with the wall time it was decoded at."""
        try:
            data = self.port.read(max(1, self.port.in_waiting))
        except (serial.SerialException, OSError) as exc:
            raise PortError(f"{self.url}: {exc}") from exc
        self.bytes_read += len(data)
        now = time.time()
        samples = [(now, sample) for sample in self.decoder.feed(data)]
        if samples:
            self.latest = samples[-1][1]
        return samples

    def close(self) -> None:
        self.port.close()
