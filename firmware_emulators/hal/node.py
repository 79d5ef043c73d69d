"""What a board needs from the process it runs in: a clock with timers, CAN ports, serial
links and I/O signals. A kernel :class:`~bench.bus.client.participant.Participant` provides all of
it in either clock mode; :class:`~firmware_emulators.processes.realtime.WallClockNode` provides the
clock and
CAN ports on a real python-can bus."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class Node(Protocol):
    name: str
    now: int

    def call_at(self, when_ns: int, callback: Callable[[], None]) -> Any: ...

    def call_every(self, period_ns: int, callback: Callable[[], None],
                   first_ns: int | None = None) -> Any: ...

    def port(self, line: str, *, receive_own: bool = False, wake_on_rx: bool = False) -> Any: ...

    def serial(self, link: str) -> Any: ...

    def signal_in(self, name: str) -> Any: ...

    def signal_out(self, name: str) -> Any: ...
