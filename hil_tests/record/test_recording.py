"""Rerun recordings of scenario runs, read back headless: the layout, exactly one row per
frame on the bus for every signal, a footer that ``rerun rrd verify`` accepts, and what is
left of a run that was killed or terminated."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import can
import pytest

from bench.bus.fault_spec import parse_fault
from bench.record.readback import chunks, last_bus_time_s, rows_per_entity
from bench.record.spec import RecordSpec
from bench.systems.palexo import scenarios as palexo
from bench.systems.request import RunRequest
from firmware_emulators.firmware.palexo.network import LINES, database

pytestmark = pytest.mark.slow


def rerun_cli(*args: str, home: Path) -> subprocess.CompletedProcess[str]:
    """The ``rerun`` CLI next to this interpreter, with its own (analytics-off) config."""
    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(home / ".config"),
           "XDG_DATA_HOME": str(home / ".data")}
    tool = str(Path(sys.executable).with_name("rerun"))
    subprocess.run([tool, "analytics", "disable"], env=env, capture_output=True, timeout=60)
    return subprocess.run([tool, *args], env=env, capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    work = tmp_path_factory.mktemp("recorded")
    rrd = work / "run.rrd"
    verdict = palexo.walk(RunRequest(work, 2.0, record=RecordSpec(rrd)), 25.0)
    assert verdict.measurements
    return rrd, work / "run.blf"


def test_every_signal_has_one_row_per_frame_on_the_bus(recorded: tuple[Path, Path]) -> None:
    rrd, blf = recorded
    rows = rows_per_entity(rrd)
    frames: Counter[tuple[str, int]] = Counter()
    selected: Counter[tuple[str, str, str]] = Counter()  # a multiplexed signal: frames selecting it
    names = list(LINES.values())
    with can.LogReader(str(blf)) as reader:
        for msg in reader:
            if not msg.is_error_frame:
                line = names[msg.channel]
                frames[(line, msg.arbitration_id)] += 1
                spec = database(line).get_message_by_frame_id(msg.arbitration_id)
                if spec.is_multiplexed():
                    selected.update((line, spec.name, name) for name in spec.decode(msg.data))
    checked = 0
    for line in names:
        for spec in database(line).messages:
            count = frames[(line, spec.frame_id)]
            for sig in spec.signals:
                expected = (selected[(line, spec.name, sig.name)] if sig.multiplexer_ids
                            else count)
                assert rows[f"/can/{line}/{spec.name}/{sig.name}"] == expected, (
                    spec.name, sig.name)
                checked += 1
    assert checked >= 100  # every signal of both DBCs
    assert rows["/can/palexo.left/Info_InfoL/SemForceFront"] == 499  # 4 ms .. 1996 ms


def test_layout_has_stats_nodes_plant_events_and_world(recorded: tuple[Path, Path]) -> None:
    rows = rows_per_entity(recorded[0])
    for line in LINES.values():
        assert rows[f"/can/{line}/stats/load_percent"] == 20  # 100 ms buckets over 2 s
        assert rows[f"/can/{line}/stats/frames_per_s"] == 20
    for path in ("/nodes/Master/cpu_load_percent", "/nodes/MotorL1/overruns",
                 "/nodes/Master/can_B/error_state",
                 "/can/palexo.left/stats/max_queue_delay_us/Info_InfoL",
                 "/plant/scale_kg", "/plant/MotorL1/sem_force", "/world/left/leg",
                 "/world/right/chains"):
        assert rows[path] > 0, path
    assert rows["/plant/scale_kg"] == 2000  # the state after each 1 ms step, 1 to 2000 ms
    assert rows["/world/left/leg"] == 100  # 50 Hz over the 2 s
    assert rows["/events"] >= 20  # the run, each phase switch, each measurement, the verdict


def test_rerun_verifies_a_normal_recording(recorded: tuple[Path, Path], tmp_path: Path) -> None:
    out = rerun_cli("rrd", "verify", str(recorded[0]), home=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr


def start_run(rrd: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "bench", "run", "palexo-friction", "--duration", "30",
         "--record", str(rrd)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
        env={**os.environ, "TMPDIR": str(rrd.parent)})  # what a killed run cannot remove


SEM_FRONT = "/can/palexo.left/Info_InfoL/SemForceFront"


def wait_for_data(rrd: Path, proc: subprocess.Popen[bytes], bus_s: float,
                  rows: int = 0) -> tuple[float, int]:
    """Poll the growing file until it holds ``bus_s`` of bus time and ``rows`` rows of
    ``SEM_FRONT`` (entities reach the disk in chunks of their own, not in step); both."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before it was stopped"
        if rrd.exists() and rrd.stat().st_size > 100_000:
            try:
                reached, have = last_bus_time_s(rrd), rows_per_entity(rrd)[SEM_FRONT]
            except (ValueError, OSError, RuntimeError):  # caught mid-write: read again
                reached, have = 0.0, 0
            if reached >= bus_s and have >= rows:
                return reached, have
        time.sleep(0.3)
    raise AssertionError("the recording did not grow")


def test_a_killed_run_leaves_a_readable_recording(tmp_path: Path) -> None:
    rrd = tmp_path / "killed.rrd"
    proc = start_run(rrd)
    try:
        seen, seen_rows = wait_for_data(rrd, proc, 1.0, rows=249)  # 1 s of a 250 Hz frame
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the run and every process it started
        proc.wait(timeout=30)
    # everything on disk before the kill is still there and readable
    assert last_bus_time_s(rrd) >= seen
    assert rows_per_entity(rrd)[SEM_FRONT] >= seen_rows >= 249
    # a run killed with all its processes cannot remove its temporary files (its TMPDIR was
    # pointed here): they are there, and the test removes them
    left = sorted(tmp_path.glob("hil-*"))
    assert {p.name.split("-")[1] for p in left} == {"run", "system"}
    for path in left:
        shutil.rmtree(path)


def test_a_terminated_run_closes_its_recording(tmp_path: Path) -> None:
    rrd = tmp_path / "terminated.rrd"
    proc = start_run(rrd)
    try:
        wait_for_data(rrd, proc, 1.0)
        proc.send_signal(signal.SIGTERM)  # the run only: it stops its own children
        assert proc.wait(timeout=60) == 130
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    out = rerun_cli("rrd", "verify", str(rrd), home=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def wait_for_port(port: int, server: subprocess.Popen[bytes], timeout: float = 30.0) -> None:
    """Until the server accepts connections on ``port``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert server.poll() is None, "the Rerun server exited"
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            time.sleep(0.05)
    raise AssertionError(f"nothing listens on port {port}")


def wait_for_group_end(pgid: int, timeout: float = 30.0) -> None:
    """Until no process of the group is left (the binary closes its file after the wrapper)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    os.killpg(pgid, signal.SIGKILL)
    raise AssertionError(f"process group {pgid} did not end")


def test_connect_streams_to_a_running_viewer(tmp_path: Path) -> None:
    """A headless Rerun server on loopback (``rerun --save``) stands in for a viewer:
    ``--connect`` streams the run to it, and it holds the same rows as a recorded file."""
    port = free_port()
    received = tmp_path / "received.rrd"
    home = tmp_path / "home"
    rerun_cli("analytics", "disable", home=home)
    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(home / ".config"),
           "XDG_DATA_HOME": str(home / ".data")}
    # the `rerun` script starts the real binary as its child: a session of its own, so that
    # both are stopped together
    server = subprocess.Popen([str(Path(sys.executable).with_name("rerun")), "--bind",
                               "127.0.0.1", "--port", str(port), "--save", str(received)],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    try:
        wait_for_port(port, server)
        local = tmp_path / "local.rrd"
        out = subprocess.run([sys.executable, "-m", "bench", "run", "palexo-friction",
                              "--duration", "4", "--record", str(local), "--connect",
                              f"rerun+http://127.0.0.1:{port}/proxy"],
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stdout + out.stderr
        signals = {k: v for k, v in rows_per_entity(local).items() if k.startswith("/can/")}
        assert len(signals) > 100
        deadline = time.monotonic() + 30
        remote: Counter[str] = Counter()
        while time.monotonic() < deadline:  # the server writes what it received as it goes
            with contextlib.suppress(ValueError, OSError, RuntimeError):  # read mid-write: again
                remote = rows_per_entity(received)
            if {k: remote[k] for k in signals} == signals:
                break
            time.sleep(0.2)
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=30)
        wait_for_group_end(server.pid)
    assert {k: remote[k] for k in signals} == signals


def test_a_fault_is_an_event(tmp_path: Path) -> None:
    """AngleL3 falls silent at 1.5 s: the recording's event log says the master went to its
    safe state and names node 6, at the bus time MasterStatus first said so."""
    rrd = tmp_path / "fault.rrd"
    verdict = palexo.swing(RunRequest(tmp_path, 2.2, faults=(parse_fault("silent:AngleL3@1.5"),),
                                      record=RecordSpec(rrd)), "smc")
    assert verdict.passed  # judged by PALExo's reactions to the fault, which it met
    texts = []
    for chunk in chunks(rrd):
        if str(chunk.entity_path) == "/events":
            batch = chunk.to_record_batch()
            texts += batch.column("TextLog:text").flatten().to_pylist()
    assert any(t == "master in its safe state: node 6 silent" for t in texts), texts
    assert any(t.endswith("PASS") for t in texts)
