"""The verdict of a system's limits and the real-time conditions a run's verdict carries:
which clock judges which limit, the lag and the slowest steps as the kernel measured them, the
lines on python-can buses, the scheduling granted."""

from __future__ import annotations

import math
from types import SimpleNamespace

from bench.systems.model import Limit
from bench.systems.report import (
    HOSTED,
    LAG,
    STEPS,
    add_realtime_conditions,
    host_timed,
    judge_realtime_lag,
    system_verdict,
)
from bench.verdict import Verdict

REPORT = {"lines": {"a": {"load_percent": 12.0, "messages": {"M": {"period_mean_ms": 10.2}}}},
          "boards": {"B": {"cpu_load_percent": 40.0}}}


def verdict_of(*limits: Limit, clock: str = "virtual") -> Verdict:
    system = SimpleNamespace(name="s", duration_s=1.0, limits=limits)
    return system_verdict(system, REPORT, clock)


def test_each_limit_is_judged_in_its_own_clock_and_shown_in_the_other() -> None:
    limits = (Limit("period_mean_ms", "a", "M", low=9.9, high=10.1, clock="virtual"),
              Limit("period_mean_ms", "a", "M", low=9.5, high=10.5, clock="realtime"),
              Limit("cpu_load_percent", board="B", high=50.0))
    virtual = verdict_of(*limits)
    assert [m.passed for m in virtual.measurements] == [False, None, True]
    assert virtual.measurements[1].note == ("a real-time limit, 9.5 .. 10.5, not judged in a "
                                            "virtual run")
    realtime = verdict_of(*limits, clock="realtime")
    assert [m.passed for m in realtime.measurements] == [None, True, True]
    assert realtime.measurements[0].note.startswith("a virtual-time limit, 9.9 .. 10.1")
    assert [m.unit for m in virtual.measurements] == ["ms", "ms", "%"]
    assert virtual.measurements[0].value == 10.2 and virtual.measurements[2].value == 40.0


KERNEL = {
    "delivery_lag_us": {"p50": 9999.0, "p99": 900.0, "max": 19999.0, "frames": 500},
    "participant_steps_us": {"fast": {"p99": 50.0, "max": 80.0},
                             "slow": {"p99": 3000.0, "max": 4999.0},
                             "mid": {"p99": 400.0, "max": 1500.0},
                             "also mid": {"p99": 400.0, "max": 9999.0},
                             "least": {"p99": 10.0, "max": 20.0}},
    "lines": {"a": {"timing": "wire"}, "b": {"timing": "host", "bus": "udp_multicast:x"}},
}


def test_the_real_time_rows_are_the_kernels_figures_in_milliseconds() -> None:
    verdict = Verdict("s", {})
    add_realtime_conditions(verdict, KERNEL, "realtime")
    lag, steps, hosted = verdict.get(LAG), verdict.get(STEPS), verdict.get(HOSTED)
    assert (lag.value, lag.unit) == (0.9, "ms")
    assert lag.note == "p50 10.00 ms, max 20.00 ms, 500 frames"
    assert steps.value == 3.0  # the slowest participant's p99
    # the three slowest, slowest first (a tie in order of name)
    assert steps.note.endswith("slow 3.00 ms (max 5.00), also mid 0.40 ms (max 10.00), mid "
                               "0.40 ms (max 1.50)")
    assert hosted.value == 1 and hosted.note == "b=udp_multicast:x"
    assert host_timed(KERNEL) and not host_timed({"lines": {"a": {"timing": "wire"}}})


def test_a_virtual_run_carries_no_real_time_rows() -> None:
    verdict = Verdict("s", {})
    add_realtime_conditions(verdict, {**KERNEL, "lines": {}}, "virtual")
    assert verdict.measurements == []


def test_a_run_only_on_python_can_buses_is_not_judged_on_a_lag_it_cannot_measure() -> None:
    hosted = Verdict("s", {})
    hosted.add(HOSTED, 1, "")
    judge_realtime_lag(hosted, 4.0, 0.25)
    assert [m.name for m in hosted.measurements] == [HOSTED]
    measured = Verdict("s", {})
    measured.add(HOSTED, 1, "")
    measured.add(LAG, 2.0, "ms")
    judge_realtime_lag(measured, 4.0, 0.25)  # a simulated line beside it: judged
    assert measured.get(LAG).high == 1.0 and measured.get(LAG).passed is False
    neither = Verdict("s", {})
    judge_realtime_lag(neither, 4.0, 0.25)
    assert math.isnan(neither.get(LAG).value)
