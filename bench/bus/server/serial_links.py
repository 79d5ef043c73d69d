"""Serial links (UART, 8N1) carried by the kernel, with byte timing at the link's baud rate.

Every endpoint on a link has its own transmit wire (full duplex): its bytes leave one after
the other, each taking 10 bit times (start, 8 data, stop bit), ``round(1e10 / baud)`` ns
(86,806 ns at 115200 baud), from when it was written or when the previous byte ended. A byte is
delivered to the link's other endpoints at the end of its stop bit, and confirmed to its sender
at the same moment (``FLAG_OWN``), which is how a UART's transmit FIFO level and the pyserial
handler's write credit are known. An endpoint opened with wake-on-rx (a C board's SCI, whose
main() may wait for a byte) is woken at each byte it receives; the others read theirs at their
next wake. Records: the link's index is ``SERIAL_BASE + n``; one byte a
record, in the first data byte.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable

from bench.bus import protocol as p
from bench.bus.config import SerialSpec
from bench.bus.protocol import SERIAL_BASE
from bench.bus.reports import SerialStats
from bench.bus.server.peer import Peer, Port
from bench.errors import ProtocolError

BITS_PER_BYTE = 10  # 8N1


class SerialLinks:
    def __init__(self, specs: list[SerialSpec]) -> None:
        self.specs = specs
        self.by_name = {spec.name: n for n, spec in enumerate(specs)}
        self.byte_ns = [(BITS_PER_BYTE * 10**9 + s.baud // 2) // s.baud for s in specs]
        self.endpoints: list[list[tuple[Peer, Port]]] = [[] for _ in specs]
        self.tx_free: dict[tuple[int, Peer], int] = {}
        # (end of stop bit, sender name, sender seq, link, sender, byte)
        self._due: list[tuple[int, str, int, int, Peer | None, int]] = []
        self.bytes_carried = [0] * len(specs)
        # faults (bench.bus.server.injection): windows in which bytes are lost, [start, end, every,
        # seen] per link; bytes injected from no endpoint
        self.drops: list[list[list[int]]] = [[] for _ in specs]
        self.bytes_lost = [0] * len(specs)
        self._injected = 0

    def open(self, peer: Peer, name: str, tx_queue: int,
             wake_on_rx: bool = False) -> tuple[int, int] | None:
        """Attach ``peer``; (record index, baud), or None if there is no such link."""
        n = self.by_name.get(name)
        if n is None:
            return None
        port = Port(SERIAL_BASE + n, wake_on_rx, tx_queue)
        peer.ports[SERIAL_BASE + n] = port
        self.endpoints[n].append((peer, port))
        return SERIAL_BASE + n, self.specs[n].baud

    def write(self, peer: Peer, port: Port, release: int, dlc: int, data: bytes) -> None:
        n = port.line - SERIAL_BASE
        if not 1 <= dlc <= 8:
            raise ProtocolError(f"a serial record carries 1..8 bytes, not {dlc}")
        for byte in data[:dlc]:
            port.in_flight += 1
            if port.in_flight > port.tx_queue:
                raise ProtocolError(f"more than {port.tx_queue} bytes in its transmit queue")
            start = max(release, self.tx_free.get((n, peer), 0))
            end = start + self.byte_ns[n]
            self.tx_free[(n, peer)] = end
            peer.seq += 1
            heapq.heappush(self._due, (end, peer.name, peer.seq, n, peer, byte))

    def late_release(self, peer: Peer, port: Port, asked: int, now: int, arrived: int) -> int:
        """Realtime: bytes written for ``asked`` came after it (their writer computed
        meanwhile). Each endpoint has its own wire, so they leave at their time if the first
        of them would still be on it at ``now`` (nothing has seen it yet), else from
        ``arrived``, when they reached the kernel."""
        n = port.line - SERIAL_BASE
        end = max(asked, self.tx_free.get((n, peer), 0)) + self.byte_ns[n]
        return asked if end > now else arrived

    def inject(self, name: str, t: int, data: bytes) -> None:
        """Bytes on link ``name`` from ``t`` on, at its baud, from no endpoint (garbage)."""
        n = self.by_name[name]
        for k, byte in enumerate(data):
            self._injected += 1
            heapq.heappush(self._due, (t + (k + 1) * self.byte_ns[n], "", self._injected, n,
                                       None, byte))

    def drop(self, name: str, start: int, end: int | None, every: int) -> None:
        """Lose every ``every``-th byte whose stop bit ends in [start, end)."""
        self.drops[self.by_name[name]].append([start, -1 if end is None else end, every, 0])

    def _lost(self, n: int, end: int) -> bool:
        for window in self.drops[n]:
            if window[0] <= end and (window[1] < 0 or end < window[1]):
                window[3] += 1
                if window[3] % window[2] == 0:
                    self.bytes_lost[n] += 1
                    return True
        return False

    def next_event(self) -> int | None:
        return self._due[0][0] if self._due else None

    def deliver_due(self, now: int, notify: Callable[[Peer, bytes], None],
                    wake: Callable[[Peer, int], None]) -> None:
        due = self._due
        while due and due[0][0] <= now:
            end, _, _, n, sender, byte = heapq.heappop(due)
            self.bytes_carried[n] += 1
            data = bytes((byte,))
            lost = bool(self.drops[n]) and self._lost(n, end)
            for peer, port in self.endpoints[n]:
                if peer.gone:
                    continue
                own = peer is sender
                if own:
                    port.in_flight -= 1
                elif lost:
                    continue  # its sender's wire carried it; nobody received it
                record = p.pack_record(SERIAL_BASE + n, end, 0, p.FLAG_OWN if own else 0, 1, data)
                notify(peer, record)
                if port.wake_on_rx and not own and peer.timed:
                    wake(peer, end)

    def forget(self, peer: Peer) -> None:
        for n, endpoints in enumerate(self.endpoints):
            self.endpoints[n] = [(q, port) for q, port in endpoints if q is not peer]

    def report(self) -> dict[str, SerialStats]:
        return {spec.name: {"baud": spec.baud, "bytes": self.bytes_carried[n],
                            **({"lost": self.bytes_lost[n]} if self.bytes_lost[n] else {})}
                for n, spec in enumerate(self.specs)}
