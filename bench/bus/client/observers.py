"""Listeners on every line of a run's kernel: an untimed simcan client per line and one
python-can Notifier, so a recorder, a monitor or a logger sees every frame at its bus time
without holding bus time back. Attach before bus time starts; detach after the run ended:
what the clients received and the Notifier had not handed over yet is handed over then."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import can

log = logging.getLogger(__name__)
DRAIN_S = 30.0  # the most a detach waits for a line's last frames (a stalled kernel's)
Listener = can.Listener | Callable[[can.Message], Any]


class Forwarding(can.Listener):
    """Each frame a Notifier hands over goes to ``forward``, its thread's error to ``failed``:
    a listener that fails says so instead of its thread ending in silence."""

    def __init__(self, forward: Callable[[can.Message], None],
                 failed: Callable[[BaseException], None]) -> None:
        self.forward, self.failed = forward, failed

    def on_message_received(self, msg: can.Message) -> None:
        self.forward(msg)

    def on_error(self, exc: Exception) -> None:
        self.failed(exc)


class LineObservers:
    def __init__(self, lines: Sequence[str], listeners: Sequence[Listener],
                 name: str = "observer") -> None:
        self.lines, self.listeners, self.name = list(lines), list(listeners), name
        self._buses: list[can.BusABC] = []
        self._notifier: can.Notifier | None = None

    def attach(self, socket: Path | str | None) -> None:
        """``socket`` None: the kernel at ``$HIL_BENCH_SOCKET`` or the per-user default."""
        for line in self.lines:
            self._buses.append(can.Bus(interface="simcan", channel=line,
                                       socket=None if socket is None else str(socket),
                                       quiet_end=True, name=f"{self.name}-{line}",
                                       timestamps="bus"))  # recordings are in bus time
        self._notifier = can.Notifier(self._buses, self.listeners, timeout=0.1)

    @property
    def ended(self) -> bool:
        """The run is over on every line (all its frames have been received)."""
        return bool(self._buses) and all(getattr(bus, "ended", None) for bus in self._buses)

    def detach(self, timeout_s: float = DRAIN_S) -> None:
        """Hand over every frame the run sent: those the Notifier had not, and those still in
        the socket (a listener slower than the run lags behind it; the kernel ends without
        waiting), up to each line's end or ``timeout_s`` (0: only what was received, for a
        recorder that leaves a run that goes on). A run's line that sends no end in time is
        given up, said in the log."""
        if self._notifier is not None:
            self._notifier.stop(timeout=5)
            self._notifier = None
        deadline = time.monotonic() + timeout_s
        for bus in self._buses:
            while True:
                done = bool(getattr(bus, "ended", True)) or time.monotonic() >= deadline
                msg = bus.recv(0) if done else bus.recv(0.05)  # recv(0) reads no more
                if msg is None:
                    if done:
                        break
                    continue
                for listener in self.listeners:
                    listener(msg)
            if timeout_s > 0 and not getattr(bus, "ended", True):
                log.warning("observer of line %s: no end of the run within %g s; frames "
                            "after this are not handed over", bus.channel_info, timeout_s)
            bus.shutdown()
        self._buses = []
