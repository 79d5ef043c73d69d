"""The example's own tests, as a user writes them: only the installed hil-bench pytest plugin
(the ``hil_system`` fixture), no conftest. Run them from this directory: ``pytest``.
``pytest --hil-update-baselines`` writes ``baseline.json`` first."""

from pathlib import Path

HERE = Path(__file__).parent
SYSTEM = HERE / "system.toml"


def test_the_sensor_keeps_its_10_ms_period(hil_system):
    # a failed [[limit]] of system.toml fails the test (check=False would leave it to us)
    result = hil_system(SYSTEM, duration=1.0, baseline=HERE / "baseline.json")
    sensor = result.message("example.can", "SensorValue")
    assert sensor["count"] == 99  # 10 ms .. 990 ms
    assert abs(sensor["period_mean_ms"] - 10.0) < 0.001
    assert len(result.frames("example.can")) == 198  # and as many controller commands


def test_the_controller_acts_on_the_frame_before_it(hil_system):
    result = hil_system(SYSTEM, duration=0.1)
    commands = [m for m in result.frames("example.can") if m.arbitration_id == 0x200]
    assert [m.data[2] for m in commands] == list(range(len(commands)))


def test_a_new_setpoint_reaches_the_controller_at_its_next_isr(hil_system):
    """The test takes part in the run as the DBC's Tester node, in the same virtual clock."""
    with hil_system.live(SYSTEM, host="Tester", line="example.can", duration=0.5) as live:
        live.host.expect("ControllerCommand", within=0.05)  # the loop runs
        live.host.send("Setpoint", {"Setpoint": 4095})
        sent = live.host.node.now / 1e9
        command = live.host.expect("ControllerCommand", within=0.02)
        sensor = next(v for t, v in reversed(live.host.core.history["SensorValue"])
                      if v["Counter"] == command["Counter"])
        assert command["Command"] == round(0.5 * (4095 - sensor["Code"]))  # the new setpoint
        assert command.timestamp - sent < 0.011  # at the controller's next 10 ms ISR
    assert live.result.message("example.can", "Setpoint")["count"] == 1
