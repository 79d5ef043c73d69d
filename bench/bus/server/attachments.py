"""Which participants' ports are on each line, and which of them may receive a frame.

``receivers`` leaves out the ports that filter everything out, so that delivering a frame
looks only at ports that could take it; it is rebuilt whenever a port opens, filters or leaves,
and handed to ``on_update`` (the kernel's native delivery, which compiles the filters).
"""

from __future__ import annotations

from collections.abc import Callable

from bench.bus import protocol as p
from bench.bus.server.peer import Peer, Port
from bench.errors import ProtocolError


class Attachments:
    def __init__(self, lines: int) -> None:
        self.attached: list[list[tuple[Peer, Port]]] = [[] for _ in range(lines)]
        self.receivers: list[list[tuple[Peer, Port]]] = [[] for _ in range(lines)]
        self.muted: set[tuple[int, int]] = set()  # (id(peer), line): attached, receiving none
        # told (line, attached, receivers) whenever a line's participants change
        self.on_update: Callable[[int, list[tuple[Peer, Port]], list[tuple[Peer, Port]]],
                                 None] | None = None

    def attach(self, peer: Peer, port: Port) -> None:
        peer.ports[port.line] = port
        self.attached[port.line].append((peer, port))
        self.update(port.line)

    def set_filters(self, port: Port, accept_all: bool, entries: memoryview,
                    listed: bool = False) -> None:
        """A FILTER packet's entries: receive filters, and wake filters (FILTER_WAKE set);
        ``listed`` (FILTER_WAKE_LISTED): with no wake filter no frame wakes it, not all."""
        if len(entries) % p.FILTER_ENTRY.size:
            raise ProtocolError("FILTER with a torn entry")
        parsed = [tuple(e) for e in p.FILTER_ENTRY.iter_unpack(entries)]
        receive = [(i, m, kind) for i, m, kind in parsed if not kind & p.FILTER_WAKE]
        wake = [(i, m, kind & ~p.FILTER_WAKE) for i, m, kind in parsed if kind & p.FILTER_WAKE]
        port.filters = None if accept_all else receive
        port.wake_filters = wake if listed else wake or None
        self.update(port.line)

    def detach(self, peer: Peer, line: int) -> None:
        self.attached[line] = [(q, port) for q, port in self.attached[line] if q is not peer]
        self.update(line)

    def mute(self, peer: Peer, line: int) -> None:
        """``peer`` stays on ``line`` (its controller acknowledges frames) but receives none
        (a stopped process: :mod:`bench.bus.server.injection`)."""
        self.muted.add((id(peer), line))
        self.update(line)

    def unmute(self, peer: Peer, line: int) -> None:
        self.muted.discard((id(peer), line))
        self.update(line)

    def update(self, line: int) -> None:
        muted = self.muted
        self.receivers[line] = [(q, port) for q, port in self.attached[line]
                                if port.filters != [] and (id(q), line) not in muted]
        if self.on_update is not None:
            self.on_update(line, self.attached[line], self.receivers[line])
