"""The fault campaign: a short matrix as a pytest parametrisation (the plugin's fault_cells,
one cell per system, each judged by its system's reactions), and the command line's table,
exit code and JUnit file, with two cells at once."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from bench.errors import ConfigError
from bench.faults.campaign import run_cell
from bench.faults.matrix import Cell, default_matrix, load_matrix
from bench.pytest_plugin import fault_cells

SHORT = Path(__file__).with_name("short_matrix.toml")


@pytest.mark.parametrize("cell", fault_cells("palexo", SHORT))
def test_each_system_reacts_to_its_cell(cell: Cell) -> None:
    result = run_cell(cell)
    assert result.error is None
    reactions = result.reactions(cell.faults[0].text)
    assert reactions and all(r.passed for r in reactions), reactions
    assert result.passed and result.summary()["verdict"] == "pass"


def test_the_command_line_tabulates_fails_and_writes_junit(tmp_path: Path) -> None:
    cells = tmp_path / "cells.toml"
    cells.write_text('[[cell]]\nscenario = "palexo-squat"\nfaults = ["crash:AngleL3@2"]\n'
                     'duration = 3.2\n\n[[cell]]\nscenario = "knee-walk"\n'
                     'faults = ["babble:knee@2+0.1"]\nduration = 3.7\n')
    junit = tmp_path / "campaign.xml"
    done = subprocess.run([sys.executable, "-m", "bench", "campaign", "palexo", "--faults",
                           str(cells), "--jobs", "2", "--junitxml", str(junit)],
                          capture_output=True, text=True, timeout=300,
                          env={"COLUMNS": "200", "PATH": os.environ["PATH"]})
    # a babbling idiot on KNEE's one line hides both nodes' reports until it stops
    assert done.returncode == 1, done.stdout + done.stderr
    assert "campaign palexo: 1 of 2 cells passed" in done.stdout
    rows = [line for line in done.stdout.splitlines() if line.startswith("│")]
    assert any("crash:AngleL3@2" in r and "yes" in r and "met" in r and "pass" in r
               for r in rows)
    assert any("babble:knee@2+0.1" in r and "not met" in r and "FAIL" in r for r in rows)
    suite = ET.parse(junit).getroot().find("testsuite")
    assert suite is not None and (suite.get("tests"), suite.get("failures")) == ("2", "1")
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert cases["crash:AngleL3@2"].find("failure") is None
    failure = cases["babble:knee@2+0.1"].find("failure")
    assert failure is not None and "flags the EHA as lost" in (failure.text or "")


def test_every_default_matrix_covers_every_kind_and_parses() -> None:
    from bench.bus.fault_spec import KINDS

    for system in ("palexo", "knee", "transp"):
        kinds = {fault.kind for cell in default_matrix(system) for fault in cell.faults}
        lacks = {"encoder"} if system == "transp" else set()  # its joints read potentiometers
        # a serial link's faults are judged by what reads it (knee-gui-fault's resync and
        # gap counts), not by a reaction on the CAN bus: not in the matrices
        serial = {"serial-garbage", "serial-drop"}
        assert kinds == set(KINDS) - lacks - serial, system


@pytest.mark.parametrize(("text", "says"), [
    ('[[cell]]\nscenario = "nope"\nfaults = ["crash:A@1"]\n', "scenario 'nope': choose one"),
    ('[[cell]]\nscenario = "palexo-squat"\nfaults = "crash:A@1"\n', "faults = ["),
    ('[[cell]]\nscenario = "palexo-squat"\nfaults = ["crash:A"]\n', "write KIND:TARGET@TIME"),
    ('[[cell]]\nscenario = "palexo-squat"\nfaults = ["crash:A@1"]\nduration = -1\n',
     "duration is a positive number"),
    ('cell = 3\n', "give the cells as [[cell]] tables"),
    ('[[cell\n', "not valid TOML"),
])
def test_a_bad_matrix_file_is_one_clear_error(tmp_path: Path, text: str, says: str) -> None:
    path = tmp_path / "cells.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as error:
        load_matrix(path)
    assert says in str(error.value) and str(path) in str(error.value)


def test_a_campaign_killed_with_sigkill_leaves_no_worker_running(tmp_path: Path) -> None:
    """Before, ``campaign --jobs 2`` killed with SIGKILL left its pool's workers running their
    cells for 30 s and more; now each worker, and what it started, dies with the campaign."""
    import signal
    import time

    import psutil

    from hil_tests.helpers import still_running_after

    cells = tmp_path / "cells.toml"
    cells.write_text("".join(f'[[cell]]\nscenario = "knee-walk"\nfaults = ["crash:Eha@{t}"]\n'
                             'duration = 10\n\n' for t in (2, 3)))
    campaign = subprocess.Popen([sys.executable, "-m", "bench", "campaign", "knee", "--faults",
                                 str(cells), "--jobs", "2"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL,
                                env={**os.environ, "TMPDIR": str(tmp_path)})
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # both workers, each with its run's kernel
            children = psutil.Process(campaign.pid).children(recursive=True)
            if sum("-m bench bus" in " ".join(c.cmdline()) for c in children
                   if c.is_running()) >= 2:
                break
            time.sleep(0.1)  # a poll for a condition, with the deadline above; no timing
        else:
            raise AssertionError("the campaign's runs did not start")
        campaign.send_signal(signal.SIGKILL)
        campaign.wait(10)
    finally:
        if campaign.poll() is None:
            campaign.kill()
            campaign.wait()
    alive = still_running_after(children, 3)
    names = [" ".join(c.cmdline()[:4]) for c in alive if c.is_running()]
    for child in alive:
        with contextlib.suppress(psutil.NoSuchProcess):
            child.kill()
    for left in tmp_path.glob("hil-*"):  # nobody was left to remove the runs' directories
        shutil.rmtree(left)
    assert not alive, names
