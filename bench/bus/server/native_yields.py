"""Virtual time: the plain case of the participants' yields, taken by the native core.

Most of what reaches the kernel in a run is YIELD packets, one per participant woken, and the
Python per packet (unbundling, the checks, the records, the next wake) was most of the
kernel's remaining cost (docs/performance.md). ``Delivery.yields`` (``_yields.c``) takes, in a
packet or a BUNDLE, each YIELD of a greeted, woken, timed participant whose next wake is after
the current bus time: its plain frames in C, any other record through :meth:`accept_rest`
(the rules of ``Requests.accept_frames``), then ``Requests.finish_yield``. It stops at the
first entry that is anything else and returns its offset; the multiplexer reads the rest as
before. Real time stays Python: its lateness is measured per packet.
"""

from __future__ import annotations

import logging
import struct
from collections.abc import Callable

from bench.bus import protocol as p
from bench.bus.server._core import Delivery
from bench.bus.server.clock import BusClock
from bench.bus.server.peer import Connection, Peer
from bench.bus.server.requests import Requests
from bench.errors import ProtocolError

Drop = Callable[[Peer, str, int], None]


class NativeYields:
    def __init__(self, delivery: Delivery, requests: Requests, clock: BusClock,
                 drop: Drop) -> None:
        self.delivery, self.requests, self.clock, self.drop = delivery, requests, clock, drop

    def take(self, conn: Connection, data: bytes) -> int:
        """The offset in ``data`` from which the multiplexer reads it (its length: none)."""
        return self.delivery.yields(conn.channels, conn.dropped, conn.plain, data,
                                    self.clock.now, self.accept_rest,
                                    self.requests.finish_yield, p.NO_WAKE, p.YIELD, p.BUNDLE)

    def accept_rest(self, peer: Peer, body: bytes, offset: int) -> bool:
        """The records from ``offset`` on, as a YIELD's are taken; False if one was a protocol
        error, which drops ``peer`` as the multiplexer would."""
        try:
            self.requests.accept_frames(peer, memoryview(body), offset)
        except (ProtocolError, struct.error) as exc:
            self.drop(peer, f"protocol error: {exc}", logging.ERROR)
            return False
        return True
