"""The kernel's view of one connection and of the participants on it.

A :class:`Connection` is one client socket. Most carry one participant; a process that hosts
several (packed boards) carries them all on one, each on a channel of its own, and every packet
either way is then a BUNDLE (:mod:`bench.bus.protocol`): what the kernel has for that process's
participants at one moment leaves as one packet, and their answers come back as one, so a
process costs one send and one wake per instant whatever it hosts.

Sends never block the kernel: a packet the socket cannot take now waits in ``outq`` and is
written when the socket is writable again, so a slow receiver costs memory (and, in virtual
time, pauses the clock; see the kernel) but never loses a frame.
"""

from __future__ import annotations

import socket
import struct
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from bench.bus import protocol as p
from bench.bus.faults import ErrorCounters

_PEERCRED = struct.Struct("3i")


@dataclass
class Port:
    """A participant's attachment to one line. Its filters (a frame is received if it matches
    one, an extended-only or standard-only entry only frames of its kind; a wake-on-receive
    port is woken only by frames matching a wake filter, when it has any) are applied by the
    native delivery (``bench/bus/server/_delivery.c``), which compiles them when they are set."""

    line: int
    wake_on_rx: bool
    tx_queue: int
    filters: list[tuple[int, int, int]] | None = None  # None: accept everything
    wake_filters: list[tuple[int, int, int]] | None = None  # None: every accepted frame wakes
    in_flight: int = 0
    errors: ErrorCounters = field(default_factory=ErrorCounters)  # fault confinement
    held: list[Any] = field(default_factory=list)  # frames kept back while bus-off
    counted_until: int = 0  # bus-off: recessive bits counted up to this bus time
    wake_on_tx: bool = False  # its frames' confirmations wake it, at their end
    self_ack: bool = False  # it acknowledges its own frames (FILTER_SELF_ACK)
    silent: bool = False  # it acknowledges no frame (FILTER_SILENT)
    one_shot: bool = False  # its frames get one attempt each (FILTER_ONE_SHOT)


@dataclass(eq=False)
class Connection:
    """One client socket: its queue of packets to write, and (shared) its channels."""

    sock: socket.socket
    backlog: set[Connection] | None = None  # the server's set of connections with queued packets
    outq: deque[bytes] = field(default_factory=deque)
    interest: int = 1  # selectors.EVENT_READ, plus EVENT_WRITE while outq is not empty
    broken: str | None = None  # why writing to it failed; the server reaps it
    pid: int = 0
    lagging: bool = False
    # virtual time, while more than the high water is queued for it: since when (wall clock)
    # it has taken nothing, and how much was queued then
    stuck_since: float | None = None
    stuck_depth: int = 0
    plain: Peer | None = None  # its one participant, once its first packet was not a BUNDLE
    channels: dict[int, Peer] | None = None  # shared (its first packet was): by channel
    dropped: set[int] = field(default_factory=set)  # shared: channels the kernel closed
    corked: list[bytes] = field(default_factory=list)  # shared: sub-packets not yet bundled
    corks: set[Connection] | None = None  # the server's set of shared ones with corked packets

    def __post_init__(self) -> None:
        try:
            creds = self.sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, _PEERCRED.size)
            self.pid = _PEERCRED.unpack(creds)[0]
        except OSError:
            self.pid = 0

    @property
    def label(self) -> str:
        names = ", ".join(f"'{peer.name}'" for peer in self.peers()) or "'?'"
        return f"{names} (pid {self.pid})" if self.pid else names

    def peers(self) -> list[Peer]:
        if self.plain is not None:
            return [self.plain]
        return list(self.channels.values()) if self.channels is not None else []

    def send(self, packet: bytes) -> None:
        """Queue ``packet``; write it now if nothing is queued before it."""
        if self.broken:
            return
        if not self.outq:
            try:
                self.sock.send(packet)
                return
            except BlockingIOError:
                if self.backlog is not None:
                    self.backlog.add(self)
            except OSError as exc:
                self._break(exc)
                return
        self.outq.append(packet)

    def queue(self, channel: int, packet: bytes) -> None:
        """Shared: ``packet`` for the participant on ``channel``, bundled at :meth:`uncork`."""
        self.corked.append(p.BUNDLE_ENTRY.pack(channel, len(packet)) + packet)
        if self.corks is not None:
            self.corks.add(self)

    def uncork(self) -> None:
        """Send what is queued for the channels as few BUNDLE packets as fit."""
        corked, self.corked = self.corked, []
        for body in p.bundles(corked):
            self.send(bytes((p.BUNDLE,)) + body)

    def flush(self) -> bool:
        """Write queued packets until the socket is full; True when nothing is left."""
        while self.outq and not self.broken:
            try:
                self.sock.send(self.outq[0])
            except BlockingIOError:
                return False
            except OSError as exc:
                self._break(exc)
                return True
            self.outq.popleft()
        return True

    def _break(self, exc: OSError) -> None:
        self.broken = f"connection lost ({exc.strerror or exc})"
        self.outq.clear()
        if self.backlog is not None:
            self.backlog.add(self)  # the server looks at this set every loop


@dataclass(eq=False)
class Peer:
    """One participant: its name, ports, clock state and the records pending for it."""

    conn: Connection
    channel: int | None = None  # on a shared connection: its channel
    name: str = "?"
    timed: bool = False
    lookahead: bool = False  # timed: takes a horizon with each wake (server/lookahead.py)
    greeted: bool = False
    joined: bool = False  # timed: has yielded at least once
    awaiting: bool = False  # timed: woken, its yield not yet read
    rx_wake: int | None = None  # real time: a frame that was to wake it came while it was busy
    lag_reported: bool = False  # real time: its LAG_REPORT is in
    next_wake: int | None = None
    woken_wall: float = 0.0
    woken_at: int = 0  # the bus time of its last wake
    ports: dict[int, Port] = field(default_factory=dict)
    pending: list[bytes] = field(default_factory=list)
    seq: int = 0
    pid: int = 0
    wake_token: int = -1
    gone: bool = False
    # AHEAD: its signal values hold from at least this long after each wake (lookahead.py);
    # lead_enforced is the kernel's check of it, from its first yield on (virtual time)
    publish_lead: int = 0
    lead_enforced: int = 0

    def __post_init__(self) -> None:
        self.pid = self.conn.pid

    @property
    def label(self) -> str:
        return f"'{self.name}' (pid {self.pid})" if self.pid else f"'{self.name}'"

    def send(self, packet: bytes) -> None:
        """Queue ``packet`` for this participant: on its own socket, or on its channel."""
        if self.channel is None:
            self.conn.send(packet)
        else:
            self.conn.queue(self.channel, packet)

    def take_pending(self) -> list[bytes]:
        records, self.pending = self.pending, []
        return records

    def wake(self, now: int) -> None:
        """Tell a timed participant that bus time is ``now``, with the frames due by then."""
        records = self.take_pending()
        split = max(0, len(records) - p.MAX_RECORDS_PER_PACKET)
        for body in p.chunks(records[:split]):  # a long backlog goes ahead as DELIVER packets
            self.send(bytes((p.DELIVER,)) + body)
        self.send(p.timed_packet(p.ADVANCE, now, b"".join(records[split:])))
        self.awaiting = True
        self.woken_wall = time.monotonic()
        self.woken_at = now

    def deliver_pending(self) -> None:
        """Send what is pending now (observers, or a timed peer's overflowing backlog)."""
        if self.pending:
            for body in p.chunks(self.take_pending()):
                self.send(bytes((p.DELIVER,)) + body)
