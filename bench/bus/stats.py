"""Per-line traffic statistics, kept by the kernel as frames complete.

Bus load counts a frame's bits plus its 3-bit intermission as occupied time: no other frame can
start during the intermission, so a saturated line reads 100 %. Loads over sliding windows come
from 10 ms buckets of occupied time (a frame is split across bucket edges), so the peak over any
grid-aligned 100 ms or 1 s window is exact to the nanosecond.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

BUCKET_NS = 10_000_000
WINDOWS_NS = {"100ms": 100_000_000, "1s": 1_000_000_000}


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
        self._buckets: list[int] = []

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
        buckets = self._buckets
        while start < end:
            index = start // BUCKET_NS
            edge = min(end, (index + 1) * BUCKET_NS)
            if index >= len(buckets):
                buckets.extend([0] * (index + 1 - len(buckets)))
            buckets[index] += edge - start
            start = edge

    def peak_window_load(self, window_ns: int, elapsed_ns: int) -> float:
        """Highest load over any window of ``window_ns`` aligned to the bucket grid."""
        per_window = window_ns // BUCKET_NS
        usable = min(len(self._buckets), elapsed_ns // BUCKET_NS)
        if usable < per_window:
            return self.occupied_ns / elapsed_ns if elapsed_ns else 0.0
        import numpy as np  # here, not at the top: every board process imports this module

        sums = np.convolve(np.asarray(self._buckets[:usable]), np.ones(per_window), "valid")
        return float(sums.max() / window_ns)

    def report(self, elapsed_ns: int) -> dict[str, Any]:
        load = self.occupied_ns / elapsed_ns if elapsed_ns else 0.0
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
