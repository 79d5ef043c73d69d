"""The example's own tests, as a user writes them: only the installed hil-bench pytest plugin
(the ``hil_system`` fixture), no conftest. Run them from this directory: ``pytest``.
``pytest --hil-update-baselines`` writes ``baseline.json`` first."""

from pathlib import Path

HERE = Path(__file__).parent
SYSTEM = HERE / "system.toml"


def test_the_sensor_keeps_its_10_ms_period(hil_system):
    result = hil_system(SYSTEM, duration=1.0, baseline=HERE / "baseline.json")
    sensor = result.message("example.can", "SensorValue")
    assert sensor["count"] == 99  # 10 ms .. 990 ms
    assert abs(sensor["period_mean_ms"] - 10.0) < 0.001
    assert len(result.frames("example.can")) == 198  # and as many controller commands


def test_the_controller_acts_on_the_frame_before_it(hil_system):
    result = hil_system(SYSTEM, duration=0.1)
    commands = [m for m in result.frames("example.can") if m.arbitration_id == 0x200]
    assert [m.data[2] for m in commands] == list(range(len(commands)))
