"""Baselines for the scenario tests: each run's timing report and closed-loop results against
``hil_tests/baselines/<name>.json`` (exact in virtual time, up to the per-field tolerances of
:mod:`bench.timing.baseline`), checked as the pytest plugin checks a user's, and each
measurement as a JUnit property."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from bench.pytest_plugin import check_baseline as check
from bench.timing.baseline import with_results
from bench.verdict import Verdict
from hil_tests.log_pins import check_logs

BASELINES = Path(__file__).resolve().parent / "baselines"
Recorder = Callable[[str, object], None]


def record_measurements(record_property: Recorder, verdict: Verdict) -> None:
    """name = value unit [limits]: what a CI server shows next to the test."""
    for m in verdict.measurements:
        record_property(f"{verdict.scenario}: {m.name}",
                        f"{m.value:.6g} {m.unit} [{m.limits}] {m.outcome}")


def check_baseline(request: pytest.FixtureRequest, name: str, verdict: Verdict,
                   workdir: Path) -> None:
    """The plugin's one check (``--hil-update-baselines`` writes the file instead), on the
    run's timing report with its closed-loop results; and the frames of every log the run
    wrote under ``workdir``, against their pins (:mod:`hil_tests.log_pins`)."""
    check(BASELINES / f"{name}.json", with_results(dict(verdict.report or {}), verdict),
          request.config.getoption("--hil-update-baselines"))
    check_logs(request, name, workdir)
