"""The pytest plugin, as a user's own suite uses it: a test directory outside this repository,
with only the installed plugin (no conftest of ours), runs the example system, passes, puts
the timing into the JUnit XML, and fails when the firmware breaks a timing limit or the run
leaves its baseline."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "two_boards"

USER_TEST = '''
from pathlib import Path

SYSTEM = Path(__file__).parent / "two_boards" / "system.toml"


def test_the_sensor_keeps_its_10_ms_period(hil_system):
    result = hil_system(SYSTEM, duration=1.0, baseline=Path(__file__).parent / "base.json")
    sensor = result.message("example.can", "SensorValue")
    assert sensor["count"] == 99
    assert abs(sensor["period_mean_ms"] - 10.0) < 0.001
    assert len(result.frames("example.can")) == 198
'''


@pytest.fixture
def user_suite(pytester: pytest.Pytester) -> pytest.Pytester:
    shutil.copytree(EXAMPLE, pytester.path / "two_boards",
                    ignore=shutil.ignore_patterns("__pycache__"))
    pytester.makepyfile(test_user=USER_TEST)
    return pytester


def test_a_users_suite_passes_and_reports_the_timing(user_suite: pytest.Pytester) -> None:
    made = user_suite.runpytest_subprocess("--hil-update-baselines")
    made.assert_outcomes(passed=1)
    assert (user_suite.path / "base.json").is_file()
    done = user_suite.runpytest_subprocess("--junitxml=report.xml")
    done.assert_outcomes(passed=1)
    properties = {p.get("name"): p.get("value") for p in
                  ET.parse(user_suite.path / "report.xml").iter("property")}
    assert properties["example.can.SensorValue: count"] == "99"
    assert float(properties["example.can: load_percent"]) > 0


def test_a_users_suite_fails_when_the_firmware_breaks_its_timing(
        user_suite: pytest.Pytester) -> None:
    user_suite.runpytest_subprocess("--hil-update-baselines").assert_outcomes(passed=1)
    toml = user_suite.path / "two_boards" / "system.toml"
    toml.write_text(toml.read_text().replace('params = { period_ms = "10" }',
                                             'params = { period_ms = "12" }', 1))
    done = user_suite.runpytest_subprocess()
    done.assert_outcomes(failed=1)
    assert "period_mean_ms" in done.stdout.str() or "assert" in done.stdout.str()


def test_a_run_that_leaves_its_baseline_fails_naming_the_field(
        user_suite: pytest.Pytester) -> None:
    user_suite.runpytest_subprocess("--hil-update-baselines").assert_outcomes(passed=1)
    toml = user_suite.path / "two_boards" / "system.toml"  # the controller runs every 11 ms
    toml.write_text(toml.read_text().replace('period_ms = "10", setpoint',
                                             'period_ms = "11", setpoint', 1))
    done = user_suite.runpytest_subprocess()
    done.assert_outcomes(failed=1)
    assert "differs from its baseline" in done.stdout.str()
    assert "lines.example.can.messages.ControllerCommand.count" in done.stdout.str()
