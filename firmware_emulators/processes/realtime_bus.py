"""CAN ports on python-can buses for boards in real time, one bus per channel per process.

A board on the real-time board runner (:mod:`firmware_emulators.processes.realtime`) reaches a line
through a python-can bus (``socketcan:vcan0``, ``udp_multicast:239.74.0.1``, a PCAN channel).
Boards packed into one process share that bus: one socket, one stream of received frames for
all of them, instead of one per board. What a shared socket does not do, the
:class:`Channel` does: a frame one board sends reaches the others of its process as the wire
would carry it to them (a socket does not hear its own frames), stamped with the same wall
clock. Each port keeps its own filters and transmit queue, as each board's controller does.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from typing import Any

import can

from bench.bus import protocol as p
from bench.errors import ConfigError, TxQueueFullError


class BusPort:
    """A board's CAN port on a :class:`Channel`, with the interface of a participant's port."""

    def __init__(self, node: Any, name: str, channel: Channel) -> None:
        self.node, self.name, self.channel = node, name, channel  # node: its board's clock
        self.on_record: Callable[[p.Record], None] | None = None
        self.filters: list[dict[str, Any]] | None = None
        self.tx_queue = 64
        self.pending: list[tuple[int, int, int, bytes, bool]] = []  # release, seq, id, data, ext
        self._seq = itertools.count()

    @property
    def bus(self) -> can.BusABC:
        return self.channel.bus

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

    def abort_frames(self, can_id: int, extended: bool = False,
                     at_ns: int | None = None) -> None:
        """A transmit request reset: the frames of ``can_id`` not yet handed to the bus are
        taken back, each confirmed as aborted (as the kernel does)."""
        at = self.node.now if at_ns is None else at_ns
        taken = [f for f in self.pending if f[2] == can_id and f[4] == extended]
        self.pending = [f for f in self.pending if not (f[2] == can_id and f[4] == extended)]
        heapq.heapify(self.pending)
        flags = p.FLAG_OWN | p.FLAG_ABORT | (p.FLAG_EXTENDED if extended else 0)
        for _, _, _, data, _ in taken:
            self._deliver((0, at, can_id, flags, len(data), data.ljust(8, b"\x00")))

    def flush_due(self, now: int) -> None:
        while self.pending and self.pending[0][0] <= now:
            _, _, can_id, data, extended = heapq.heappop(self.pending)
            msg = can.Message(arbitration_id=can_id, is_extended_id=extended, data=data)
            self.channel.send(self, msg, now)
            self._deliver((0, now, can_id, (p.FLAG_EXTENDED if extended else 0) | p.FLAG_OWN,
                           len(data), data.ljust(8, b"\x00")))

    def receive(self, msg: can.Message, now: int) -> None:
        if msg.is_error_frame or msg.is_remote_frame or msg.is_fd or not self._accepts(msg):
            return
        flags = p.FLAG_EXTENDED if msg.is_extended_id else 0
        self._deliver((0, now, msg.arbitration_id, flags, msg.dlc,
                       bytes(msg.data).ljust(8, b"\x00")))

    def _deliver(self, record: p.Record) -> None:
        if self.on_record is not None:
            self.on_record(record)


class Channel:
    """One python-can bus and the ports of this process's boards on it."""

    def __init__(self, bus: can.BusABC) -> None:
        self.bus = bus
        self.ports: list[BusPort] = []

    def send(self, sender: BusPort, msg: can.Message, now: int) -> None:
        self.bus.send(msg)
        for port in self.ports:  # the other boards of this process hear it, as on the wire
            if port is not sender:
                port.receive(msg, now)

    def poll(self, now: int) -> None:
        while (msg := self.bus.recv(0)) is not None:
            for port in self.ports:
                port.receive(msg, now)


class SharedBuses:
    """The python-can buses of one process, opened once per ``INTERFACE:CHANNEL``."""

    def __init__(self) -> None:
        self.channels: dict[str, Channel] = {}

    def port(self, node: Any, line: str) -> BusPort:
        channel = self.channels.get(line)
        if channel is None:
            channel = self.channels[line] = Channel(open_bus(line))
        port = BusPort(node, line, channel)
        channel.ports.append(port)
        return port

    def detach(self, port: BusPort) -> None:
        """A board that left (its firmware raised): its port hears and sends nothing more."""
        port.pending.clear()
        if port in port.channel.ports:
            port.channel.ports.remove(port)

    def poll(self, now: int) -> None:
        for channel in self.channels.values():
            channel.poll(now)

    def close(self) -> None:
        for channel in self.channels.values():
            channel.bus.shutdown()
        self.channels.clear()


def open_bus(line: str) -> can.BusABC:
    """``INTERFACE:CHANNEL`` opened through python-can, or one clear error."""
    interface, sep, channel = line.partition(":")
    if not sep or not interface or not channel:
        raise ConfigError(f"--can {line!r}: give INTERFACE:CHANNEL, e.g. socketcan:vcan0")
    try:
        return can.Bus(interface=interface, channel=channel)
    except (can.CanError, ValueError, OSError) as exc:
        raise ConfigError(f"cannot open python-can bus {line!r}: {exc}") from exc
