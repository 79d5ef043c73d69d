"""I/O signals: named physical values (volts, degrees, switch states, motor commands) that
participants publish and others sample, on the kernel's clock.

A value is published with a bus time from which it holds (now, or later: a plant that computes
its state one step ahead publishes it for the instant it is valid). At that instant, before
anybody is woken, it is delivered to every subscriber, so a board sampling at ``t`` sees the
value published for ``t``; a value published *at the current instant* reaches subscribers at
their next wake. Several updates for the same instant are delivered in the order (bus time,
publisher name, publisher's sequence): deterministic. Subscribers hold the last value
(sample-and-hold); there is no interpolation.

Records reuse the frame layout on the pseudo line ``SIGNAL_LINE``: the ID field is the
signal's index, the data field the value as a little-endian float64.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable

from bench.bus import protocol as p
from bench.bus.server.peer import Peer
from bench.errors import ProtocolError

VALUE = p.SIGNAL_VALUE


class SignalBoard:
    def __init__(self, notify: Callable[[Peer, bytes], None]) -> None:
        self.notify = notify
        self.index: dict[str, int] = {}
        self.names: list[str] = []
        self.subscribers: list[list[Peer]] = []
        self.publishers: list[set[Peer]] = []
        self._due: list[tuple[int, str, int, int, bytes]] = []  # time, name, seq, index, data
        self.published = 0

    def open(self, peer: Peer, name: str, subscribe: bool, publish: bool) -> int:
        index = self.index.get(name)
        if index is None:
            index = self.index[name] = len(self.names)
            self.names.append(name)
            self.subscribers.append([])
            self.publishers.append(set())
        if subscribe and peer not in self.subscribers[index]:
            self.subscribers[index].append(peer)
        if publish:
            self.publishers[index].add(peer)
        return index

    def publish(self, peer: Peer, index: int, at: int, data: bytes) -> None:
        if not 0 <= index < len(self.names) or peer not in self.publishers[index]:
            raise ProtocolError(f"publishes signal index {index}, which it has not opened")
        peer.seq += 1
        heapq.heappush(self._due, (at, peer.name, peer.seq, index, bytes(data)))

    def next_event(self) -> int | None:
        return self._due[0][0] if self._due else None

    def deliver_due(self, now: int) -> None:
        due = self._due
        while due and due[0][0] <= now:
            at, _, _, index, data = heapq.heappop(due)
            self.published += 1
            record = p.pack_record(p.SIGNAL_LINE, at, index, 0, 8, data)
            for peer in self.subscribers[index]:
                if not peer.gone:
                    self.notify(peer, record)

    def forget(self, peer: Peer) -> None:
        for subscribers in self.subscribers:
            if peer in subscribers:
                subscribers.remove(peer)
        for publishers in self.publishers:
            publishers.discard(peer)
