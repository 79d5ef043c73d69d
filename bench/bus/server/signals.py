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

A plant publishes tens of thousands of values per bus second, so publishing and delivering
are C (``bench/bus/server/_signals.c``, which also takes a participant's signal records as it
takes its frames); opening a signal and forgetting a participant are here.
"""

from __future__ import annotations

from bench.bus import protocol as p
from bench.bus.server._core import Signals
from bench.bus.server.peer import Peer
from bench.errors import ProtocolError

VALUE = p.SIGNAL_VALUE


class SignalBoard(Signals):
    """``SignalBoard(undelivered, signal_line)``: the kernel's signals; a record for an
    observer is queued on it and the observer put in ``undelivered``, as the kernel's notify
    does."""

    __slots__ = ("index", "sources")

    def __init__(self, undelivered: set[Peer], signal_line: int) -> None:
        self.index: dict[str, int] = {}
        # each subscriber's publishers: of the signals it subscribes to (server/lookahead.py)
        self.sources: dict[Peer, set[Peer]] = {}

    def open(self, peer: Peer, name: str, subscribe: bool, publish: bool) -> int:
        index = self.index.get(name)
        if index is None:
            index = self.index[name] = len(self.names)
            self.names.append(name)
            self.subscribers.append([])
            self.publishers.append(set())
        if subscribe and peer not in self.subscribers[index]:
            self.subscribers[index].append(peer)
            self.sources.setdefault(peer, set()).update(self.publishers[index])
        if publish:
            self.publishers[index].add(peer)
            for subscriber in self.subscribers[index]:
                self.sources.setdefault(subscriber, set()).add(peer)
        return index

    def publish_or_refuse(self, peer: Peer, index: int, at: int, data: bytes) -> None:
        if not self.publish(peer, index, at, data):
            raise ProtocolError(f"publishes signal index {index}, which it has not opened")

    def forget(self, peer: Peer) -> None:
        self.sources.pop(peer, None)
        for sources in self.sources.values():
            sources.discard(peer)
        for subscribers in self.subscribers:
            if peer in subscribers:
                subscribers.remove(peer)
        for publishers in self.publishers:
            publishers.discard(peer)
