"""A board on a real python-can bus (``--can A=socketcan:vcan0``), paced by the wall clock.

:class:`WallClockNode` gives a board what a kernel participant gives it — bus time in
nanoseconds, timers, CAN ports — but the time is ``time.monotonic()`` since start and the ports
are python-can buses of any interface, so the emulated node is a real socket on that bus and
real tools and adapters see it. Frames an ISR outputs are sent when the wall clock reaches the
end of the ISR; the transmit confirmation is the moment the interface accepted the frame.
Timing here is only as good as the operating system's scheduling: check it statistically.
Error counters are not known through python-can; the controller stays error-active unless the
interface raises. Serial links need the kernel and are refused clearly. With ``--socket`` (a
system's line moved to a python-can bus, ``hil-bench run --bus``) the plant's signals come from
a realtime kernel (:mod:`firmware_emulators.kernel_signals`) and its bus time is the node's
clock. Without one there is no plant: an input the firmware binds is held at the value
``--param signal.NAME=VALUE`` gives it (a bench-top fixture: a voltage on the pin), or refused
clearly if none is given; what the firmware drives on its outputs goes nowhere (it is kept as
the last value written).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable
from typing import Any

import can

from bench.bus import protocol as p
from bench.errors import ConfigError, TxQueueFullError
from firmware_emulators.kernel_signals import KernelSignals

NS = 1_000_000_000


class BusPort:
    """A CAN port on a python-can bus, with the interface of a participant's port."""

    def __init__(self, node: WallClockNode, name: str, bus: can.BusABC) -> None:
        self.node, self.name, self.bus = node, name, bus
        self.on_record: Callable[[p.Record], None] | None = None
        self.filters: list[dict[str, Any]] | None = None
        self.tx_queue = 64
        self.pending: list[tuple[int, int, int, bytes, bool]] = []  # release, seq, id, data, ext
        self._seq = itertools.count()

    @property
    def in_flight(self) -> int:
        return len(self.pending)

    @property
    def tx_free(self) -> int:
        return self.tx_queue - len(self.pending)

    def set_filters(self, filters: list[dict[str, Any]] | None) -> None:
        """python-can filter semantics; ``[]`` accepts nothing (applied as frames arrive)."""
        self.filters = filters

    def _accepts(self, msg: can.Message) -> bool:
        if self.filters is None:
            return True
        return any(
            ("extended" not in f or f["extended"] == msg.is_extended_id)
            and (f["can_id"] ^ msg.arbitration_id) & f["can_mask"] == 0
            for f in self.filters
        )

    def send_frame(self, can_id: int, data: bytes, extended: bool = False,
                   at_ns: int | None = None) -> None:
        if len(self.pending) >= self.tx_queue:
            raise TxQueueFullError(f"{self.node.name}: transmit queue on {self.name} is full")
        release = self.node.now if at_ns is None else at_ns
        heapq.heappush(self.pending, (release, next(self._seq), can_id, bytes(data), extended))

    def flush_due(self, now: int) -> None:
        while self.pending and self.pending[0][0] <= now:
            _, _, can_id, data, extended = heapq.heappop(self.pending)
            self.bus.send(can.Message(arbitration_id=can_id, is_extended_id=extended, data=data))
            self._deliver((0, now, can_id, (p.FLAG_EXTENDED if extended else 0) | p.FLAG_OWN,
                           len(data), data.ljust(8, b"\x00")))

    def poll(self, now: int) -> None:
        while (msg := self.bus.recv(0)) is not None:
            if msg.is_error_frame or msg.is_remote_frame or msg.is_fd or not self._accepts(msg):
                continue
            flags = p.FLAG_EXTENDED if msg.is_extended_id else 0
            self._deliver((0, now, msg.arbitration_id, flags, msg.dlc,
                           bytes(msg.data).ljust(8, b"\x00")))

    def _deliver(self, record: p.Record) -> None:
        if self.on_record is not None:
            self.on_record(record)


class HeldSignal:
    """A plant signal off the kernel: an input held at a fixed value, or an output that goes
    nowhere (the shape of a participant's signal for the board's pins)."""

    def __init__(self, name: str, value: float | None = None) -> None:
        self.name, self.value = name, value
        self.updates, self.updated_ns = 0, 0

    def publish(self, value: float, at_ns: int | None = None) -> None:
        self.value = float(value)
        self.updates += 1


class WallClockNode:
    """Timers and CAN ports for a board outside the kernel (see the module docstring)."""

    def __init__(self, name: str, held: dict[str, float] | None = None,
                 signals: KernelSignals | None = None) -> None:
        self.name = name
        self.held = dict(held or {})
        self.signals = signals  # the plant's signals from a realtime kernel, if there is one
        self.started = time.monotonic()
        self.now = 0
        self.ports: list[BusPort] = []
        self._timers: list[tuple[int, int, Callable[[], None], int | None]] = []
        self._order = itertools.count()

    def _wall_ns(self) -> int:
        return int((time.monotonic() - self.started) * NS)

    def port(self, line: str, *, receive_own: bool = False, wake_on_rx: bool = False) -> BusPort:
        interface, sep, channel = line.partition(":")
        if not sep or not interface or not channel:
            raise ConfigError(f"--can {line!r}: give INTERFACE:CHANNEL, e.g. socketcan:vcan0")
        try:
            bus = can.Bus(interface=interface, channel=channel)
        except (can.CanError, ValueError, OSError) as exc:
            raise ConfigError(f"cannot open python-can bus {line!r}: {exc}") from exc
        port = BusPort(self, line, bus)
        self.ports.append(port)
        return port

    def serial(self, link: str) -> Any:
        raise ConfigError(f"serial link {link!r}: serial links are carried by the kernel only")

    def signal_in(self, name: str) -> Any:
        if name in self.held:
            return HeldSignal(name, self.held[name])
        if self.signals is not None:
            return self.signals.signal_in(name)
        raise ConfigError(f"signal {name!r}: off the kernel there is no plant; hold the "
                          f"input at a value with --param signal.{name}=VALUE")

    def signal_out(self, name: str) -> Any:
        return HeldSignal(name) if self.signals is None else self.signals.signal_out(name)

    def start_with_kernel(self) -> None:
        """Take the kernel's bus time as this node's clock, once it has started."""
        if self.signals is not None:
            self.started = self.signals.wait_for_start()
            self.signals.wait_for_inputs()
            self.now = self._wall_ns()

    def call_at(self, when_ns: int, callback: Callable[[], None]) -> None:
        heapq.heappush(self._timers, (max(when_ns, self.now), next(self._order), callback, None))

    def call_every(self, period_ns: int, callback: Callable[[], None],
                   first_ns: int | None = None) -> None:
        first = self.now + period_ns if first_ns is None else first_ns
        heapq.heappush(self._timers, (first, next(self._order), callback, period_ns))

    def run(self, duration_s: float | None = None, should_stop: Callable[[], bool] = bool
            ) -> None:
        """Serve timers, transmissions and receptions until ``duration_s`` or ``should_stop``.

        The run is the half-open interval [0, duration_s): a timer due at the end itself does not
        fire, however late the last wake comes, so a periodic task runs a fixed number of times.
        """
        end = None if duration_s is None else int(duration_s * NS)
        signals = self.signals
        while not should_stop() and (end is None or self.now < end):
            if signals is not None:
                signals.poll()
                if signals.ended is not None:
                    return
            deadlines = [self._timers[0][0]] if self._timers else []
            deadlines += [port.pending[0][0] for port in self.ports if port.pending]
            target = min(deadlines + ([end] if end is not None else []), default=None)
            wait = 0.001 if target is None else max(0.0, (target - self._wall_ns()) / NS)
            time.sleep(min(wait, 0.001))  # receive polling granularity: 1 ms at most
            self.now = self._wall_ns()
            for port in self.ports:
                port.poll(self.now)
                # frames released before now go out before any ISR that is due: after a stall
                # an ISR must find its mailbox confirmed, as the wire would have done long ago
                port.flush_due(self.now)
            while self._timers and self._timers[0][0] <= self.now and (
                    end is None or self._timers[0][0] < end):
                when, _, callback, period = heapq.heappop(self._timers)
                if period is not None:
                    when += period
                    while when <= self.now:  # periods the wall clock already passed are lost
                        when += period
                    heapq.heappush(self._timers, (when, next(self._order), callback, period))
                callback()
            for port in self.ports:
                port.flush_due(self._wall_ns())

    def close(self) -> None:
        for port in self.ports:
            port.bus.shutdown()
        if self.signals is not None:
            self.signals.close()
