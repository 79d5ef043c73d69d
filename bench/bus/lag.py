"""Real-time delivery lag: wall time of delivery minus the frame's bus time.

A fixed histogram (1 us bins up to 100 ms, one overflow bin) keeps the cost per frame constant
and the memory bounded however long the run, and still gives exact-to-the-microsecond
percentiles.
"""

from __future__ import annotations

BIN_US = 1
BINS = 100_000


class LagHistogram:
    def __init__(self) -> None:
        self.counts = [0] * (BINS + 1)
        self.total = 0
        self.max_s = 0.0

    def add(self, lag_s: float) -> None:
        index = int(lag_s * 1e6 / BIN_US) if lag_s > 0 else 0
        self.counts[min(index, BINS)] += 1
        self.total += 1
        self.max_s = max(self.max_s, lag_s)

    def percentile(self, q: float) -> float:
        """Upper edge, in microseconds, of the bin holding the q-th percentile."""
        if not self.total:
            return 0.0
        rank = q / 100 * self.total
        seen = 0
        for index, count in enumerate(self.counts):
            seen += count
            if seen >= rank and count:
                return float((index + 1) * BIN_US)
        return float((BINS + 1) * BIN_US)

    def summary(self) -> dict[str, float]:
        return {
            "frames": float(self.total),
            "p50": self.percentile(50),
            "p99": self.percentile(99),
            "max": self.max_s * 1e6,
        }
