"""The TRANSP scenarios end to end: transparent against exo-off (the paper's claim in kind,
with a committed baseline), the report's stable names and the recording through the CLI, the
five-subject comparison with its statistics, determinism, and bad options caught before
anything runs."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from dataclasses import replace

import pytest

from bench.record.readback import rows_per_entity
from bench.systems.request import RunRequest
from bench.systems.transp.compare import compare
from bench.systems.transp.friction import friction
from bench.systems.transp.identify import duration_s as identification_s
from bench.systems.transp.scenarios import walk
from bench.systems.transp.step import step
from bench.systems.transp.system import TranspSetup, run_transp
from firmware_emulators.plant.transp.exo_model import TABLE1
from hil_tests.baseline_check import check_baseline, record_measurements

pytestmark = pytest.mark.timeout(600)
JOINTS = ("hip", "knee", "ankle")


def by_name(verdict):
    return {m.name: m for m in verdict.measurements}


def failures(verdict):
    return [(m.name, m.value, m.limits) for m in verdict.measurements if m.passed is False]


def test_transparent_is_well_below_exo_off_and_the_ankle_is_reduced_least(
        tmp_path, request, record_property):
    verdict = walk(RunRequest(tmp_path, 8.0), mode="transparent")
    record_measurements(record_property, verdict)
    check_baseline(request, "transp-walk-transparent", verdict, tmp_path)
    assert verdict.passed, failures(verdict)
    measured = by_name(verdict)
    ratios = [measured[f"RMS tau_HRI transparent / exo-off, {j}"].value for j in JOINTS]
    assert max(ratios[:2]) < 0.5 and ratios[2] == max(ratios)
    assert measured["host cycles late"].value == 0
    assert measured["host loop period"].value == pytest.approx(2.0, abs=1e-3)


def test_exo_off_from_the_cli_reports_stable_names_and_records_the_legs(tmp_path):
    report, rrd = tmp_path / "report.json", tmp_path / "walk.rrd"
    done = subprocess.run(
        [sys.executable, "-m", "bench", "run", "transp-walk", "--mode", "exo-off", "--cadence",
         "100", "--duration", "4", "--report", str(report), "--record", str(rrd)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads(report.read_text())
    values = {m["name"]: m for m in data["measurements"]}
    for joint in JOINTS:
        for stat in ("rms", "peak"):
            entry = values[f"{joint}: interaction torque {stat.replace('rms', 'RMS')}"]
            assert entry["unit"] == "N m" and entry["value"] > 1.0  # the device is felt
    joint_frames = data["timing"]["lines"]["transp"]["messages"]["Joint_HipLeft"]["count"]
    assert joint_frames >= 1890  # 500 Hz from 0.2 s on
    rows = rows_per_entity(rrd)
    for side in ("left", "right"):
        assert rows[f"/world/{side}/wearer"] > 100 and rows[f"/world/{side}/exoskeleton"] > 100
        assert rows[f"/host/{side}/knee/hri"] > 0
    assert any(path.startswith("/plant/left_knee_hri") for path in rows)
    assert rows["/gait/left/heel_x"] == rows["/gait/right/heel_y"] > 3000  # the plant's 1 kHz
    assert any("/can/transp/" in path and "Joint_KneeLeft" in path for path in rows)


def test_compare_runs_five_subjects_with_the_papers_tests(tmp_path, request, record_property):
    verdict = compare(RunRequest(tmp_path, 8.0))
    record_measurements(record_property, verdict)
    # its results (fifteen runs, no one report) and the fifteen runs' logs
    check_baseline(request, "transp-compare", verdict, tmp_path)
    measured = by_name(verdict)
    for joint in JOINTS:
        assert measured[f"{joint}: paired t-test, transparent < exo-off (p)"].value < 0.05
        # the paper's premise for its t-test: no evidence against normal paired differences
        normal = measured[f"{joint}: Shapiro-Wilk of the differences (p)"]
        assert 0.05 < normal.value <= 1 and normal.note.startswith("W = ")
    mean_mass = measured["subjects' mass (mean)"].value
    assert 55 < mean_mass < 90  # drawn from 72.2 +- 12.1 kg
    for param in ("stride_length_m", "cadence_steps_min", "stance_pct"):
        assert {f"{param}_{c}" for c in ("exo_off", "transparent", "no_exo")} <= set(measured)
        assert f"p_{param}_exo_off_vs_transparent" in measured
    # The claims the model reproduces: the unpowered device shortens the stride and lowers the
    # step, the cadence (an input) and with it the speed and the temporal parameters differ
    # from walking free and not between the two modes. What it does not, today: the
    # transparent stride and step against walking free (1 % longer, 2.6 % higher in every
    # subject, which the paired test finds), because the wearer tracks its gait with unbounded
    # effort (docs/transparent.md; the wearer model is what the first part changes).
    assert [m.name for m in verdict.failures()] == [
        "claim: stride_length_m transparent = no_exo",
        "claim: step_height_m transparent = no_exo"]


def test_step_up_and_down_keeps_the_interaction_below_exo_off(tmp_path, request,
                                                             record_property):
    verdict = step(RunRequest(tmp_path))
    record_measurements(record_property, verdict)
    check_baseline(request, "transp-step", verdict, tmp_path)
    assert verdict.passed, failures(verdict)
    measured = by_name(verdict)
    assert measured["wearer's knee at the top of the lift"].value == pytest.approx(90, abs=3)
    assert all(measured[f"peak tau_HRI transparent / exo-off, {j}"].value < 0.5 for j in JOINTS)


def test_friction_identified_through_the_joints_finds_table_1(tmp_path, request,
                                                             record_property):
    verdict = friction(RunRequest(tmp_path, identification_s()))
    record_measurements(record_property, verdict)
    check_baseline(request, "transp-friction", verdict, tmp_path)
    assert verdict.passed, failures(verdict)
    measured = by_name(verdict)
    for joint, (tau_c, _, _, sigma) in TABLE1.items():  # within 15 % of the plant's truth
        assert measured[f"{joint}: identified tau_C"].value == pytest.approx(tau_c, rel=0.15)
        assert measured[f"{joint}: identified sigma"].value == pytest.approx(sigma, rel=0.15)


def digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_one_seed_one_run_and_waking_the_host_once_per_cycle_changes_nothing(tmp_path):
    setup = TranspSetup("transparent", duration_s=3.0, seed=3)
    runs = []
    for name, variant in (("a", setup), ("b", replace(setup, wake_on_last=False))):
        (tmp_path / name).mkdir()
        run_transp(variant, tmp_path / name)
        runs.append((digest(tmp_path / name / "run.blf"), digest(tmp_path / name / "truth.npz")))
    assert runs[0] == runs[1]
    (tmp_path / "c").mkdir()
    run_transp(replace(setup, seed=4), tmp_path / "c")
    assert digest(tmp_path / "c" / "truth.npz") != runs[0][1]  # the seed reaches the wearer


@pytest.mark.parametrize(("args", "says"), [
    (["transp-walk", "--duration", "5"], "give at least 7.54 s (3.2 strides at the cadence"),
    (["transp-walk", "--duration", "8", "--cadence", "40"], "give at least 9.60 s"),
    (["transp-walk", "--cadence", "200"], "--cadence 200: give 30 .. 130 steps per minute"),
    (["transp-walk", "--rate", "300"], "--rate 300: the plant steps every 1 ms"),
    (["transp-walk", "--mode", "fast"], "invalid choice: 'fast'"),
    (["transp-compare", "--duration", "4"], "give at least 7.54 s"),
    (["transp-step", "--duration", "3"], "give at least 4.00 s"),
    (["transp-friction", "--duration", "5"], "give at least 18.60 s (its schedule"),
    (["transp-friction", "--duration", "20"], "the identification's schedule sets it"),
])
def test_a_bad_option_is_one_error_before_anything_runs(args, says):
    done = subprocess.run([sys.executable, "-m", "bench", "run", *args], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == "" and says in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
