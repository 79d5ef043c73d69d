"""The kernel's delivery-lag histogram: exact to the microsecond where a run keeps up, and
still telling how far a run that falls behind is (seconds), in bounded memory."""

from __future__ import annotations

from bench.bus.lag import LagHistogram


def test_percentiles_are_exact_to_the_microsecond_below_100_ms() -> None:
    lag = LagHistogram()
    for us in range(1, 1001):  # 1 .. 1000 us
        lag.add(us / 1e6 - 0.5e-6)
    assert lag.percentile(50) == 500.0 and lag.percentile(99) == 990.0
    assert lag.summary()["frames"] == 1000


def test_a_run_that_falls_behind_reports_seconds_not_a_ceiling() -> None:
    lag = LagHistogram()
    for _ in range(100):
        lag.add(0.0001995)  # most frames on time: 199.5 us, in the bin that ends at 200
    for seconds in (1.5, 2.5, 3.5):
        lag.add(seconds)
    assert lag.percentile(50) == 200.0
    assert lag.percentile(99) == 2_501_000.0  # the 2.5 s frame, to the millisecond
    assert lag.summary()["max"] == 3.5e6


def test_beyond_100_s_is_one_overflow_bin_and_negative_lag_counts_as_none() -> None:
    lag = LagHistogram()
    lag.add(-0.001)  # a frame stamped a hair ahead of the clock it is measured by
    lag.add(500.0)
    assert lag.percentile(1) == 1.0 and lag.percentile(100) == 100_001_000.0
