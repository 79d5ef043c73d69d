"""A measurement without limits is information, never a pass; a verdict with nothing checked
does not pass."""

from __future__ import annotations

import math

from bench.verdict import Measurement, Verdict


def test_a_measurement_without_limits_is_information_not_a_pass() -> None:
    info = Measurement("rms", 3.0, "N")
    assert info.passed is None and info.outcome == "info" and info.limits == "(information)"
    assert Measurement("peak", 3.0, "N", 0, 2).outcome == "FAIL"
    assert Measurement("peak", 1.0, "N", 0, 2).outcome == "pass"
    assert Measurement("peak", math.nan, "N", 0, 2).passed is False
    assert Measurement("jolt", math.nan, "kg").passed is None


def test_a_verdict_passes_on_its_checked_measurements_only() -> None:
    verdict = Verdict("s", {})
    verdict.add("rms", 1e9, "N")  # information, however large
    assert not verdict.passed  # nothing checked yet
    verdict.add("peak", 1.0, "N", 0, 2)
    assert verdict.passed and verdict.failures() == []
    verdict.add("load", 70, "%", 0, 60)
    assert not verdict.passed and [m.name for m in verdict.failures()] == ["load"]
