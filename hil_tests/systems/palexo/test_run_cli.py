"""``hil-bench run``, ``list`` and ``identify-friction`` as a user types them: verdict tables,
exit codes, logs in other formats, and one clear error for each mistake."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import can
import numpy as np
import pytest

from bench.cli.main import main
from bench.scenarios.registry import SCENARIOS
from bench.systems.palexo.friction_fit import synthetic
from bench.systems.request import RunRequest
from bench.verdict import Verdict


def bench(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", *args], capture_output=True,
                          text=True, timeout=timeout,
                          env={"COLUMNS": "200", "PATH": os.environ["PATH"]})


def test_list_names_every_scenario() -> None:
    out = bench("list")
    assert out.returncode == 0
    scenarios, systems = out.stdout.split("\n\nsystems built in (hil-bench run SYSTEM-...):\n")
    names = [line.split()[0] for line in scenarios.splitlines()]
    assert names == ["palexo-swing", "palexo-friction", "palexo-identify", "palexo-squat",
                     "palexo-walk", "palexo-smc-sim", "knee-walk", "knee-sit-to-stand",
                     "knee-threshold", "knee-gui-fault", "transp-walk", "transp-compare",
                     "transp-step", "transp-friction"]  # by system, in seeds.py's order
    assert systems.splitlines()[0].startswith("  palexo  the PALExo network")


def test_a_passing_scenario_exits_0_with_its_table() -> None:
    out = bench("run", "palexo-friction", "--duration", "4")
    assert out.returncode == 0, out.stderr
    assert "peak SEM force" in out.stdout and "palexo-friction: PASS" in out.stdout


def test_a_scenario_that_fails_a_papers_claim_exits_1_naming_the_row() -> None:
    # Eq. 25 as printed holds the error tighter than the observer's law in its first 0.2 s
    # (docs/palexo.md): the one row that fails
    out = bench("run", "palexo-smc-sim", "--observer", "off")
    assert out.returncode == 1, out.stderr
    failed = [line for line in out.stdout.splitlines() if "FAIL" in line and "│" in line]
    assert len(failed) == 1 and "max error with the observer over without" in failed[0]
    assert "palexo-smc-sim: FAIL" in out.stdout


def test_a_failing_verdict_exits_1(monkeypatch: pytest.MonkeyPatch,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    def failing(request: RunRequest, observer: str) -> Verdict:
        verdict = Verdict("palexo-smc-sim", {"observer": observer})
        verdict.add("max tracking error", 9.0, "mm", 0, 2.4)
        return verdict

    original = SCENARIOS["palexo-smc-sim"]
    monkeypatch.setitem(SCENARIOS, "palexo-smc-sim", replace(original, run=failing))
    assert main(["run", "palexo-smc-sim"]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "9" in out


@pytest.mark.parametrize("args, message", [
    (("run", "palexo-jump"), "invalid choice: 'palexo-jump'"),
    (("run", "palexo-swing", "--controller", "lqr"), "invalid choice: 'lqr'"),
    (("run", "palexo-squat", "--load", "10"), "invalid choice: 10.0"),
    (("run", "palexo-friction", "--duration", "1"), "palexo-friction: --duration 1: give at "
                                                     "least 3.51 s (the first second settles, "
                                                     "then one whole reciprocation (2.51 s)"),
    (("run", "palexo-squat", "--duration", "2"), "give at least 3.00 s"),
    (("run", "palexo-swing", "--duration", "nan"), "--duration nan: give a finite number"),
    (("run", "palexo-walk", "--duration", "inf"), "--duration inf: give a finite number"),
    (("run", "palexo-friction", "--log", "/nonexistent/dir/x.blf"), "no directory"),
    (("identify-friction", "/nonexistent.csv"), "no data file at /nonexistent.csv"),
    (("run", "palexo-identify", "--write-parameters", "/nonexistent/p.json"),
     "--write-parameters /nonexistent/p.json: no directory /nonexistent"),
])
def test_user_mistakes_get_one_clear_line(args: tuple[str, ...], message: str) -> None:
    out = bench(*args)
    assert out.returncode == 2
    assert message in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.slow
def test_log_in_asc_keeps_both_lines_and_the_report_is_json(tmp_path: Path) -> None:
    log, report = tmp_path / "run.asc", tmp_path / "report.json"
    out = bench("run", "palexo-friction", "--duration", "4", "--log", str(log),
                "--report", str(report), timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    with can.LogReader(str(log)) as reader:
        channels = {msg.channel for msg in reader}
    assert channels == {0, 1}  # ASC numbers channels: 0 = palexo.left, 1 = palexo.right
    data = json.loads(report.read_text())
    assert data["passed"] and data["options"] == {"compensation": "identified"}
    names = {m["name"] for m in data["measurements"]}
    assert "peak SEM compression force" in names
    left = data["timing"]["lines"]["palexo.left"]["messages"]["MotorCommand_MotorL1"]
    assert left["cycle_ms"] == 4 and left["period_mean_ms"] == pytest.approx(4.0, abs=1e-3)


def test_identify_friction_prints_both_methods(tmp_path: Path) -> None:
    speed, torque = synthetic(seed=2)
    data = tmp_path / "friction.csv"
    np.savetxt(data, np.column_stack([speed, torque]), delimiter=",",
               header="speed_rpm,torque", comments="")
    out = bench("identify-friction", str(data), "--method", "both", "--generations", "100")
    assert out.returncode == 0, out.stderr
    assert "lsq" in out.stdout and "ga" in out.stdout and "146.6" in out.stdout


@pytest.mark.slow
def test_a_run_of_the_shortest_duration_judges_no_empty_window(tmp_path: Path) -> None:
    """palexo-squat at its minimum (one whole squat after the settling second): every row has
    a value (at 2 s, before its minimum was declared, numpy warned of an empty mean and the
    verdict judged NaN rows)."""
    report = tmp_path / "report.json"
    out = bench("run", "palexo-squat", "--duration", "3", "--report", str(report), timeout=300)
    assert out.returncode in (0, 1), out.stdout + out.stderr
    assert "Mean of empty slice" not in out.stderr
    rows = json.loads(report.read_text())["measurements"]
    assert [m["name"] for m in rows if not math.isfinite(m["value"])] == []


@pytest.mark.slow
def test_a_scenarios_candump_log_names_both_lines(tmp_path: Path) -> None:
    log = tmp_path / "walk.log"
    out = bench("run", "palexo-walk", "--duration", "2.8", "--log", str(log), timeout=300)
    assert out.returncode in (0, 1), out.stdout + out.stderr
    with can.LogReader(str(log)) as reader:
        assert {msg.channel for msg in reader} == {"palexo.left", "palexo.right"}
