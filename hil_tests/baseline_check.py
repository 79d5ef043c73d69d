"""Baselines for the scenario tests: each run's timing report and closed-loop results against
``hil_tests/baselines/<name>.json`` (exact in virtual time, up to the per-field tolerances of
:mod:`bench.timing.baseline`), and each measurement as a JUnit property."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from bench.timing.baseline import compare, load, save, with_results
from bench.verdict import Verdict

BASELINES = Path(__file__).resolve().parent / "baselines"
Recorder = Callable[[str, object], None]


def record_measurements(record_property: Recorder, verdict: Verdict) -> None:
    """name = value unit [limits]: what a CI server shows next to the test."""
    for m in verdict.measurements:
        record_property(f"{verdict.scenario}: {m.name}",
                        f"{m.value:.6g} {m.unit} [{m.limits}] {m.outcome}")


def check_baseline(request: pytest.FixtureRequest, name: str, verdict: Verdict) -> None:
    path = BASELINES / f"{name}.json"
    report = with_results(dict(verdict.report), verdict)
    if request.config.getoption("--update-baselines"):
        save(path, report)
        return
    if not path.exists():
        pytest.fail(f"no baseline {path}; create it with pytest --update-baselines")
    differences = compare(report, load(path))
    assert not differences, f"{name}: differs from its baseline:\n" + "\n".join(
        str(d) for d in differences[:20])
