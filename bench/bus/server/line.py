"""One CAN line: pending frames, bitwise arbitration and the wire occupancy they cause.

The line is a pure, clock-free state machine driven by the kernel: ``submit`` frames with a
release time, ask ``next_event`` when something can happen, then at that instant call
``complete`` (the frame on the wire reached its EOF) and, once every participant due at the
instant has spoken, ``arbitrate`` (the line is idle: the pending frame with the lowest
arbitration key starts its SOF). Ties between identical keys, which a real bus would turn into
a collision, go to the sender whose name sorts first, then to the earlier submission.
"""

from __future__ import annotations

import heapq
from typing import Any

from bench.bus.reports import LineReport
from bench.bus.server.stats import LineStats
from bench.bus.wire import INTERMISSION_BITS, arbitration_key, raw_frame_bits
from bench.units import NS_PER_S


class Frame:
    """A frame accepted by the kernel, from submission to the end of its EOF."""

    __slots__ = (
        "bits",
        "can_id",
        "data",
        "dlc",
        "end",
        "error",
        "extended",
        "flags",
        "key",
        "port",
        "release",
        "remote",
        "sender",
        "sender_name",
        "seq",
        "start",
    )

    def __init__(
        self,
        can_id: int,
        flags: int,
        dlc: int,
        data: bytes,
        extended: bool,
        remote: bool,
        release: int,
        sender: Any,
        sender_name: str,
        seq: int,
    ) -> None:
        self.can_id = can_id
        self.flags = flags
        self.dlc = dlc
        self.data = data
        self.extended = extended
        self.remote = remote
        self.release = release
        self.sender = sender
        self.sender_name = sender_name
        self.seq = seq
        self.key = arbitration_key(can_id, extended, remote)
        self.bits = raw_frame_bits(can_id, extended, remote, dlc, data)
        self.start = -1
        self.end = -1
        self.port: Any = None  # the sender's kernel port (error counters, bus-off hold)
        self.error: int | None = None  # set when the frame is destroyed: ERROR_ACK / ERROR_BIT


class CanLine:
    """A named CAN line at a fixed bitrate (see the module docstring for the protocol)."""

    def __init__(self, name: str, bitrate: int, index: int) -> None:
        self.name = name
        self.bitrate = bitrate
        self.index = index
        self.intermission_ns = self.bits_to_ns(INTERMISSION_BITS)
        self.stats = LineStats()
        self.current: Frame | None = None
        self.idle_at = 0
        self._ready: list[tuple[int, str, int, Frame]] = []
        self._future: list[tuple[int, str, int, Frame]] = []
        self.accepted = 0  # frames submitted: each ends on the wire or is still queued

    def bits_to_ns(self, bits: int) -> int:
        return (bits * NS_PER_S + self.bitrate // 2) // self.bitrate

    @property
    def pending(self) -> int:
        return len(self._ready) + len(self._future)

    def submit(self, frame: Frame) -> None:
        self.accepted += 1
        heapq.heappush(self._future, (frame.release, frame.sender_name, frame.seq, frame))

    def next_event(self) -> int | None:
        """Bus time of the next thing this line can do, or None when it has nothing to do."""
        if self.current is not None:
            return self.current.end
        if self._ready:
            return self.idle_at
        if self._future:
            return max(self.idle_at, self._future[0][0])
        return None

    def complete(self, now: int) -> Frame | None:
        """The frame whose EOF ends at ``now``, now taken off the wire."""
        frame = self.current
        if frame is None or frame.end != now:
            return None
        self.current = None
        self.idle_at = now + self.intermission_ns
        if frame.error is None:
            self.stats.record(
                frame.sender_name, frame.can_id, frame.bits, frame.release, frame.start, now,
                self.idle_at,
            )
        else:
            self.stats.record_error(frame.start, self.idle_at)
        return frame

    def retry(self, frame: Frame, at: int) -> None:
        """Queue ``frame`` again after an error, to compete from ``at`` (its release stays)."""
        frame.error = None
        heapq.heappush(self._future, (at, frame.sender_name, frame.seq, frame))

    def take_back(self, sender: Any, can_id: int, extended: bool) -> list[Frame]:
        """Remove ``sender``'s frames of ``can_id`` that have not started; return them."""
        taken: list[Frame] = []
        for heap in (self._future, self._ready):
            keep = [entry for entry in heap if not (
                entry[3].sender is sender and entry[3].can_id == can_id
                and entry[3].extended == extended)]
            if len(keep) != len(heap):
                taken += [entry[3] for entry in heap if entry not in keep]
                heap[:] = keep
                heapq.heapify(heap)
        self.accepted -= len(taken)  # taken back: as if never handed over
        return taken

    def submit_late(self, frames: list[Frame], now: int, arrived: int) -> Frame | None:
        """Realtime: ``frames`` (one step's, released at or before ``now``) came after the
        instant of their release: their sender computed meanwhile. If the line has done
        nothing since (idle, nothing queued, idle before their first release) and the one that
        would have won then would still be on the wire at ``now``, they are queued at their
        own releases and it starts at its release, as in virtual time: nothing that happened
        since depends on them. Otherwise they compete from ``arrived``, the bus time they
        reached the kernel. The frame started, if one was."""
        first = min(frame.release for frame in frames)
        winner = min((f for f in frames if f.release == first), key=lambda f: f.key)
        if (self.current is not None or self._ready or self._future or self.idle_at > first
                or (winner.port is not None and winner.port.errors.tec > 255)
                or first + self.bits_to_ns(winner.bits) <= now):
            for frame in frames:
                frame.release = arrived
                self.submit(frame)
            return None
        for frame in frames:
            self.submit(frame)
        return self.arbitrate(first)

    def arbitrate(self, now: int) -> Frame | None:
        """If the line is idle at ``now``, start the winning pending frame and return it."""
        if self.current is not None or now < self.idle_at:
            return None
        future, ready = self._future, self._ready
        while future and future[0][0] <= now:
            _, name, seq, frame = heapq.heappop(future)
            heapq.heappush(ready, (frame.key, name, seq, frame))
        while ready and ready[0][3].port is not None and ready[0][3].port.errors.tec > 255:
            frame = heapq.heappop(ready)[3]
            frame.port.held.append(frame)  # a bus-off node does not transmit
        if not ready:
            return None
        frame = heapq.heappop(ready)[3]
        frame.start = now
        frame.end = now + self.bits_to_ns(frame.bits)
        self.current = frame
        return frame

    def report(self, elapsed_ns: int, held: int = 0) -> LineReport:
        """``held``: frames of bus-off nodes kept back from this line. Every frame accepted
        was transmitted, or is still queued, on the wire, or held at the end: none vanishes."""
        on_wire = int(self.current is not None)  # (one to be destroyed is retried)
        return {"bitrate": self.bitrate, "pending": self.pending, "accepted": self.accepted,
                "queued_at_end": self.pending + on_wire + held,
                **self.stats.report(elapsed_ns)}
