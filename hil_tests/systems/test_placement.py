"""Boards per process (``--placement``): every placement gives the same bus log and the same
plant truth, byte for byte, for each system; a packed process reports a crashing firmware as a
process of its own would, and the rest of the network runs on; mistakes are one line."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import can
import numpy as np
import pytest

from bench.bus.fault_spec import parse_fault
from bench.procs import Child, ChildGroup
from bench.systems.knee.system import KneeSetup, run_knee
from bench.systems.machine import MachineOptions
from bench.systems.model import Board
from bench.systems.palexo.system import Setup, run_network
from bench.systems.placement import board_groups, parse_placement
from bench.systems.request import RunRequest
from bench.systems.transp.system import TranspSetup, run_transp
from firmware_emulators.processes.board_jobs import BoardJob, write_jobs
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, drain
from hil_tests.systems.test_toml_systems import copy_example, up

SYSTEMS: dict[str, Callable[[RunRequest], Any]] = {
    "palexo": lambda request: run_network(Setup("squat", "squat", load=25.0, duration_s=1.2),
                                          request),
    "knee": lambda request: run_knee(KneeSetup("walk", duration_s=1.5), request),
    "transp": lambda request: run_transp(TranspSetup(duration_s=1.2), request),
}


@pytest.mark.parametrize("system", sorted(SYSTEMS))
def test_every_placement_gives_the_same_bytes(tmp_path: Path, system: str) -> None:
    runs = {}
    # the two ends: a process per board where the scheduler puts them, all in one on one CPU
    for placement, cpus in (("per-board", "all"), ("1", None)):
        work = tmp_path / placement
        work.mkdir()
        runs[placement] = SYSTEMS[system](
            RunRequest(work, machine=MachineOptions(placement=placement, cpus=cpus)))
    alone, packed = runs["per-board"], runs["1"]
    assert alone.kernel["cpus"] == sorted(os.sched_getaffinity(0))
    assert len(packed.kernel["cpus"]) == 1  # (virtual time's default: one CPU)
    assert alone.log_path.read_bytes() == packed.log_path.read_bytes()
    assert alone.boards == packed.boards  # every board's counters (CPU load, mailboxes)
    assert alone.truth.keys() == packed.truth.keys()
    for name, values in alone.truth.items():
        assert np.array_equal(values, packed.truth[name]), name
    assert alone.kernel["lines"] == packed.kernel["lines"]


def test_boards_are_grouped_by_line_one_process_per_cpu_by_default() -> None:
    boards = [Board(name, "f28335", "sampler", {"A": line})
              for name, line in (("b1", "right"), ("a1", "left"), ("a2", "left"),
                                 ("b2", "right"), ("c", "left"))]
    assert [[b.name for b in g] for g in board_groups(boards, "2")] == \
        [["a1", "a2", "c"], ["b1", "b2"]]
    assert [[b.name for b in g] for g in board_groups(boards, "per-board")] == \
        [[b.name] for b in boards]
    assert len(board_groups(boards, "9")) == 5  # never an empty process
    assert len(board_groups(boards, "1")) == 1
    assert parse_placement("04") == "4" and parse_placement("packed") == "packed"


def test_a_crash_in_a_packed_process_is_reported_and_the_rest_runs_on(
    start_kernel: KernelFactory, tmp_path: Path,
) -> None:
    kernel = start_kernel(participants=2, until_ns=100_000 * US)
    jobs = [BoardJob("f28335", "hil_tests.boards.firmware_samples:crash_after", "bad", 1,
                     can={"A": "test.line"}),
            BoardJob("f28335", "sampler", "good", 2, can={"A": "test.line"},
                     report=str(tmp_path / "good.json"))]
    write_jobs(tmp_path / "boards.json", kernel.socket_path, jobs)
    with ChildGroup() as group, can.Bus(interface="simcan", channel="test.line",
                                        socket=str(kernel.socket_path)) as bus:
        both = group.add(Child.python("boards", ["-m", "firmware_emulators.processes.packed",
                                                 str(tmp_path / "boards.json")]))
        kernel.wait(60)
        assert both.wait(30) == 3
        frames = drain(bus)
    assert "board bad (TMS320F28335): firmware" in both.output
    assert "raised at bus time 0.036000 s" in both.output  # as in a process of its own
    assert "RuntimeError: firmware bug" in both.output and "Traceback" in both.output
    assert [d["name"] for d in kernel.report()["departures"]] == ["bad"]
    assert {m.arbitration_id for m in frames if m.timestamp > 0.05} == {0x182}
    assert (tmp_path / "good.json").is_file()  # the survivor's report is written at the end


@pytest.mark.parametrize("value", ["0", "many", "-2"])
def test_a_wrong_placement_is_one_line(value: str) -> None:
    done = subprocess.run([sys.executable, "-m", "bench", "run", "palexo-squat", "--placement",
                           value], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"hil-bench run: error: --placement {value!r}: give per-board, packed, or a number "
        "of processes (1 or more)"]


def test_a_system_file_chooses_its_placement(tmp_path: Path) -> None:
    bad = copy_example(tmp_path, ("seed = 1\n", "seed = 1\nplacement = \"all\"\n"))
    done = up(str(bad))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1
    assert "placement: 'all': give \"per-board\", \"packed\" or a number" in done.stderr
    good = copy_example(tmp_path / "ok", ("seed = 1\n", "seed = 1\nplacement = 1\n"))
    done = up(str(good))
    assert done.returncode == 0, done.stdout + done.stderr


def test_boards_on_python_can_buses_are_packed_one_process_per_bus() -> None:
    # real time: the boards of a bus wake together; two processes would put one's frames a
    # cycle behind the other's on a busy machine
    boards = [Board(name, "f28335", "sampler", {"A": line})
              for name, line in (("b1", "right"), ("a1", "left"), ("a2", "left"),
                                 ("b2", "right"), ("c", "left"), ("d", "third"))]
    assert [[b.name for b in g] for g in board_groups(boards, "packed", on_buses=True)] == \
        [["a1", "a2", "c"], ["b1", "b2"], ["d"]]
    assert len(board_groups(boards, "per-board", on_buses=True)) == 6  # asked: as asked
    assert len(board_groups(boards, "1", on_buses=True)) == 1


def test_instants_taken_in_a_row_in_c_carry_what_one_instant_at_a_time_does(
        tmp_path: Path) -> None:
    """In virtual time the kernel takes the instants that only its lines take part in several
    at a time, in C; in a run with a fault scheduled it opens every instant itself, one at a
    time. Up to the fault (a board's crash near the end), both carry the same frames at the
    same bus times."""
    crash_s = 1.1
    frames = {}
    for name, faults in (("quiet", ()), ("one by one", (parse_fault(f"crash:MotorL1@{crash_s}"),))):
        work = tmp_path / name.replace(" ", "-")
        work.mkdir()
        run = SYSTEMS["palexo"](RunRequest(work, faults=faults))
        with can.LogReader(str(run.log_path)) as log:
            frames[name] = [(m.timestamp, m.channel, m.arbitration_id, bytes(m.data),
                             m.is_error_frame) for m in log if m.timestamp < crash_s]
    assert len(frames["quiet"]) > 1000
    assert frames["quiet"] == frames["one by one"]
