"""``simcan`` with ``timed=True``: a python-can program as a timed participant of the kernel.

``can.Bus(interface="simcan", channel="transp", timed=True)`` joins the kernel as a board does:
bus time waits for the program. It stands still while the program computes and passes only
while the program waits in ``recv(timeout)``, whose timeout is in bus seconds; every frame it
sends enters arbitration at the bus time it was sent, however long the computation before took
in wall time. A controller written against plain python-can (``recv``, ``send``,
``send_periodic``, message timestamps) therefore runs deterministically in virtual time, the
same file that runs in real time on ``udp_multicast``, SocketCAN or a USB adapter.

The price of determinism: every frame the program accepts wakes it (so filter what it does not
need: the filters are applied in the kernel). A program that acts only once a known frame has
come (a controller waiting for the last sensor frame of its cycle) can say which frames wake it
with ``wake_on`` (IDs, comma-separated in a string, or python-can filter dicts): the frames it
accepts before them are handed over with them, in order and with their own timestamps, so it
computes exactly what it would have computed woken by each, for a fraction of the wakes. In
virtual time a program that never calls
``recv`` holds the whole network, as a board whose ISR never returns would. When the run ends,
``recv`` and ``send`` raise :class:`can.CanOperationError` saying why; ``ended`` holds the reason.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

import can
from can.typechecking import CanFilters

from bench.bus.client.participant import Participant, Timer
from bench.bus.client.simcan_state import ActiveOnly
from bench.errors import BenchError, ConfigError, KernelStopped, TxQueueFullError
from bench.units import NS_PER_S


def wake_filters(wake_on: str | Sequence[Any] | None) -> list[dict[str, Any]] | None:
    """``"0x115,0x116"``, ``[0x115]`` or python-can filter dicts, as filter dicts."""
    if wake_on is None:
        return None
    items = [s.strip() for s in wake_on.split(",") if s.strip()] if isinstance(
        wake_on, str) else list(wake_on)
    out = []
    for item in items:
        if isinstance(item, dict):
            out.append(dict(item))
            continue
        try:
            can_id = int(item, 0) if isinstance(item, str) else int(item)
        except (TypeError, ValueError):
            raise ConfigError(f"simcan: wake_on {item!r} is not a CAN ID") from None
        if not 0 <= can_id < 1 << 29:
            raise ConfigError(f"simcan: wake_on {item!r} is not a CAN ID")
        out.append({"can_id": can_id, "can_mask": 0x1FFFFFFF if can_id > 0x7FF else 0x7FF})
    if not out:
        raise ConfigError("simcan: wake_on names no frame; leave it out to wake on every frame")
    return out


class TimedSimcanBus(ActiveOnly):
    """A python-can bus whose program is a timed participant on one kernel line."""

    def __init__(self, channel: str, can_filters: CanFilters | None = None,
                 receive_own_messages: bool = False, socket: str | None = None,
                 name: str | None = None, wake_on: str | Sequence[Any] | None = None,
                 **kwargs: Any) -> None:
        self._wake = wake_filters(wake_on)
        self._node = Participant(name or f"simcan-timed-{os.getpid()}", socket)
        try:
            self._port = self._node.port(channel, receive_own=receive_own_messages,
                                         wake_on_rx=True)
        except BaseException:
            self._node.close()
            raise
        self.channel = channel
        self.channel_info = (f"simcan line {channel} ({self._port.line.bitrate} bit/s), timed "
                             f"participant {self._node.name}")
        self.ended: str | None = None
        super().__init__(channel, can_filters=can_filters, **kwargs)

    @property
    def bus_time_s(self) -> float:
        """The current bus time: the program's own clock."""
        return self._node.now / NS_PER_S

    def _apply_filters(self, filters: CanFilters | None) -> None:
        self._port.set_filters(None if filters is None else [dict(f) for f in filters],
                               self._wake)

    def _wait(self, until_ns: int | None) -> None:
        """Yield to the kernel until a frame or ``until_ns``; the run's end becomes
        ``can.CanOperationError``."""
        if self.ended is not None:
            raise can.CanOperationError(f"simcan line {self.channel}: {self.ended}")
        try:
            self._node.step(wake_at=until_ns)
        except KernelStopped as stop:
            self.ended = str(stop)
            raise can.CanOperationError(f"simcan line {self.channel}: {self.ended}") from None
        except BenchError as exc:
            raise can.CanOperationError(f"simcan line {self.channel}: {exc}") from exc

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """The next frame, or None once ``timeout`` bus seconds passed without one
        (python-can's own ``recv`` would count the timeout in wall time)."""
        msg, _ = self._recv_internal(timeout)
        return msg

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        inbox = self._port.inbox
        deadline = None if timeout is None else self._node.now + round(timeout * NS_PER_S)
        while not inbox:
            if deadline is not None and self._node.now >= deadline:
                return None, True
            self._wait(deadline)
        return inbox.popleft(), True

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """At the current bus time; a full transmit queue waits for a slot, up to ``timeout``
        bus seconds (None: as long as it takes), then raises
        :class:`~bench.errors.TxQueueFullError`."""
        if self.ended is not None:
            raise can.CanOperationError(f"simcan line {self.channel}: {self.ended}")
        deadline = None if timeout is None else self._node.now + round(timeout * NS_PER_S)
        while self._port.tx_free == 0:
            if deadline is not None and self._node.now >= deadline:
                raise TxQueueFullError(f"simcan line {self.channel}: all "
                                       f"{self._port.line.tx_queue} transmit slots are busy")
            self._wait(deadline)
        self._port.send(msg)

    def _send_periodic_internal(self, msgs: Sequence[can.Message] | can.Message, period: float,
                                duration: float | None = None, autostart: bool = True,
                                modifier_callback: Callable[[can.Message], None] | None = None,
                                ) -> can.broadcastmanager.CyclicSendTaskABC:
        task = BusTimeCyclicTask(self, msgs, period, duration, modifier_callback)
        if autostart:
            task.start()
        return task

    def call_every(self, period_ns: int, callback: Callable[[], None]) -> Timer:
        return self._node.call_every(period_ns, callback, first_ns=self._node.now)

    def shutdown(self) -> None:
        super().shutdown()
        self._node.close()


class BusTimeCyclicTask(can.broadcastmanager.RestartableCyclicTaskABC):
    """``send_periodic`` in bus time: a timer of the participant, fired while the program
    waits in ``recv`` (python-can's own tasks would send from a thread in wall time)."""

    def __init__(self, bus: TimedSimcanBus, messages: Sequence[can.Message] | can.Message,
                 period: float, duration: float | None,
                 modifier_callback: Callable[[can.Message], None] | None) -> None:
        super().__init__(messages, period)
        self._bus, self._duration, self._modify = bus, duration, modifier_callback
        self._timer: Timer | None = None
        self._index = 0
        self._until_s: float | None = None

    def start(self) -> None:
        self.stop()
        if self._duration is not None:
            self._until_s = self._bus.bus_time_s + self._duration
        self._timer = self._bus.call_every(round(self.period * NS_PER_S), self._send)

    def stop(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def _send(self) -> None:
        if self._until_s is not None and self._bus.bus_time_s >= self._until_s:
            self.stop()
            return
        msg = self.messages[self._index]
        self._index = (self._index + 1) % len(self.messages)
        if self._modify is not None:
            self._modify(msg)
        self._bus.send(msg, timeout=0.0)  # never wait inside a timer: a full queue raises
