"""Per-line traffic statistics, kept by the kernel as frames complete.

Bus load counts a frame's bits plus its 3-bit intermission as occupied time: no other frame can
start during the intermission, so a saturated line reads 100 %. Loads over sliding windows come
from 10 ms buckets of occupied time (a frame is split across bucket edges), so the peak over any
grid-aligned 100 ms or 1 s window is exact to the nanosecond. The peaks are kept as the run goes
(a bucket is final once a frame starts after it: frames start in order on a line), over the last
window's buckets only, so a long run's statistics take the same memory as a short one's.
"""

from __future__ import annotations

from collections import Counter, deque

from bench.bus.reports import TrafficStats
from bench.units import NS_PER_S

BUCKET_NS = 10_000_000
WINDOWS_NS = {"100ms": 100_000_000, "1s": NS_PER_S}


class LineStats:
    """Counters for one CAN line; :meth:`report` turns them into plain numbers."""

    def __init__(self) -> None:
        self.frames = 0
        self.error_frames = 0  # frames destroyed by an error (and retransmitted)
        self.bits = 0
        self.occupied_ns = 0
        self.per_sender: Counter[str] = Counter()
        self.max_queue_delay_ns: dict[int, int] = {}
        self.max_response_ns: dict[int, int] = {}
        self._last = (0, 0)  # the latest frame's (start, end of the line's hold), ns
        self._open: dict[int, int] = {}  # bucket index -> occupied ns, not final yet
        self._final = 0  # buckets below this index are final
        self._peaks = {ns: _WindowPeak(ns // BUCKET_NS) for ns in WINDOWS_NS.values()}

    def record(
        self, sender: str, can_id: int, bits: int, release: int, start: int, end: int, busy: int
    ) -> None:
        """A frame released at ``release`` ran from ``start`` to EOF at ``end``; the line was
        held until ``busy`` (the end of the intermission)."""
        self.frames += 1
        self.bits += bits
        self.occupied_ns += busy - start
        self.per_sender[sender] += 1
        delay = start - release
        if delay > self.max_queue_delay_ns.get(can_id, -1):
            self.max_queue_delay_ns[can_id] = delay
        response = end - release  # release to end of EOF, as the receivers see it
        if response > self.max_response_ns.get(can_id, -1):
            self.max_response_ns[can_id] = response
        self._add_occupancy(start, busy)

    def record_error(self, start: int, busy: int) -> None:
        """A frame destroyed by an error held the line from ``start`` to ``busy``."""
        self.error_frames += 1
        self.occupied_ns += busy - start
        self._add_occupancy(start, busy)

    def _add_occupancy(self, start: int, end: int) -> None:
        self._last = (start, end)
        self._finish(start // BUCKET_NS)  # nothing starts before ``start`` any more
        while start < end:
            index = start // BUCKET_NS
            edge = min(end, (index + 1) * BUCKET_NS)
            self._open[index] = self._open.get(index, 0) + edge - start
            start = edge

    def _finish(self, below: int) -> None:
        """Buckets below ``below`` are final: into every window's running peak."""
        while self._final < below:
            value = self._open.pop(self._final, 0)
            for peak in self._peaks.values():
                peak.add(value)
            self._final += 1

    def peak_window_load(self, window_ns: int, elapsed_ns: int) -> float:
        """Highest load over any window of ``window_ns`` aligned to the bucket grid, among the
        buckets of ``elapsed_ns`` (the ones not final yet counted as they stand)."""
        peak = self._peaks[window_ns]
        usable = elapsed_ns // BUCKET_NS
        if usable < peak.size:
            return self.occupied_until(elapsed_ns) / elapsed_ns if elapsed_ns else 0.0
        tail = [self._open.get(k, 0) for k in range(self._final, usable)]
        return peak.best_with(tail, usable - self._final) / window_ns

    def occupied_until(self, elapsed_ns: int) -> int:
        """Occupied time within the first ``elapsed_ns``: the latest frame's intermission (or
        its end) may run past the run's end, and a saturated line must read 100 %, not 100.1."""
        start, end = self._last
        return self.occupied_ns - max(0, end - max(start, elapsed_ns))

    def report(self, elapsed_ns: int) -> TrafficStats:
        load = self.occupied_until(elapsed_ns) / elapsed_ns if elapsed_ns else 0.0
        return {
            "frames": self.frames,
            "error_frames": self.error_frames,
            "bits": self.bits,
            "load": load,
            "peak_load": {
                name: self.peak_window_load(ns, elapsed_ns) for name, ns in WINDOWS_NS.items()
            },
            "per_sender": dict(sorted(self.per_sender.items())),
            "max_queue_delay_us": {
                f"0x{k:X}": v / 1000 for k, v in sorted(self.max_queue_delay_ns.items())
            },
            "max_response_us": {
                f"0x{k:X}": v / 1000 for k, v in sorted(self.max_response_ns.items())
            },
        }


class _WindowPeak:
    """The largest sum of ``size`` consecutive buckets so far, from the last ``size`` only."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.last: deque[int] = deque(maxlen=size)
        self.total = 0
        self.best = 0
        self.full = False

    def add(self, value: int) -> None:
        if len(self.last) == self.size:
            self.total -= self.last[0]
        self.last.append(value)
        self.total += value
        if len(self.last) == self.size:
            self.full = True
            self.best = max(self.best, self.total)

    def best_with(self, tail: list[int], count: int) -> int:
        """The peak if ``tail`` (the buckets after the final ones, ``count`` of them to use)
        were final too, without making them so."""
        window = deque(self.last, maxlen=self.size)
        total, best = self.total, self.best if self.full else 0
        for value in tail[:count]:
            if len(window) == self.size:
                total -= window[0]
            window.append(value)
            total += value
            if len(window) == self.size:
                best = max(best, total)
        return best
