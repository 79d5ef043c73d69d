"""The C controller's own tests, as a user writes them: only the installed hil-bench pytest
plugin (the ``hil_system`` fixture), no conftest. Run them from this directory: ``pytest``.
The controller is compiled from controller.c when the system file is loaded."""

from pathlib import Path

HERE = Path(__file__).parent
SYSTEM = HERE / "system.toml"


def test_the_controller_acts_on_the_frame_before_it(hil_system):
    result = hil_system(SYSTEM, duration=0.1)
    commands = [m for m in result.frames("example.can") if m.arbitration_id == 0x200]
    assert [m.data[2] for m in commands] == list(range(len(commands)))
    assert result.message("example.can", "ControllerCommand")["count"] == 9  # 15, 25, .. 95 ms


def test_a_new_setpoint_reaches_the_c_controller_at_its_next_isr(hil_system):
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
