"""Real-time delivery lag: wall time of delivery minus the frame's bus time.

Fixed histograms keep the cost per frame constant and the memory bounded however long the run:
1 us bins up to 100 ms (exact-to-the-microsecond percentiles where a run keeps up), then 1 ms
bins up to 100 s (a run that falls behind still reports how far), then one overflow bin.
"""

from __future__ import annotations

BIN_US = 1
BINS = 100_000  # fine bins: 1 us each, up to 100 ms
COARSE_US = 1_000
COARSE_BINS = 100_000  # then 1 ms each, up to 100 s


class LagHistogram:
    def __init__(self) -> None:
        self.counts = [0] * BINS
        self.coarse = [0] * (COARSE_BINS + 1)
        self.total = 0
        self.max_s = 0.0

    def add(self, lag_s: float) -> None:
        lag_us = lag_s * 1e6 if lag_s > 0 else 0.0
        index = int(lag_us / BIN_US)
        if index < BINS:
            self.counts[index] += 1
        else:
            self.coarse[min(int(lag_us / COARSE_US), COARSE_BINS)] += 1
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
        for index, count in enumerate(self.coarse):
            seen += count
            if seen >= rank and count:
                return float((index + 1) * COARSE_US)
        return float((COARSE_BINS + 1) * COARSE_US)

    def summary(self) -> dict[str, float]:
        return {
            "frames": float(self.total),
            "p50": self.percentile(50),
            "p99": self.percentile(99),
            "max": self.max_s * 1e6,
        }
