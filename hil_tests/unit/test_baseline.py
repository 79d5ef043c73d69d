"""A baseline comparison misses nothing: a field gone or new is a difference, results are
compared within 1 %, and only the fields a log cannot hold may be absent from a log's report."""

from __future__ import annotations

import math

import pytest

from bench.timing.baseline import LOG_CANNOT_HOLD, compare

BASE = {"lines": {"a": {"frames": 10, "messages": {"M": {"count": 5,
                                                          "worst_response_us": 100.0}}}},
        "results": {"weight the wearer bears": 3.75, "peak": 16.0}}


def test_a_field_gone_or_new_is_a_difference() -> None:
    new = {"lines": {"a": {"frames": 10, "messages": {"M": {"count": 5}}}, "b": {}},
           "results": dict(BASE["results"])}
    fields = {d.field: d for d in compare(new, BASE)}
    assert set(fields) == {"lines.a.messages.M.worst_response_us", "lines.b"}
    assert fields["lines.b"].baseline == "(missing)"


def test_results_are_compared_within_one_percent() -> None:
    weaker = {**BASE, "results": {"weight the wearer bears": 7.76, "peak": 16.1}}
    assert [d.field for d in compare(weaker, BASE)] == ["results.weight the wearer bears"]


def test_a_log_may_lack_only_what_a_log_cannot_hold() -> None:
    log_report = {"lines": {"a": {"frames": 10, "messages": {"M": {"count": 5}}}}}
    assert compare(log_report, BASE, may_lack=LOG_CANNOT_HOLD) == []
    no_line = {"lines": {}}
    assert [d.field for d in compare(no_line, BASE, may_lack=LOG_CANNOT_HOLD)] == ["lines.a"]


def test_one_differing_field_is_named_and_results_just_past_one_percent_are_too() -> None:
    one = {**BASE, "lines": {"a": {"frames": 11, "messages": {"M": {"count": 5,
                                                                    "worst_response_us": 100.0}}}}}
    assert [d.field for d in compare(one, BASE)] == ["lines.a.frames"]
    edge = {**BASE, "results": {"weight the wearer bears": 3.75, "peak": 16.17}}  # 1.06 %
    assert [d.field for d in compare(edge, BASE)] == ["results.peak"]
    within = {**BASE, "results": {"weight the wearer bears": 3.75, "peak": 16.15}}  # 0.94 %
    assert compare(within, BASE) == []


def test_the_plugins_baseline_check_fails_on_a_single_difference(tmp_path) -> None:
    import pytest

    from bench.pytest_plugin import check_baseline
    from bench.timing.baseline import save

    path = tmp_path / "base.json"
    save(path, BASE)
    check_baseline(path, BASE, update=False)  # the same: passes
    one = {**BASE, "results": {"weight the wearer bears": 3.75, "peak": 17.0}}
    with pytest.raises(pytest.fail.Exception, match=r"results\.peak"):
        check_baseline(path, one, update=False)


def test_a_field_the_report_lacks_reads_as_nan_and_fails_its_limit() -> None:
    from bench.systems.model import Limit
    from bench.systems.report import system_verdict

    report = {"lines": {"a": {"load_percent": 0.0, "messages": {}}}, "boards": {}}
    assert Limit("load_percent", line="a").read(report) == 0.0
    missing = Limit("frames", line="a", high=10.0)
    assert math.isnan(missing.read(report))  # not 0.0, which would pass
    system = type("S", (), {"name": "s", "duration_s": 1.0, "limits": (missing,)})()
    assert not system_verdict(system, report).passed


# The stated tolerances (docs/testing.md, bench/timing/baseline.py), written out here so that a
# change to one of them is a change to this test too: absolute, in each field's unit.
EXACT_TOLERANCES = {"load_percent": 0.05, "period_mean_ms": 1e-4, "period_min_ms": 0.02,
                    "period_max_ms": 0.02, "jitter_p99_us": 20.0, "worst_response_us": 20.0,
                    "wcrt_bound_us": 0.001, "p50_ms": 0.02, "p99_ms": 0.02, "max_ms": 0.02,
                    "cpu_load_percent": 0.01}


def nested(field: str, value: float) -> dict:
    return {"lines": {"a": {"messages": {"M": {field: value}}}}}


@pytest.mark.parametrize(("field", "tolerance"), sorted(EXACT_TOLERANCES.items()))
def test_each_field_is_compared_within_its_tolerance_and_not_beyond(field: str,
                                                                   tolerance: float) -> None:
    base = nested(field, 100.0)
    assert compare(nested(field, 100.0 + 0.9 * tolerance), base) == []
    assert [d.field for d in compare(nested(field, 100.0 + 1.1 * tolerance), base)] == [
        f"lines.a.messages.M.{field}"]
    assert [d.field for d in compare(nested("count", 101), nested("count", 100))] == [
        "lines.a.messages.M.count"]  # any other field: exact


@pytest.mark.parametrize(("field", "within", "beyond"), [
    ("count", 101.9, 102.1), ("frames", 101.9, 102.1),  # 2 % of 100, either way
    ("load_percent", 100.9, 101.1), ("period_mean_ms", 100.019, 100.021),
    ("p50_ms", 100.49, 100.51), ("cpu_load_percent", 101.9, 102.1),
    ("jitter_p99_us", 1099.0, 1101.0), ("p99_ms", 100.99, 101.01),  # ceilings: base + margin
])
def test_a_realtime_comparison_allows_its_margins_and_no_more(field: str, within: float,
                                                              beyond: float) -> None:
    from bench.timing.baseline import compare_realtime

    base = nested(field, 100.0)
    assert compare_realtime(nested(field, within), base) == []
    assert [d.field for d in compare_realtime(nested(field, beyond), base)] == [
        f"lines.a.messages.M.{field}"]


def test_a_realtime_comparison_skips_single_samples_and_accepts_a_lower_p99() -> None:
    from bench.timing.baseline import compare_realtime

    for field in ("period_min_ms", "period_max_ms", "max_ms", "worst_response_us",
                  "error_frames"):
        assert compare_realtime(nested(field, 500.0), nested(field, 100.0)) == []
    assert compare_realtime(nested("p99_ms", 10.0), nested("p99_ms", 100.0)) == []
    assert compare_realtime(nested("jitter_p99_us", 10.0), nested("jitter_p99_us", 100.0)) == []
