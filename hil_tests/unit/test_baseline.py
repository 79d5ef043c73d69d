"""A baseline comparison misses nothing: a field gone or new is a difference, results are
compared within 1 %, and only the fields a log cannot hold may be absent from a log's report."""

from __future__ import annotations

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
