"""A simcan line in real time joined to an external python-can bus, both ways.

So that one real board, or an adapter and the tools behind it, takes part in an otherwise
emulated network: every frame that ends on the kernel's line is sent on the external bus, and
every frame received from the external bus is sent on the line (where it arbitrates with the
emulated boards' frames at the moment the bridge hands it over). Two python-can ``Notifier``
threads carry the two directions; an error in either stops the bridge with that error, never a
silently dead thread.

No echo loops: the line never gives the bridge back what it sent (simcan returns only a
transmit confirmation, which is not forwarded), and a frame the external bus gives back to its
sender (``udp_multicast`` does, SocketCAN does not) is recognised by its content among the
frames the bridge sent in the last second and dropped once. A real node that sends the very
same frame within that second of the bridge would lose that one frame: said, and counted.

Each crossing frame is logged (``--log FILE.csv``) with both clocks: the host's wall time
(Unix seconds) and the line's bus time (for a frame from the line, the end of its EOF; for a
frame onto the line, the end of its EOF there, from its transmit confirmation).
"""

from __future__ import annotations

import csv
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import can

from bench.bus.client.observers import Forwarding
from bench.errors import BenchError, ConfigError

if TYPE_CHECKING:
    from bench.bus.client.simcan import SimcanBus

ECHO_WINDOW_S = 1.0
READY_PREFIX = "hil-bench bridge: "  # (what its command prints once both buses are open)
Key = tuple[int, bool, bool, bytes]


def key_of(msg: can.Message) -> Key:
    return (msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, bytes(msg.data))


class Bridge:
    """``line`` (a simcan bus on a realtime kernel) joined to ``external`` (any python-can
    bus); ``filters`` (python-can filter dicts, None: all) choose the frames that cross, in
    both directions."""

    def __init__(self, line: can.BusABC, external: can.BusABC,
                 filters: list[dict[str, Any]] | None = None, log: IO[str] | None = None) -> None:
        self.line, self.external, self.filters = line, external, filters
        self.counts = {"to_external": 0, "to_line": 0, "echoes_dropped": 0, "filtered": 0,
                       "after_end": 0}
        self.error: BaseException | None = None
        self.stopped = threading.Event()
        self._sent: deque[tuple[float, Key]] = deque()  # to the external bus: echo candidates
        self._lock = threading.Lock()
        self._log = csv.writer(log) if log is not None else None
        if self._log is not None:
            self._log.writerow(["host_time_s", "bus_time_s", "direction", "id", "extended",
                                "remote", "dlc", "data"])
        self._notifiers: list[can.Notifier] = []

    def _crosses(self, msg: can.Message) -> bool:
        if msg.is_error_frame or msg.is_fd:
            return False
        if self.filters is None:
            return True
        return any(("extended" not in f or f["extended"] == msg.is_extended_id)
                   and (f["can_id"] ^ msg.arbitration_id) & f["can_mask"] == 0
                   for f in self.filters)

    def _write(self, bus_time_s: float | str, direction: str, msg: can.Message) -> None:
        if self._log is not None:
            with self._lock:
                self._log.writerow([f"{time.time():.6f}", bus_time_s if isinstance(
                    bus_time_s, str) else f"{bus_time_s:.9f}", direction,
                    f"{msg.arbitration_id:X}", int(msg.is_extended_id),
                    int(msg.is_remote_frame), msg.dlc, bytes(msg.data).hex()])

    def from_line(self, msg: can.Message) -> None:
        if not msg.is_rx:  # the confirmation of a frame the bridge put on the line
            self._write(msg.timestamp, "onto-line", msg)
            return
        if not self._crosses(msg):
            self.counts["filtered"] += 1
            return
        out = can.Message(arbitration_id=msg.arbitration_id, is_extended_id=msg.is_extended_id,
                          is_remote_frame=msg.is_remote_frame, dlc=msg.dlc, data=msg.data)
        with self._lock:
            self._sent.append((time.monotonic(), key_of(out)))
        self.external.send(out, timeout=1.0)
        self.counts["to_external"] += 1
        self._write(msg.timestamp, "to-external", msg)

    def _is_echo(self, msg: can.Message) -> bool:
        key, now = key_of(msg), time.monotonic()
        with self._lock:
            while self._sent and now - self._sent[0][0] > ECHO_WINDOW_S:
                self._sent.popleft()
            for i, (_, sent) in enumerate(self._sent):
                if sent == key:
                    del self._sent[i]
                    return True
        return False

    def from_external(self, msg: can.Message) -> None:
        if self._is_echo(msg):
            self.counts["echoes_dropped"] += 1
            return
        if not self._crosses(msg):
            self.counts["filtered"] += 1
            return
        try:
            self.line.send(can.Message(arbitration_id=msg.arbitration_id,
                                       is_extended_id=msg.is_extended_id,
                                       is_remote_frame=msg.is_remote_frame, dlc=msg.dlc,
                                       data=msg.data), timeout=1.0)
        except can.CanOperationError:
            if getattr(self.line, "ended", None):  # the line's run is over: nothing crosses
                self.counts["after_end"] += 1
                return
            raise
        self.counts["to_line"] += 1

    def fail(self, exc: BaseException) -> None:
        self.error = self.error or exc
        self.stopped.set()

    def start(self) -> None:
        for source, forward in ((self.line, self.from_line),
                                (self.external, self.from_external)):
            self._notifiers.append(can.Notifier(source, [Forwarding(forward, self.fail)], 0.05))

    def stop(self) -> None:
        """Stop both directions; the error of either, if one stopped it, raised here (as a
        :class:`~bench.errors.BenchError`)."""
        for notifier in self._notifiers:
            notifier.stop(1.0)
        self._notifiers = []
        if self.error is not None:
            raise BenchError(f"bridge stopped: {self.error}") from self.error

    def run(self, duration_s: float | None, should_stop: Callable[[], bool]) -> None:
        """Until the run on the line ends, ``duration_s`` of wall time, ``should_stop``, or
        an error (raised here, as a :class:`~bench.errors.BenchError`)."""
        self.start()
        end = None if duration_s is None else time.monotonic() + duration_s
        try:
            while not self.stopped.wait(0.05):
                if should_stop() or getattr(self.line, "ended", None) or (
                        end is not None and time.monotonic() >= end):
                    break
        finally:
            self.stop()


def parse_filter(text: str) -> dict[str, Any]:
    """``ID:MASK`` or ``ID:MASK:std|ext``, hexadecimal or decimal (0x prefix)."""
    parts = text.split(":")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        entry: dict[str, Any] = {"can_id": int(parts[0], 0), "can_mask": int(parts[1], 0)}
    except ValueError:
        raise ConfigError(f"--filter {text!r}: write ID:MASK or ID:MASK:std|ext, "
                          "e.g. 0x180:0x780") from None
    if len(parts) == 3:
        if parts[2] not in ("std", "ext"):
            raise ConfigError(f"--filter {text!r}: the third part is std or ext")
        entry["extended"] = parts[2] == "ext"
    return entry


def open_external(spec: str, kwargs: dict[str, Any]) -> can.BusABC:
    interface, sep, channel = spec.partition(":")
    if not sep or not interface or not channel:
        raise ConfigError(f"--to {spec!r}: give INTERFACE:CHANNEL, e.g. socketcan:vcan0")
    try:
        return can.Bus(interface=interface, channel=channel, **kwargs)
    except (can.CanError, ValueError, OSError, ImportError) as exc:
        raise ConfigError(f"cannot open python-can bus {spec!r}: {exc}") from exc


def log_file(path: Path | None) -> IO[str] | None:
    return None if path is None else path.open("w", newline="")


def open_line(line: str, socket: str | None) -> SimcanBus:
    """A kernel's line as the bridge's side of it: every frame, its own confirmations, bus
    timestamps (a crossing's log has both clocks), the run's end expected."""
    from bench.bus.client.simcan import SimcanBus

    return SimcanBus(line, socket=socket, name=f"bridge-{line}", receive_own_messages=True,
                     quiet_end=True, timestamps="bus")
