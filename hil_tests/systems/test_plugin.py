"""The pytest plugin, as a user's own suite uses it: the example's directory, with its own test
file (examples/two_boards/test_two_boards.py), copied outside this repository and run with
only the installed plugin (no conftest of ours): it passes, puts the timing into the JUnit
XML, and fails when the firmware breaks a timing limit or the run leaves its baseline."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "two_boards"

@pytest.fixture
def user_suite(pytester: pytest.Pytester) -> pytest.Pytester:
    """The example directory with its own test file, copied outside this repository."""
    shutil.copytree(EXAMPLE, pytester.path, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    return pytester


def test_a_users_suite_passes_and_reports_the_timing(user_suite: pytest.Pytester) -> None:
    done = user_suite.runpytest_subprocess("--junitxml=report.xml")  # the committed baseline
    done.assert_outcomes(passed=3)
    case = next(c for c in ET.parse(user_suite.path / "report.xml").iter("testcase")
                if c.get("name") == "test_the_sensor_keeps_its_10_ms_period")
    properties = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert properties["example.can.SensorValue: count"] == "99"
    assert float(properties["example.can: load_percent"]) > 0


def test_a_users_suite_fails_when_the_firmware_breaks_its_timing(
        user_suite: pytest.Pytester) -> None:
    user_suite.runpytest_subprocess("--hil-update-baselines").assert_outcomes(passed=3)
    toml = user_suite.path / "system.toml"
    toml.write_text(toml.read_text().replace('params = { period_ms = "10" }',
                                             'params = { period_ms = "12" }', 1))
    # the limits alone (the baseline rewritten from this run): the test's own assertions fail
    done = user_suite.runpytest_subprocess("--hil-update-baselines")
    done.assert_outcomes(failed=2, passed=1)  # the period; the controller now skips frames
    # the first failure is the verdict of the file's limits, naming the period
    assert "example.can SensorValue: period_mean_ms" in done.stdout.str()


def test_a_run_that_leaves_its_baseline_fails_naming_the_field(
        user_suite: pytest.Pytester) -> None:
    user_suite.runpytest_subprocess("--hil-update-baselines").assert_outcomes(passed=3)
    toml = user_suite.path / "system.toml"  # the controller runs every 11 ms
    toml.write_text(toml.read_text().replace('period_ms = "10", setpoint',
                                             'period_ms = "11", setpoint', 1))
    done = user_suite.runpytest_subprocess()
    done.assert_outcomes(failed=2, passed=1)  # the baseline; the controller skips frames
    assert "differs from its baseline" in done.stdout.str()
    assert "lines.example.can.messages.ControllerCommand.count" in done.stdout.str()


def test_update_baselines_writes_a_missing_baseline(user_suite: pytest.Pytester) -> None:
    (user_suite.path / "baseline.json").unlink()
    missing = user_suite.runpytest_subprocess()
    missing.assert_outcomes(failed=1, passed=2)
    assert "write it with pytest --hil-update-baselines" in missing.stdout.str()
    user_suite.runpytest_subprocess("--hil-update-baselines").assert_outcomes(passed=3)
    assert (user_suite.path / "baseline.json").is_file()
