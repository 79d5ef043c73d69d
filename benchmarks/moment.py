"""The machine's moment, measured in the benchmark's own run: a fixed pure-Python loop.

The machine is shared, and the same code measures 20-50 % slower at busy moments: a benchmark
prints this figure beside its results, so that a figure from a slow moment is read as one
(about 0.21-0.23 s at a quiet moment of the project's 2-core machine)."""

from __future__ import annotations

import time


def reference_loop_s() -> float:
    """A fixed pure-Python loop: the machine's moment, in seconds."""
    start = time.perf_counter()
    total = 0
    for i in range(3_000_000):
        total += i * i % 7
    return time.perf_counter() - start
