"""The TRANSP host program's own logic, without a bus: a cycle is its six Joint frames, a
lost frame ends a cycle late and is counted, a bad checksum is refused, the gait phase has
hysteresis, and a user's mistake on its command line is one clear error."""

from __future__ import annotations

import subprocess
import sys

import can
import pytest

from bench.contract.e2e import protect
from bench.systems.transp.host import CycleAssembler, TranspHost
from firmware_emulators.firmware.transp.network import NODES, database


def joint_frame(node: str, t: float, counter: int = 0, angle: float = 10.0) -> can.Message:
    spec = database().get_message_by_name(f"Joint_{node}")
    signals = {"Angle": angle, "SensorTorque": 1.0}
    if node.startswith("Ankle"):
        signals.update(FsrHeel=20.0, FsrToe=5.0)
    return can.Message(timestamp=t, arbitration_id=spec.frame_id, is_extended_id=False,
                       data=protect(spec, signals, counter))


def test_a_cycle_is_ready_when_all_six_frames_are_in():
    cycles = CycleAssembler(database())
    ready = [cycles.add(joint_frame(node, 0.001 * k)) for k, node in enumerate(NODES)]
    assert ready == [False] * 5 + [True]
    assert cycles.latest["KneeRight"]["Angle"] == pytest.approx(10.0)
    assert cycles.late == 0


def test_a_lost_frame_makes_its_cycle_late_and_the_host_never_runs_twice_per_cycle():
    cycles = CycleAssembler(database())
    for node in NODES:
        cycles.add(joint_frame(node, 0.0))
    for node in NODES[:-1]:  # AnkleRight's frame of the second cycle is lost
        assert not cycles.add(joint_frame(node, 0.002, 1))
    for node in NODES[:-1]:  # the third cycle's frames only refresh the values
        assert not cycles.add(joint_frame(node, 0.004, 2, angle=12.0))
    assert cycles.add(joint_frame("AnkleRight", 0.004, 2))  # the cycle is whole: run it
    assert cycles.late == 1 and cycles.latest["HipLeft"]["Angle"] == pytest.approx(12.0)
    for node in NODES:
        ready = cycles.add(joint_frame(node, 0.006, 3))
    assert ready and cycles.late == 1  # the fourth cycle is on time again


def test_a_frame_with_a_bad_checksum_or_an_unknown_id_is_refused():
    cycles = CycleAssembler(database())
    frame = joint_frame("HipLeft", 0.0)
    frame.data[-1] ^= 0xFF
    assert not cycles.add(frame)
    assert not cycles.add(can.Message(arbitration_id=0x7FF, is_extended_id=False, data=b"\0"))
    assert cycles.rejected == 2 and cycles.latest == {}


def test_stance_has_hysteresis_and_the_commands_carry_the_mode():
    host = TranspHost("exo-off", 500.0, 1.2, 0.43, 0.43, stance_kgf=3.0)
    sample = {"Angle": 0.0, "SensorTorque": 0.0, "FsrHeel": 2.0, "FsrToe": 0.0}
    assert host._stance(0, sample)  # starts standing; 2 kgf is above the release (1.5)
    assert not host._stance(0, {**sample, "FsrHeel": 1.0})
    assert not host._stance(0, {**sample, "FsrHeel": 2.9})  # below the 3 kgf contact
    assert host._stance(0, {**sample, "FsrHeel": 3.1})
    latest = {node: {**sample, "Angle": 5.0} for node in NODES}
    left, right = host.step(latest, 0.0)
    decoded = database().decode_message(left.arbitration_id, left.data)
    assert decoded["Enable"] == "off" and decoded["KneeCurrent"] == 0
    assert right.arbitration_id == database().get_message_by_name(
        "CurrentCommand_Right").frame_id


@pytest.mark.parametrize(("args", "says"), [
    (["--rate", "5"], "--rate 5: give 50 .. 2000 Hz"),
    (["--bus-kwarg", "timed"], "--bus-kwarg 'timed': give KEY=VALUE"),
    (["--interface", "nosuchbus"], "transp host: error:"),
    (["--log", "/nonexistent/dir/host.npz"], "--log /nonexistent/dir/host.npz: no directory"),
])
def test_a_mistake_on_the_command_line_is_one_clear_error(args, says):
    done = subprocess.run([sys.executable, "-m", "bench.systems.transp.host", *args],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and says in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
