"""``--bus LINE=INTERFACE:CHANNEL``: a system's line on a python-can bus instead of the
simulated one, in real time, its boards on the real-time board runner.

The python-can bus here is ``udp_multicast`` between processes: this machine's kernel has no
SocketCAN (``vcan0`` cannot be made); the runner and the boards open the bus through python-can
alone, so ``--bus example.can=socketcan:vcan0`` takes the same path (docs/real-hardware.md).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

import can
import pytest

from bench.bus.client.link import Link
from bench.bus.client.participant import Participant
from bench.errors import ConfigError
from bench.systems import external
from bench.systems.model import Board, CanLine, SerialLink, System
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import heard_on

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "two_boards" / "system.toml"
C_EXAMPLE = EXAMPLE.parents[1] / "c_board" / "system.toml"  # (its controller is C firmware)
SENSOR_ID, COMMAND_ID = 0x100, 0x200


def group() -> str:
    return f"239.77.{os.getpid() % 250 + 1}.{random.randint(1, 250)}"


def hil_bench(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.realtime
def test_a_system_runs_on_a_python_can_bus_and_passes_its_realtime_limits(
        tmp_path: Path) -> None:
    channel = group()
    with can.Bus(interface="udp_multicast", channel=channel) as outside, \
            heard_on(outside) as heard:
        done = hil_bench("up", str(EXAMPLE), "--bus", f"example.can=udp_multicast:{channel}",
                         "--duration", "3", "--report", str(tmp_path / "r.json"), "--log",
                         str(tmp_path / "run.asc"))
    seen = [msg.arbitration_id for msg in heard]
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    line = report["timing"]["lines"]["example.can"]
    # the frames really were on the external bus, and the run's log has them in bus time
    assert seen.count(SENSOR_ID) >= 250 and seen.count(COMMAND_ID) >= 250
    assert line["messages"]["SensorValue"]["count"] >= 250
    assert 9.5 <= line["messages"]["SensorValue"]["period_mean_ms"] <= 10.5
    stamps = [m.timestamp for m in can.LogReader(str(tmp_path / "run.asc"))]
    assert stamps == sorted(stamps) and stamps[0] >= 0 and stamps[-1] <= 3.0
    # the file's two virtual-time limits are shown, its three others judged (and pass); the
    # line's timing is named the host's
    outcomes = [m["outcome"] for m in report["measurements"]]
    assert outcomes == ["info", "info", "pass", "pass", "pass", "info"], outcomes
    assert report["measurements"][-1]["name"].startswith("lines on python-can buses")


@pytest.mark.realtime
def test_the_realtime_period_limit_fails_for_a_sensor_off_its_period(tmp_path: Path) -> None:
    """The same run with the sensor's timer at 12 ms instead of the design's 10: on host
    timestamps too, the realtime limit (10 ms within 5 %) catches it."""
    example = tmp_path / "two_boards"
    shutil.copytree(EXAMPLE.parent, example, ignore=shutil.ignore_patterns("__pycache__"))
    toml = example / "system.toml"
    text = toml.read_text()
    assert 'params = { period_ms = "10" }' in text
    toml.write_text(text.replace('params = { period_ms = "10" }', 'params = { period_ms = "12" }',
                                 1))
    done = hil_bench("up", str(toml), "--bus", f"example.can=udp_multicast:{group()}",
                     "--duration", "2", "--report", str(tmp_path / "r.json"))
    assert done.returncode == 1, done.stdout + done.stderr
    rows = [m for m in json.loads((tmp_path / "r.json").read_text())["measurements"]
            if m["name"] == "example.can SensorValue: period_mean_ms"]
    assert [m["outcome"] for m in rows] == ["info", "FAIL"]  # virtual shown, realtime judged
    assert 11.5 < rows[1]["value"] < 12.5


@pytest.mark.realtime
def test_a_board_on_a_python_can_bus_takes_the_plants_signals_from_the_kernel(
        start_kernel: KernelFactory, tmp_path: Path) -> None:
    """The TRANSP joint node off the kernel: its potentiometer is the kernel's signal, not a
    held value; its clock is the kernel's bus time, and the kernel's end ends it."""
    kernel = start_kernel("unused:1000000", clock="realtime", participants=1, until_ns=2 * 10**9)
    channel = group()
    board = subprocess.Popen(
        [sys.executable, "-m", "bench", "emulate", "--board", "f28335", "--firmware",
         "transp-joint", "--name", "KneeLeft", "--node-id", "3", "--can",
         f"A=udp_multicast:{channel}", "--socket", str(kernel.socket_path),
         *[arg for pin in ("torque", "current_monitor", "speed_monitor")
           for arg in ("--param", f"signal.KneeLeft.{pin}=1.5")]],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert board.stdout is not None
    assert "runs in real time on" in board.stdout.readline()
    with can.Bus(interface="udp_multicast", channel=channel) as outside, \
            Participant("plant", kernel.socket_path) as plant, heard_on(outside) as frames:
        pot = plant.signal_out("KneeLeft.pot")
        plant.call_at(0, lambda: pot.publish(1.6))
        plant.run()  # the plant's one event, then the end of the run at 2 s
    _, err = board.communicate(timeout=30)
    assert board.returncode == 0, err
    from firmware_emulators.firmware.transp.network import database

    joint = database().get_message_by_name("Joint_KneeLeft")
    angles = [joint.decode(m.data)["Angle"] for m in frames if m.arbitration_id == joint.frame_id]
    assert len(angles) > 100
    assert all(abs(a - 11.33) < 0.1 for a in angles[-50:]), angles[-5:]  # 1.6 V through the ADC


@pytest.mark.parametrize("args, message", [
    (["--bus", "nosuch=udp_multicast:239.77.0.1"],
     "--bus nosuch: two-boards has no such line; its lines: example.can"),
    (["--bus", "example.can=udp_multicast"], "write LINE=INTERFACE:CHANNEL"),
    (["--bus", "example.can=udp_multicast:239.77.0.1", "--clock", "virtual"],
     "a python-can bus runs in real time"),
    (["--rt-priority", "10"], "--rt-priority and --mlock are for --clock realtime runs"),
    (["--clock", "realtime", "--rt-priority", "99"], "--rt-priority 99: give 1..98"),
    (["--bus", "example.can=nosuchinterface:x"], "--bus example.can=nosuchinterface:x: cannot"),
])
def test_bus_and_scheduling_mistakes_are_one_clear_error(args: list[str], message: str) -> None:
    done = hil_bench("up", str(EXAMPLE), *args)
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr and "Traceback" not in done.stderr


def fifo_allowed() -> bool:
    probe = subprocess.Popen(["sleep", "5"])
    try:
        os.sched_setscheduler(probe.pid, os.SCHED_FIFO, os.sched_param(1))
    except OSError:
        return False
    finally:
        probe.kill()
        probe.wait()
    return True


@pytest.mark.realtime
def test_realtime_scheduling_is_reported_as_granted(tmp_path: Path) -> None:
    done = hil_bench("up", str(EXAMPLE), "--clock", "realtime", "--rt-priority", "10",
                     "--mlock", "--duration", "1", "--report", str(tmp_path / "r.json"))
    assert done.returncode in (0, 1), done.stderr
    row = next(m for m in json.loads((tmp_path / "r.json").read_text())["measurements"]
               if m["name"].startswith("processes at real-time priority"))
    granted = fifo_allowed()  # where the machine refuses, the run says so and goes on
    assert (row["value"] == 3) == granted, row  # the kernel and the two boards
    assert ("SCHED_FIFO 10, memory locked x2" in row["note"]) == granted, row["note"]
    assert ("SCHED_FIFO 11, memory locked x1" in row["note"]) == granted, row["note"]


def test_a_board_with_a_serial_link_cannot_move_and_says_why() -> None:
    system = System("s", (CanLine("l", 500_000),), (Board("Main", "f28379d", "sampler",
                                                         {"A": "l"}, {"A": "gui"}),),
                    (SerialLink("gui", 115200),))
    with pytest.raises(ConfigError, match=r"board Main also has a serial link \(SCI A=gui\)"):
        external.check(system, {"l": "udp_multicast:239.77.0.1"}, "realtime")


def test_a_c_board_keeps_its_serial_link_and_stays_on_a_stand_in_line() -> None:
    """A C board stays on the kernel (its serial link with it): the kernel gets a line that
    stands for the moved one, at its bitrate; one whose name would be too long is refused."""
    from bench.systems import bridged
    from bench.systems.runner import kernel_config
    from firmware_emulators.c_firmware import CFirmware

    c = CFirmware((Path("main.c"),))
    for name in ("l", "x" * 60):
        system = System("s", (CanLine(name, 500_000), CanLine("other", 250_000)),
                        (Board("Main", "f28379d", c, {"A": name}, {"A": "gui"}),),
                        (SerialLink("gui", 115200),))
        buses = {name: "udp_multicast:239.77.0.1"}
        external.check(system, buses, "realtime")  # (a C board's SCI stays on the kernel)
        if name == "l":
            config = kernel_config(system, Path("w"), "realtime", Path("s.sock"), buses, 1)
            assert [(line.name, line.bitrate) for line in config.lines] == [
                ("other", 250_000), ("l--c-boards", 500_000)]
            assert bridged.on_kernel(system.boards[0], buses).can == {"A": "l--c-boards"}
        else:
            with pytest.raises(ConfigError, match=r"longer than a line name may be \(64\)"):
                bridged.bridged_lines(system, buses)


def test_a_host_that_is_a_kernel_participant_pins_its_line_and_says_so() -> None:
    done = hil_bench("run", "palexo-squat", "--bus", "palexo.left=udp_multicast:239.77.0.1,"
                     "palexo.right=udp_multicast:239.77.0.2")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "Host (bench.systems.palexo.host) takes part in palexo.left as a kernel " \
        "participant" in done.stderr, done.stderr


def test_a_kernel_reports_where_bus_time_0_is_on_the_wall_clock(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel("l:500000", clock="realtime")
    link = Link("probe", False, kernel.socket_path)
    try:
        origin = link.query("clock")
    finally:
        link.close()
    assert origin["clock"] == "realtime" and origin["started"]
    offset = time.time() - time.monotonic()
    assert abs(origin["t0_unix"] - origin["t0_monotonic"] - offset) < 0.01


@pytest.mark.realtime
def test_a_c_board_takes_part_on_a_python_can_bus_through_its_bridged_line(
        tmp_path: Path) -> None:
    """The C example's controller (firmware in C) stays on the kernel, on a line that stands
    for the moved one, bridged to the bus: it hears the Python sensor's frames from the bus and
    its commands reach the bus, each computed from the sensor frame before it."""
    channel = group()
    with can.Bus(interface="udp_multicast", channel=channel) as outside, \
            heard_on(outside) as seen:
        done = hil_bench("up", str(C_EXAMPLE), "--clock", "realtime", "--bus",
                         f"example.can=udp_multicast:{channel}", "--duration", "3",
                         "--report", str(tmp_path / "r.json"), "--log", str(tmp_path / "run.asc"))
    assert done.returncode == 0, done.stdout + done.stderr
    commands = [m for m in seen if m.arbitration_id == COMMAND_ID]
    sensors = [m for m in seen if m.arbitration_id == SENSOR_ID]
    assert len(sensors) >= 250 and len(commands) >= 250
    # each command is the controller's law of the sensor frame it names (by its counter),
    # which it could only have heard from the bus
    code_of: dict[int, int] = {}  # (the counter wraps at 256: the latest frame of each)
    answered = 0
    for m in seen:
        if m.arbitration_id == SENSOR_ID:
            code_of[m.data[2]] = m.data[0] | m.data[1] << 8
        elif m.arbitration_id == COMMAND_ID and m.data[2] in code_of:
            want = round(0.5 * (2048 - code_of[m.data[2]]))
            assert int.from_bytes(m.data[:2], "little", signed=True) == want
            answered += 1
    assert answered >= 0.95 * len(commands)
    logged = [m for m in can.LogReader(str(tmp_path / "run.asc"))]
    assert sum(m.arbitration_id == COMMAND_ID for m in logged) >= 250
    report = json.loads((tmp_path / "r.json").read_text())
    assert set(report["timing"]["lines"]) == {"example.can"}  # (not its stand-in)
