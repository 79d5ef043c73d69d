"""Listeners on every line of a run's kernel: an untimed simcan client per line and one
python-can Notifier, so a recorder or a monitor sees every frame at its bus time without
holding bus time back. Attach before bus time starts; detach after the run ended."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import can


class LineObservers:
    def __init__(self, lines: Sequence[str], listeners: Sequence[can.Listener],
                 name: str = "observer") -> None:
        self.lines, self.listeners, self.name = list(lines), list(listeners), name
        self._buses: list[can.BusABC] = []
        self._notifier: can.Notifier | None = None

    def attach(self, socket: Path) -> None:
        for line in self.lines:
            self._buses.append(can.Bus(interface="simcan", channel=line, socket=str(socket),
                                       quiet_end=True, name=f"{self.name}-{line}"))
        self._notifier = can.Notifier(self._buses, self.listeners, timeout=0.1)

    def detach(self) -> None:
        if self._notifier is not None:
            self._notifier.stop(timeout=5)
            self._notifier = None
        for bus in self._buses:
            bus.shutdown()
        self._buses = []
