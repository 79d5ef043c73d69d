"""The verdict of a system's limits and the real-time conditions a run's verdict carries:
which clock judges which limit, the lag as the receivers measured it, the slowest steps and the
wakes they missed, the lines on python-can buses, the scheduling granted."""

from __future__ import annotations

import math
from types import SimpleNamespace

from bench.systems.model import Limit
from bench.systems.report import (
    HOSTED,
    LAG,
    LINE_LAG,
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


def lag(p50: float, p99: float, most: float, frames: float) -> dict[str, float]:
    return {"p50": p50, "p99": p99, "max": most, "frames": frames}


KERNEL = {
    "delivery_lag_us": lag(50.0, 1006.0, 400.0, 900),
    "receiver_lag_us": {"rx": {"a": lag(9999.0, 900.0, 19999.0, 500),
                               "c": lag(100.0, 300.0, 800.0, 200)},
                        "other": {"a": lag(10.0, 200.0, 300.0, 500),
                                  "c": lag(100.0, 700.0, 900.0, 200)},
                        "deaf": {"a": lag(0.0, 0.0, 0.0, 0)}},  # read nothing: not counted
    "participant_steps_us": {"fast": {"p99": 50.0, "max": 80.0, "overruns": 0},
                             "slow": {"p99": 3006.0, "max": 4999.0, "overruns": 7},
                             "mid": {"p99": 400.0, "max": 1500.0, "overruns": 1},
                             "also mid": {"p99": 400.0, "max": 9999.0, "overruns": 0},
                             "least": {"p99": 10.0, "max": 20.0, "overruns": 0}},
    "lines": {"a": {"timing": "wire"}, "b": {"timing": "host", "bus": "udp_multicast:x"}},
}


def test_the_real_time_rows_are_the_receivers_figures_in_milliseconds() -> None:
    verdict = Verdict("s", {})
    add_realtime_conditions(verdict, KERNEL, "realtime")
    lag_row, steps, hosted = verdict.get(LAG), verdict.get(STEPS), verdict.get(HOSTED)
    assert (lag_row.value, lag_row.unit) == (0.9, "ms")  # the worst receiver's p99, any line
    assert lag_row.note == ("worst receiver rx on a: p50 10.00 ms, max 20.00 ms, 500 frames; "
                            "the kernel handed them on with p99 1.01 ms")
    # per line, its worst receiver
    assert verdict.get(LINE_LAG.format("a")).value == 0.9
    assert verdict.get(LINE_LAG.format("c")).value == 0.7
    assert verdict.get(LINE_LAG.format("c")).note.startswith("worst receiver other on c:")
    assert steps.value == 3.006  # the slowest participant's p99
    assert "(8 missed in all)" in steps.note
    # the three slowest, slowest first (a tie in order of name)
    assert steps.note.endswith("slow 3.01 ms (max 5.00, 7 missed), also mid 0.40 ms (max "
                               "10.00, 0 missed), mid 0.40 ms (max 1.50, 1 missed)")
    assert hosted.value == 1 and hosted.note == "b=udp_multicast:x"
    assert host_timed(KERNEL) and not host_timed({"lines": {"a": {"timing": "wire"}}})


def test_each_lines_lag_is_judged_beside_the_worst() -> None:
    verdict = Verdict("s", {})
    add_realtime_conditions(verdict, KERNEL, "realtime")
    judge_realtime_lag(verdict, 4.0, 0.2)  # 0.8 ms
    judged = {m.name: m.passed for m in verdict.measurements if m.high is not None}
    assert judged == {LAG: False, LINE_LAG.format("a"): False, LINE_LAG.format("c"): True}


def test_one_line_has_no_row_of_its_own_and_observers_alone_give_the_kernels_figure() -> None:
    one = Verdict("s", {})
    add_realtime_conditions(one, {"receiver_lag_us": {"rx": {"a": lag(1.0, 2.0, 3.0, 4)}}},
                            "realtime")
    assert [m.name for m in one.measurements] == [LAG]
    observers = Verdict("s", {})
    add_realtime_conditions(observers, {"delivery_lag_us": lag(1006.0, 120.0, 2006.0, 900)},
                            "realtime")
    assert observers.get(LAG).value == 0.12
    assert observers.get(LAG).note == ("as the kernel handed them on (no timed receiver): p50 "
                                       "1.01 ms, max 2.01 ms, 900 frames")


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
