"""``simserial://LINK[?socket=PATH]``: a pyserial port on one of the kernel's serial links.

It is an untimed endpoint (like a ``simcan`` bus): what it writes leaves at the current bus
time, at the link's baud rate; what it reads arrived at the end of each byte's stop bit. Writes
are credit-limited by the link's transmit queue and block, never drop. The port's own
``baudrate`` setting is not checked against the link's (the link's rate is the truth).
"""

from __future__ import annotations

import time
import urllib.parse
from typing import Any

from serial import SerialBase, SerialException, SerialTimeoutException

from bench.bus import protocol as p
from bench.bus.client.link import Link, expect_records
from bench.bus.protocol import SERIAL_BASE
from bench.errors import BenchError, KernelStopped


class Serial(SerialBase):
    is_open: bool

    def open(self) -> None:
        if self.is_open:
            raise SerialException("port already open")
        parts = urllib.parse.urlsplit(self.portstr)
        if parts.scheme != "simserial" or not parts.netloc:
            raise SerialException(f"expected simserial://LINK[?socket=PATH], got {self.portstr!r}")
        options = urllib.parse.parse_qs(parts.query, keep_blank_values=True)
        unknown = sorted(set(options) - {"socket"})
        if unknown:
            raise SerialException(f"{self.portstr!r}: unknown option {', '.join(unknown)} "
                                  "(simserial://LINK takes only ?socket=PATH)")
        try:
            self._link = Link(f"simserial-{parts.netloc}-{id(self):x}", False,
                              options.get("socket", [None])[0])
            self._line = self._link.open(parts.netloc)
        except BenchError as exc:
            raise SerialException(str(exc)) from exc
        if self._line.index < SERIAL_BASE:
            self._link.close()
            raise SerialException(f"{parts.netloc!r} is a CAN line, not a serial link")
        self._buffer = bytearray()
        self._in_flight = 0
        self.ended: str | None = None  # the kernel ended the run: the port goes quiet
        self.is_open = True

    def close(self) -> None:
        if self.is_open:
            self._link.close()
            self.is_open = False

    def _reconfigure_port(self, *args: Any, **kwargs: Any) -> None:
        """The link's baud rate is fixed by the kernel; nothing to configure."""

    def _pump(self, timeout: float | None) -> bool:
        """Read one packet into the buffer; False if none came within ``timeout``."""
        if self.ended:
            return False
        try:
            packet = self._link.recv(timeout)
        except KernelStopped as exc:
            self.ended = str(exc)
            return False
        except BenchError as exc:
            raise SerialException(str(exc)) from exc
        if packet is None:
            return False
        if packet[0] == p.ENDED:
            self.ended = p.ended_reason(packet)
            return False
        for record in expect_records(packet):
            if record[3] & p.FLAG_OWN:
                self._in_flight -= 1
            else:
                self._buffer += record[5][: record[4]]
        return True

    @property
    def in_waiting(self) -> int:
        while self._pump(0):
            pass
        return len(self._buffer)

    def read(self, size: int = 1) -> bytes:
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        while len(self._buffer) < size:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                break
            if not self._pump(left) and left is not None:
                break
        data, self._buffer = bytes(self._buffer[:size]), self._buffer[size:]
        return data

    def write(self, data: bytes) -> int:
        if self.ended:
            raise SerialException(f"serial link {self._line.name}: {self.ended}")
        payload = bytes(data)
        deadline = None if self._write_timeout is None else (
            time.monotonic() + self._write_timeout)
        for start in range(0, len(payload), 8):
            chunk = payload[start : start + 8]
            while self._in_flight + len(chunk) > self._line.tx_queue:
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    raise SerialTimeoutException("write timeout: the link's queue stayed full")
                self._pump(left)
            record = p.pack_record(self._line.index, p.NOW, 0, 0, len(chunk),
                                   chunk.ljust(8, b"\x00"))
            self._link.send(bytes((p.SEND,)) + record)
            self._in_flight += len(chunk)
        return len(payload)

    def reset_input_buffer(self) -> None:
        self.in_waiting  # noqa: B018 - drain what already arrived
        self._buffer.clear()

    def reset_output_buffer(self) -> None:
        """Bytes already handed to the kernel cannot be taken back."""

    def fileno(self) -> int:
        return int(self._link.sock.fileno())
