"""The KNEE scenarios end to end, through the CLI as a user types them, and determinism."""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench.systems.knee.scenarios import gui_fault, sit_to_stand, threshold, walk
from bench.systems.knee.system import KneeSetup, run_knee
from bench.systems.request import RunRequest
from hil_tests.baseline_check import check_baseline, record_measurements
from hil_tests.systems.knee import ESTIMATE, STANCE_RMS, failed_rows, only_the_estimate_failed

pytestmark = pytest.mark.timeout(300)


def by_name(verdict):
    return {m.name: m for m in verdict.measurements}


def test_knee_walk_from_the_cli_writes_the_gui_csv_and_the_report(tmp_path):
    gui, report = tmp_path / "gui.csv", tmp_path / "report.json"
    done = subprocess.run(
        [sys.executable, "-m", "bench", "run", "knee-walk", "--duration", "5", "--gui-log",
         str(gui), "--report", str(report), "--log", str(tmp_path / "run.blf")],
        capture_output=True, text=True, timeout=240)
    assert done.returncode == 1, done.stdout + done.stderr  # the estimate (package docstring)
    rows = list(csv.DictReader(gui.open()))
    assert 495 <= len(rows) <= 500  # 100 Hz over 5 s, the first frame at 10 ms
    seqs = [int(r["seq"]) for r in rows]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
    data = json.loads(report.read_text())
    assert only_the_estimate_failed(data["measurements"]), failed_rows(data["measurements"])
    assert data["timing"]["serial"]["gui"]["crc_errors"] == 0
    assert data["timing"]["lines"]["knee"]["messages"]["EhaCommand"]["count"] > 3900


@pytest.mark.parametrize(("args", "says"), [
    (["knee-walk", "--duration", "2"], "knee-walk: --duration 2: give at least 3.67 s"),
    (["knee-walk", "--duration", "2.9", "--cadence", "120"], "give at least 3.00 s"),
    (["knee-walk", "--cadence", "0"], "--cadence 0: give 40..160 steps per minute"),
    (["knee-sit-to-stand", "--duration", "7"], "give at least 8.00 s (the first second "
                                               "settles, then one whole sit-down and stand-up"),
    (["knee-gui-fault", "--at", "9"], "--at 9: give 1..5.5 s"),
    (["knee-threshold", "--duration", "3"], "give at least 3.67 s"),
])
def test_a_run_too_short_to_measure_is_one_error_before_anything_runs(args, says):
    done = subprocess.run([sys.executable, "-m", "bench", "run", *args], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and says in done.stderr, done.stderr


def test_walk_detects_the_phase_and_a_wrong_polarity_fails(tmp_path, request, record_property):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    verdict = walk(RunRequest(tmp_path / "a", 5.0))
    record_measurements(record_property, verdict)
    check_baseline(request, "knee-walk", verdict, tmp_path / "a")
    right = by_name(verdict)
    wrong = by_name(walk(RunRequest(tmp_path / "b", 5.0), polarity="below"))
    assert right["gait phase agreement with the truth"].passed
    assert only_the_estimate_failed(verdict.measurements), failed_rows(verdict.measurements)
    assert wrong["gait phase agreement with the truth"].passed is False
    assert wrong["gait phase agreement with the truth"].value < 50


def test_threshold_compares_the_papers_two_and_catches_the_wrong_polarity(tmp_path, request,
                                                                         record_property):
    verdict = threshold(RunRequest(tmp_path, 5.0))
    record_measurements(record_property, verdict)
    # its results (three runs, no one report) and the three runs' logs
    check_baseline(request, "knee-threshold", verdict, tmp_path)
    # only the right polarities' estimates fail, in stance each (package docstring; the swing's
    # rms sits at its limit and falls either side of it, run by run)
    failed = failed_rows(verdict.measurements)
    assert all(name.split(": ")[1].startswith(ESTIMATE) for name in failed), failed
    assert {f"{v} V above: {STANCE_RMS}" for v in ("0.1", "0.3")} <= set(failed), failed
    measured = by_name(verdict)
    assert measured["0.3 V below: gait phase agreement"].value < 50
    assert measured["heel strike delay: 0.3 V over 0.1 V"].value > 0


def test_sit_to_stand_measures_its_steadiness_against_a_walk(tmp_path, request,
                                                             record_property):
    # The paper finds sit-to-stand steadier than walking: the model reproduces it since the
    # profile estimates the knee (docs/knee.md), and the estimate in stance passes here, where
    # the knee above the tables follows the hip one for one
    verdict = sit_to_stand(RunRequest(tmp_path, 8.0))
    record_measurements(record_property, verdict)
    check_baseline(request, "knee-sit-to-stand", verdict, tmp_path)
    assert verdict.passed, failed_rows(verdict.measurements)
    ratio = by_name(verdict)["tracking error rms over walking's (same seed)"]
    assert ratio.value < 1 and ratio.low == 0.0 and ratio.high == 1.0
    assert "knee estimate error in swing (rms)" not in by_name(verdict)  # both feet loaded


def test_garbage_on_the_gui_link_is_counted_and_the_control_loop_does_not_see_it(
        tmp_path, request, record_property):
    verdict = gui_fault(RunRequest(tmp_path, 4.0), at=2.5)
    record_measurements(record_property, verdict)
    check_baseline(request, "knee-gui-fault", verdict, tmp_path)
    measured = by_name(verdict)
    assert only_the_estimate_failed(verdict.measurements), failed_rows(verdict.measurements)
    assert measured["telemetry resyncs + CRC errors"].value >= 1
    assert measured["CAN traffic identical to a clean run (same seed)"].value == 1


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_one_seed_gives_the_same_bus_log_and_serial_log_byte_for_byte(tmp_path):
    runs = []
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        run_knee(KneeSetup("walk", duration_s=2.5, seed=7), tmp_path / name)
        runs.append((digest(tmp_path / name / "run.blf"), digest(tmp_path / name / "gui.bin")))
    assert runs[0] == runs[1]
    (tmp_path / "c").mkdir()
    run_knee(KneeSetup("walk", duration_s=2.5, seed=8), tmp_path / "c")
    assert digest(tmp_path / "c" / "gui.bin") != runs[0][1]  # the seed does reach the wearer


def test_a_controller_too_slow_for_its_1_ms_cycle_overruns_says_so_and_fails(tmp_path):
    """The main controller with 170,000 cycles more a cycle (0.85 ms at 200 MHz on top of its
    150 us and the encoders' 72 us: more than its 1 ms): the verdict's overrun row fails, and
    its telemetry frames carry FLAG_OVERRUN, which the default controller's never do."""
    from bench.systems.knee.host import read_serial_log
    from firmware_emulators.firmware.knee import telemetry as T

    def flags(workdir: Path) -> list[int]:
        _, data = read_serial_log(workdir / "gui.bin")
        return [sample.flags for sample in T.StreamDecoder().feed(bytes(data))]

    for name in ("slow", "normal"):
        (tmp_path / name).mkdir()
    slow = walk(RunRequest(tmp_path / "slow", 3.7),
                variant={"main_params": (("extra_cycles", "170000"),)})
    overruns = by_name(slow)["main controller overruns"]
    assert not overruns.passed and overruns.value > 100
    slow_flags = flags(tmp_path / "slow")
    assert len(slow_flags) > 50
    assert all(f & T.FLAG_OVERRUN for f in slow_flags[5:])
    walk(RunRequest(tmp_path / "normal", 3.7))
    assert not any(f & T.FLAG_OVERRUN for f in flags(tmp_path / "normal"))
