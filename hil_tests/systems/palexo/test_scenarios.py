"""The PALExo experiments on the full network (16 boards, the plant, the host, two lines), in
virtual time: the paper's results in kind, the timing of every run, node supervision.

Runs are short (3 s of bus time, measured after the first second) to keep the suite in
minutes; each scenario's verdict must pass as a whole, and the comparisons between runs are the
paper's orderings.
"""

from __future__ import annotations

import json
from pathlib import Path

import can
import pytest

from bench.bus.fault_spec import parse_fault
from bench.errors import BenchError
from bench.systems.palexo import scenarios as palexo
from bench.systems.palexo.friction_fit import Fit
from bench.systems.palexo.identify import model_error
from bench.systems.palexo.scenarios import decode_run
from bench.systems.palexo.system import Setup, identified_friction, run_network
from bench.systems.request import RunRequest
from bench.timing.baseline import compare, load
from bench.verdict import Verdict
from firmware_emulators.firmware.palexo.network import LINES
from firmware_emulators.stribeck import PAPER_FRICTION
from hil_tests.baseline_check import BASELINES, Recorder, check_baseline, record_measurements

pytestmark = pytest.mark.slow
DURATION = 3.0


def peak(verdict: Verdict, name: str) -> float:
    return verdict.get(name).value


def assert_passed(verdict: Verdict) -> None:
    failed = [f"{m.name} = {m.value:g} {m.unit} (limits {m.limits})"
              for m in verdict.failures()]
    assert not failed, f"{verdict.scenario} {verdict.options}: " + "; ".join(failed)


def test_swing_following(tmp_path: Path, request: pytest.FixtureRequest,
                         record_property: Recorder) -> None:
    """The three laws follow the swing within the SEM's soft stage; with the observer the
    force is smaller over the whole following (rms) and its peak is in the paper's band. Which
    law has the smallest *peak* is not robust in this model (the three lie within 0.5 N:
    docs/palexo.md), so it is not asserted. The motor current's jitter has two causes, told
    apart by switching the friction compensation off: most of it is the compensation flipping
    sign at each reversal (the identified model's +-88 N at rest), and what is left is the
    law's own switching, where the observer's small gain (Eq. 34) jitters a third as much as
    Eq. 25's sgn(s) with its gain above the disturbance bound."""
    runs = {}
    for controller in ("pid", "smc", "smc-dob"):
        (tmp_path / controller).mkdir()
        runs[controller] = palexo.swing(RunRequest(tmp_path / controller, DURATION), controller)
        record_measurements(record_property, runs[controller])
        assert_passed(runs[controller])
        check_baseline(request, f"palexo-swing-{controller}", runs[controller],
                       tmp_path / controller)
    bare = {}
    for controller in ("smc", "smc-dob"):
        (tmp_path / f"{controller}-bare").mkdir()
        bare[controller] = palexo.swing(RunRequest(tmp_path / f"{controller}-bare", DURATION),
                                        controller, compensation="none")
    force = {c: peak(v, "SEM peak |force| (left leg)") for c, v in runs.items()}
    rms = {c: peak(v, "SEM force rms (left leg)") for c, v in runs.items()}
    jitter = {c: peak(v, "motor current jitter (left leg)") for c, v in runs.items()}
    own = {c: peak(v, "motor current jitter (left leg)") for c, v in bare.items()}
    assert rms["smc-dob"] < 0.8 * rms["smc"], rms
    assert force["smc-dob"] <= 7.7, force  # the paper's band
    for controller in ("smc", "smc-dob"):  # the compensation's flips: most of the jitter
        assert jitter[controller] > 4 * own[controller], (jitter, own)
    assert own["smc-dob"] < 0.5 * own["smc"], own  # the law's own switching
    # Eq. 25's sgn(s) still jitters more than the PID, whose speed command goes through the
    # drivers' velocity loop (and which the compensation does not enter)
    assert own["smc"] > 3 * jitter["pid"], (own, jitter)
    timing = runs["smc"]
    assert timing.get("master loop period").value == pytest.approx(4.0, abs=1e-4)
    assert timing.get("master loop overruns").value == 0


def test_friction_identified_through_the_emulated_cylinder(
        tmp_path: Path, record_property: Recorder) -> None:
    """palexo-identify measures 50 constant speeds through the master, the driver's velocity
    loop and the cylinder, and fits Eq. 36: what it writes is the committed model the master
    compensates with, and it is closer to the plant's true friction than the paper's own Eq. 42
    (which this cylinder, a different unit, does not follow)."""
    written = tmp_path / "identified.json"
    verdict = palexo.identify(RunRequest(tmp_path), written)
    record_measurements(record_property, verdict)
    assert_passed(verdict)
    assert verdict.get("constant-speed segments measured").value == 50
    got = json.loads(written.read_text())
    committed = identified_friction()
    # The same measurements give the same fit to about 1e-9: least squares runs on the CPU's
    # BLAS kernels, and OpenBLAS's Haswell, Zen and Sandybridge kernels gave fits up to 2e-9
    # apart (relative) on this scenario's data. A real change is far larger: on synthetic data
    # of the same form (bench.systems.palexo.friction_fit.synthetic), one point moved by 1e-6
    # moved the fit by 1e-6, so a changed measurement fails here.
    assert committed is not None and got["lsq"] == pytest.approx(committed, rel=1e-7)
    error = verdict.get("lsq: largest error against the plant's true friction").value / 100
    paper = model_error(Fit(PAPER_FRICTION, 0.0, 0.0, 0.0, "paper"))
    assert error < paper, (error, paper)


def test_friction_compensation_ordering(tmp_path: Path, request: pytest.FixtureRequest,
                                        record_property: Recorder) -> None:
    runs = {}
    for mode in ("none", "constant", "identified"):
        (tmp_path / mode).mkdir()
        runs[mode] = palexo.friction(RunRequest(tmp_path / mode, DURATION), mode)
        record_measurements(record_property, runs[mode])
        assert_passed(runs[mode])
        check_baseline(request, f"palexo-friction-{mode}", runs[mode], tmp_path / mode)
    force = {m: peak(v, "peak SEM compression force") for m, v in runs.items()}
    assert force["none"] > force["constant"] > force["identified"], force
    # The paper's reductions in kind: a constant level removes about half (66 of 124.2 N),
    # the identified function most of it (16 of 124.2 N).
    assert 0.3 < force["constant"] / force["none"] < 0.7, force
    assert force["identified"] < 0.3 * force["constant"], force


def test_squat_the_wearer_bears_less_with_the_exoskeleton(
        tmp_path: Path, request: pytest.FixtureRequest, record_property: Recorder) -> None:
    """At every load the wearer carries (the paper's 25, 45, 66 kg), the scale reads less with
    the exoskeleton than without it (the paper: 85.7 against 106.8 kg at 25 kg); at 0 kg it
    reads more, as in the paper (85.2 against 79.5 kg): the chains do not carry all of the
    exoskeleton's own upper body."""
    scale = {}
    for kg in (0.0, 25.0, 45.0, 66.0):
        (tmp_path / str(kg)).mkdir()
        verdict = palexo.squat(RunRequest(tmp_path / str(kg), DURATION), kg)
        record_measurements(record_property, verdict)
        assert_passed(verdict)
        if kg == 66.0:
            check_baseline(request, "palexo-squat-66", verdict, tmp_path / str(kg))
        scale[kg] = (verdict.get("scale reading (mean)").value,
                     verdict.get("scale reading without the exoskeleton (mean)").value)
    for kg in (25.0, 45.0, 66.0):
        assert scale[kg][0] < scale[kg][1], scale
    assert scale[0.0][0] > scale[0.0][1], scale


def test_walk_reports_foot_pressure_and_jolt(tmp_path: Path, request: pytest.FixtureRequest,
                                             record_property: Recorder) -> None:
    verdict = palexo.walk(RunRequest(tmp_path, 4.0), 25.0)
    record_measurements(record_property, verdict)
    assert_passed(verdict)
    check_baseline(request, "palexo-walk-25", verdict, tmp_path)
    assert verdict.get(
        "jolt at stance/swing switching").value > 0


def test_a_silent_node_puts_the_master_in_its_safe_state(tmp_path: Path) -> None:
    """AngleL3 (node 6) stops at 1.5 s: 3 cycles later the master zeroes and disables every
    motor command and MasterStatus names node 6."""
    run = run_network(Setup("swing", "swing_following", duration_s=2.2),
                      RunRequest(tmp_path, faults=(parse_fault("silent:AngleL3@1.5"),)))
    _, decoded = decode_run(run)
    status = decoded[LINES["L"]]["MasterStatus"]
    safe = status.signals["SafeState"] == 1
    assert safe.any() and not safe[status.timestamps < 1.5].any()
    first = status.timestamps[safe][0]
    assert 1.512 <= first <= 1.54
    assert set(status.signals["FaultNode"][safe]) == {6}
    for side in ("L", "R"):
        for k in (1, 2):
            cmd = decoded[LINES[side]][f"MotorCommand_Motor{side}{k}"]
            late = cmd.timestamps > first
            assert late.any()
            assert (cmd.signals["Enable"][late] == 0).all()
            assert (cmd.signals["CurrentCommand"][late] == 0).all()


def test_two_runs_with_one_seed_log_the_same_frames(tmp_path: Path) -> None:
    logs, files = [], []
    for k in (1, 2):
        (tmp_path / str(k)).mkdir()
        run = run_network(Setup("friction", "friction_test", "pid", "identified",
                                duration_s=1.5), tmp_path / str(k))
        with can.LogReader(str(run.log_path)) as reader:
            logs.append([(m.timestamp, m.channel, m.arbitration_id, bytes(m.data))
                         for m in reader])
        files.append(run.log_path.read_bytes())
    assert len(logs[0]) > 5_000
    assert logs[0] == logs[1]
    assert files[0] == files[1]  # the BLF files themselves, byte for byte


def test_baseline_catches_a_master_loop_one_ms_slower(tmp_path: Path) -> None:
    """A firmware variant with 1 ms more computation per master cycle (150,000 cycles at
    150 MHz): the comparison with the committed baseline fails and names the fields."""
    slow = palexo.friction(RunRequest(tmp_path, DURATION), "identified",
                           variant={"master_extra_cycles": 150_000})
    differences = {d.field: d for d in compare(slow.report, load(
        BASELINES / "palexo-friction-identified.json"))}
    chain = "chains.Info_InfoL->MotorCommand_MotorL1.p99_ms"
    assert chain in differences
    added = differences[chain].new - differences[chain].baseline
    assert 1.0 - 1e-6 <= added < 1.1  # the 1 ms, plus what the later frames now queue behind
    assert "boards.Master.cpu_load_percent" in differences
    assert str(differences[chain]).startswith(f"{chain}: baseline ")
    # and its own verdict fails, on the measurements the design budget bounds
    assert not slow.passed
    assert {m.name for m in slow.failures()} >= {
        "latest motor command within the cycle", "master CPU load",
        "latency Info_InfoL -> MotorCommand_MotorL1 (p99)",
        "latency MotorCommand_MotorL1 -> MotorStatus_MotorL1 (p99)"}


def test_a_board_that_dies_at_start_is_named(tmp_path: Path) -> None:
    """The master is given a friction model that is not one: its firmware fails in setup, and
    the run ends at once with one error naming the board and showing why, nothing left
    running."""
    setup = Setup("friction", "friction_test", "pid", duration_s=2.0,
                  node_params=(("Master", "friction", "1,2,x"),))
    with pytest.raises(BenchError, match=r"board Master: friction='1,2,x': give the 8 numbers"):
        run_network(setup, tmp_path)


def test_the_main_job_fails_when_the_master_compensates_no_better_than_a_constant(
        tmp_path: Path) -> None:
    """The README's first command judges the closed loop, not only its timing: a master that
    compensates a constant level where the identified model was asked for leaves half of the
    friction in the hand, and the verdict fails on that row alone."""
    verdict = palexo.friction(RunRequest(tmp_path, DURATION), "identified",
                              variant={"compensation": "constant"})
    assert [m.name for m in verdict.failures()] == [
        "peak SEM force over the uncompensated friction"]
    assert 0.25 < verdict.get("peak SEM force over the uncompensated friction").value < 0.75
