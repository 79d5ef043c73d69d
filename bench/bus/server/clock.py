"""Bus time, where it sits on the wall clock, and who holds it.

:class:`BusClock` is the kernel's clock: an integer number of nanoseconds that only the kernel
moves, and in ``realtime`` mode the wall time ``t0`` of bus time 0. :class:`Roster` is the set of
timed participants: bus time is held until the expected number has joined, and every instant
waits for those it woke (``awaiting``) to yield.
"""

from __future__ import annotations

import time

from bench.bus.server.peer import Peer
from bench.units import NS_PER_S


class BusClock:
    def __init__(self, realtime: bool) -> None:
        self.realtime = realtime
        self.now = 0
        self.t0 = self.wall_start = time.monotonic()  # wall time of bus time 0
        self.cpu_start = time.process_time()
        self.ended: str | None = None  # why the run ended, once it has

    def start(self) -> None:
        """Bus time starts running against the wall clock here (every participant is in)."""
        self.wall_start = time.monotonic()
        self.t0 = self.wall_start - self.now / NS_PER_S
        self.cpu_start = time.process_time()

    def wall_of(self, t: int) -> float:
        return self.t0 + t / NS_PER_S

    def release_time(self, arrival: float | None, held: bool) -> int:
        """The bus time an untimed frame is released at: now, or in realtime the wall clock
        when its packet reached the kernel's socket (not when the kernel got round to reading
        it: a frame that was waiting while the kernel slept towards an instant competes in
        that instant's arbitration, as in a controller's queue)."""
        if self.realtime and not held:
            wall = arrival if arrival is not None else time.monotonic()
            return max(self.now, int((wall - self.t0) * NS_PER_S))
        return self.now


class Roster:
    def __init__(self, expected: int) -> None:
        self.timed: list[Peer] = []
        self.expected = expected
        self.awaiting = 0  # woken participants that have not yielded yet
        self.joined = 0  # timed participants past their first yield
        self.held = expected > 0  # bus time waits for the expected participants

    def greet(self, peer: Peer) -> None:
        """A timed participant holds the clock until its first yield."""
        self.timed.append(peer)
        self.awaiting += 1
        peer.awaiting = True
        peer.woken_wall = time.monotonic()

    def yielded(self, peer: Peer) -> bool:
        """``peer`` yielded; True when that was the first yield that completes the expected
        set (bus time starts now)."""
        peer.awaiting = False
        self.awaiting -= 1
        if peer.joined:
            return False
        peer.joined = True
        self.joined += 1
        if self.held and self.joined >= self.expected:
            self.held = False
            return True
        return False

    def forget(self, peer: Peer) -> None:
        if peer not in self.timed:
            return
        self.timed.remove(peer)
        if peer.awaiting:
            self.awaiting -= 1
        if peer.joined:
            self.joined -= 1

    def overdue(self, watchdog_s: float) -> list[Peer]:
        """Woken participants that have not yielded within ``watchdog_s`` of wall time."""
        now = time.monotonic()
        return [peer for peer in self.timed
                if peer.awaiting and now - peer.woken_wall > watchdog_s]
