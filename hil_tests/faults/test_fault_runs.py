"""Faults in whole runs (``hil-bench up`` on the two-board example, a PALExo scenario): each
happens at its bus time, the run stays deterministic, and PALExo reacts as it must."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import can
import pytest

from bench.bus.fault_spec import parse_fault
from bench.systems.palexo import scenarios as palexo
from bench.systems.request import RunRequest
from hil_tests.systems.test_toml_systems import EXAMPLE, copy_example

SENSOR, COMMAND = 0x100, 0x200


def up(tmp_path: Path, *args: str, log: str = "run.blf") -> tuple[subprocess.CompletedProcess[str],
                                                               list[can.Message]]:
    system = copy_example(tmp_path) if not (tmp_path / "two_boards").exists() else \
        tmp_path / "two_boards" / "system.toml"
    done = subprocess.run([sys.executable, "-m", "bench", "up", str(system), "--log",
                           str(tmp_path / log), *args], capture_output=True, text=True,
                          timeout=120, env={"COLUMNS": "200", "PATH": os.environ["PATH"]})
    assert done.returncode in (0, 1), done.stdout + done.stderr
    return done, list(can.LogReader(str(tmp_path / log)))


def times(frames: list[can.Message], can_id: int) -> list[float]:
    return [m.timestamp for m in frames if not m.is_error_frame and m.arbitration_id == can_id]


def test_crash_and_hang_happen_at_their_bus_times_and_runs_repeat_byte_for_byte(
    tmp_path: Path,
) -> None:
    faults = ("--fault", "crash:Sensor@1", "--fault", "hang:Controller@0.5+0.2")
    # one process for both boards asked: the two targets still run alone, so each fault hits
    # only its own board
    done, frames = up(tmp_path, *faults, "--placement", "1")
    assert "every process ended cleanly but the one crashed on purpose (Sensor)" in done.stdout
    assert "stopped (pid" in done.stdout and "resumed (pid" in done.stdout
    sensor, command = times(frames, SENSOR), times(frames, COMMAND)
    assert round(sensor[0], 3) == 0.010  # the log's times are bus time (its first timer)
    assert sensor[-1] < 1.0 and len(sensor) == 99  # 10 ms .. 0.99 s, then nothing
    assert not [t for t in command if 0.5 < t < 0.7]  # stopped: it sends nothing
    assert [t for t in command if 0.7 <= t < 1.0]  # and it sends again once resumed
    # alone on the line after 1 s, its frames are not acknowledged: error frames
    assert [m for m in frames if m.is_error_frame and m.timestamp > 1.0]
    up(tmp_path, *faults, log="again.blf")  # (and in the default placement)
    assert (tmp_path / "run.blf").read_bytes() == (tmp_path / "again.blf").read_bytes()


def test_a_silent_board_sends_nothing_while_it_lasts(tmp_path: Path) -> None:
    done, frames = up(tmp_path, "--fault", "silent:Sensor@0.5+0.5")
    sensor = times(frames, SENSOR)
    assert not [t for t in sensor if 0.5 <= t < 1.0]
    assert len([t for t in sensor if t >= 1.0]) == 100  # 1.0 .. 1.99 s: the fault ends first
    assert "50 transmit requests went nowhere" in done.stdout


def test_a_delayed_board_sends_each_frame_late_by_the_delay(tmp_path: Path) -> None:
    _, plain = up(tmp_path, log="plain.blf")
    _, late = up(tmp_path, "--fault", "delay:Sensor@0.5+0.5,us=300", log="late.blf")
    shifts = [round((b - a) * 1e6) for a, b in zip(times(plain, SENSOR), times(late, SENSOR),
                                                   strict=True) if 0.5 <= a < 1.0]
    assert len(shifts) == 50 and set(shifts) == {300}
    outside = [(a, b) for a, b in zip(times(plain, SENSOR), times(late, SENSOR), strict=True)
               if not 0.5 <= a < 1.0]
    assert all(a == b for a, b in outside)


def test_a_fault_on_a_board_the_system_lacks_is_one_line(tmp_path: Path) -> None:
    system = copy_example(tmp_path)
    done = subprocess.run([sys.executable, "-m", "bench", "up", str(system), "--fault",
                           "crash:Nobody@1"], capture_output=True, text=True, timeout=60,
                          env={"COLUMNS": "200", "PATH": os.environ["PATH"]})
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines() == [
        "hil-bench up: error: --fault crash:Nobody@1: two-boards has no board 'Nobody' "
        "(its boards: Sensor, Controller)"]


@pytest.mark.parametrize("fault", ["crash:AngleL3@2", "silent:MotorL2@2+0.5"])
def test_palexo_reaches_its_safe_state_within_three_cycles(tmp_path: Path, fault: str) -> None:
    verdict = palexo.squat(RunRequest(tmp_path, 3.2, faults=tuple([parse_fault(fault)])))
    safe = verdict.get(f"{fault}: the master enters its safe state")
    assert safe.passed and 2 <= safe.value <= 3  # 3 silent cycles after the first missed frame
    assert verdict.get(f"{fault}: motor commands zero in the safe state").passed
    assert verdict.get(f"{fault}: MasterStatus names the node").passed
    assert verdict.passed  # judged by the reactions: the experiment's rows are information
    assert not [m for m in verdict.measurements if m.limited and not m.name.startswith(fault)]


def test_a_lost_master_leaves_every_motor_without_current(tmp_path: Path) -> None:
    fault = "crash:Master@2"
    verdict = palexo.squat(RunRequest(tmp_path, 3.2, faults=tuple([parse_fault(fault)])))
    rows = [m for m in verdict.measurements if m.name.endswith("drives no current")]
    assert len(rows) == 4 and all(m.passed for m in rows)
    assert all(3 < m.value < 5 for m in rows)  # 3 stale cycles, then the current's decay


def test_palexo_rides_through_error_frames(tmp_path: Path) -> None:
    fault = "error-frames:palexo.left@1.5,rate=50"
    verdict = palexo.squat(RunRequest(tmp_path, 3.2, faults=tuple([parse_fault(fault)])))
    assert verdict.get(f"{fault}: the master enters its safe state").value == 0
    assert verdict.passed
    errors = json.loads(json.dumps(verdict.report))["lines"]["palexo.left"]
    assert errors["error_frames"] >= 85  # 1.5 .. 3.2 s at 50 a second


def test_a_system_file_carries_its_faults_and_a_bad_one_is_one_line(tmp_path: Path) -> None:
    system = copy_example(tmp_path, ('name = "two-boards"',
                                     'name = "two-boards"\nfaults = ["silent:Sensor@0.5+0.5"]'))
    done, frames = up(tmp_path)
    assert not [t for t in times(frames, SENSOR) if 0.5 <= t < 1.0]
    assert "50 transmit requests went nowhere" in done.stdout
    text = system.read_text().replace("silent:Sensor@0.5+0.5", "silent:Sensor@5")
    system.write_text(text)
    bad = subprocess.run([sys.executable, "-m", "bench", "up", str(system)], capture_output=True,
                         text=True, timeout=60, env={"COLUMNS": "200", "PATH": os.environ["PATH"]})
    assert bad.returncode == 2 and bad.stderr.strip().splitlines() == [
        f"hil-bench up: error: {system}: faults[0] silent:Sensor@5: it starts at 5 s, and the "
        "run ends at 2 s"]


def test_the_pytest_plugin_injects_faults(hil_system: Any) -> None:
    result = hil_system(EXAMPLE / "system.toml", duration=1.5, faults=["crash:Sensor@1"])
    assert [(e["event"], e["bus_time_s"]) for e in result.run.kernel["faults"]] == [
        ("crashed", 1.0)]
    assert result.run.boards["Sensor"] == {"crashed": True}
    assert result.report["boards"]["Sensor"] == {"crashed": True}


def test_knee_flags_a_lost_eha_and_the_eha_holds_for_a_lost_controller(tmp_path: Path) -> None:
    from bench.systems.knee import scenarios as knee

    faults = ["crash:Eha@2", "silent:Main@2.5+0.3"]
    verdict = knee.walk(RunRequest(tmp_path, 3.7, faults=tuple([parse_fault(f) for f in faults])))
    flagged = verdict.get("crash:Eha@2: the main controller flags the EHA as lost")
    assert flagged.passed and 20 <= flagged.value <= 30  # 20 ms, then the next KneeStatus
    # the EHA is gone by then: its reaction to a silent controller cannot show
    held = verdict.get("silent:Main@2.5+0.3: the EHA holds its position and reports the "
                       "reference lost")
    assert not held.passed and "never" in held.note


def test_transp_stops_the_commands_and_every_joint_unpowers(tmp_path: Path) -> None:
    from bench.systems.transp import step as transp_step

    fault = "crash:KneeLeft@2"
    verdict = transp_step.step(RunRequest(tmp_path, faults=(parse_fault(fault),)))
    stops = verdict.get(f"{fault}: the host stops the current commands")
    assert stops.passed and 0 <= stops.value <= 1  # the cycle it was missing from
    unpowered = [m for m in verdict.measurements if m.name.endswith("unpowers its motor")]
    assert len(unpowered) == 5 and all(m.passed for m in unpowered)
    assert verdict.passed


def test_no_frame_vanishes_whatever_the_faults(hil_system: Any) -> None:
    """Every frame a port handed the kernel was transmitted, or is still queued, on the wire
    or held by a bus-off node when the run ends: counted on every line."""
    faults = ["error-frames:example.can@0.2+0.5,rate=400", "bus-off:Controller@0.8",
              "babble:example.can@1.0+0.05,id=0x50", "hang:Controller@1.2+0.1",
              "crash:Sensor@1.6", "delay:Controller@0.3+0.3,us=800"]
    # the faults break the file's timing limits, as they should: judged here, not by them
    result = hil_system(EXAMPLE / "system.toml", faults=faults, check=False)
    assert not result.verdict.passed
    line = result.run.kernel["lines"]["example.can"]
    assert line["error_frames"] > 100  # the faults did happen
    assert line["per_sender"]["babble"] > 100
    assert line["accepted"] == line["frames"] + line["queued_at_end"]
    assert line["accepted"] > 400


def test_an_angle_sensors_encoder_fault_is_flagged_and_trips_the_master(tmp_path: Path) -> None:
    fault = "encoder:AngleL3@2+0.3,mode=parity"
    verdict = palexo.squat(RunRequest(tmp_path, 3.2, faults=tuple([parse_fault(fault)])))
    flagged = verdict.get(f"{fault}: the sensor reports its encoder fault")
    assert flagged.passed and flagged.value < 1  # in the frame of the same cycle
    safe = verdict.get(f"{fault}: the master enters its safe state")
    assert safe.passed and 2 <= safe.value <= 4  # no valid angle for 3 cycles
    assert verdict.get(f"{fault}: MasterStatus names the node").passed


def test_commands_held_up_by_a_babble_are_taken_back_in_the_safe_state(tmp_path: Path) -> None:
    """The right line is starved from 2.0 to 2.2 s; the master enters its safe state on the
    other line's evidence and resets its pending commands' transmit requests, so the first
    commands after the babble are zero, not the enabled ones queued before it."""
    fault = "babble:palexo.right@2+0.2"
    verdict = palexo.squat(RunRequest(tmp_path, 3.2, faults=tuple([parse_fault(fault)])))
    assert verdict.get(f"{fault}: the master enters its safe state").passed
    assert verdict.get(f"{fault}: motor commands zero in the safe state").passed
    master = json.loads((tmp_path / "Master.json").read_text())
    assert master["can"]["B"]["aborted"] == 2  # MotorR1's and MotorR2's waiting commands


def test_a_knee_encoder_fault_freezes_that_angle_alone_in_the_controllers_status(
        tmp_path: Path) -> None:
    """The main controller's C firmware keeps an encoder's last good angle while its frames
    fail parity; on a C board ``cs`` names the encoder's SPI module (SPI-C: the knee)."""
    from bench.systems.knee.system import KneeSetup, run_knee

    fault = "encoder:Main@1.5+0.5,cs=2,mode=parity"
    run_knee(KneeSetup("walk", duration_s=2.5), RunRequest(tmp_path, faults=(parse_fault(fault),)))
    status = knee_status(tmp_path / "run.blf")
    during = [s for t, s in status if 1.52 <= t <= 1.98]
    after = [s for t, s in status if t >= 2.05]
    assert len(during) > 40 and len({s["KneeAngle"] for s in during}) == 1
    assert len({s["HipLeft"] for s in during}) > 10  # the hips' encoders still move
    assert len({s["KneeAngle"] for s in after}) > 10  # and the knee's again after it


def knee_status(log: Path) -> list[tuple[float, dict[str, Any]]]:
    import can

    from firmware_emulators.firmware.knee.network import message

    spec = message("KneeStatus")
    with can.BLFReader(str(log)) as reader:
        start = reader.start_timestamp
        return [(m.timestamp - start, spec.decode(m.data)) for m in reader
                if m.arbitration_id == spec.frame_id]
