"""``hil-bench replay``: a log played back in virtual time reproduces itself byte for byte."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.demo import run_demo
from bench.procs import Child
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import drain


def test_replaying_a_log_reproduces_it_exactly(start_kernel: KernelFactory,
                                               tmp_path: Path) -> None:
    original = tmp_path / "original.log"
    run_demo(6, 0.1, seed=4, log_path=original, workdir=tmp_path)
    replayed = tmp_path / "replayed.log"
    # A listener on the line acknowledges the frames; bus time starts when the replayer joins.
    kernel = start_kernel("demo:1000000", participants=1, until_ns=100_000_000,
                          log_path=replayed)
    with Child.python("listener", ["-c", LISTENER, str(kernel.socket_path)]) as listener:
        listener.wait_for_line("listening", 30)
        replay = Child.python("replay", ["-m", "bench", "replay", str(original), "--line",
                                         "demo", "--socket", str(kernel.socket_path)])
        assert replay.wait(120) == 0, replay.output
        kernel.wait(60)
    assert "replayed" in replay.output
    assert replayed.read_bytes() == original.read_bytes()


LISTENER = """
import sys, can
with can.Bus(interface="simcan", channel="demo", socket=sys.argv[1]) as bus:
    print("listening", flush=True)
    while bus.recv(2.0) is not None:
        pass
"""


def two_channel_log(path: Path) -> Path:
    with can.Logger(str(path)) as log:
        for i in range(40):
            log(can.Message(timestamp=0.001 * i, arbitration_id=0x100 + i % 2,
                            is_extended_id=False, data=bytes([i]), channel=i % 2))
    return path


def test_a_two_line_log_goes_to_two_lines_and_the_replay_leaves_after_its_last_frame(
        start_kernel: KernelFactory, tmp_path: Path) -> None:
    log = two_channel_log(tmp_path / "two.blf")
    kernel = start_kernel("a:1000000", "b:1000000", log_path=tmp_path / "out.asc")  # no end
    sock = str(kernel.socket_path)
    with can.Bus(interface="simcan", channel="a", socket=sock) as a, \
            can.Bus(interface="simcan", channel="b", socket=sock) as b:
        replay = Child.python("replay", ["-m", "bench", "replay", str(log), "--line", "0=a",
                                         "--line", "1=b", "--socket", sock])
        assert replay.wait(60) == 0, replay.output  # leaves by itself: the kernel runs on
        assert "replayed 40 of 40 frames (0 -> a, 1 -> b)" in replay.output
        got_a, got_b = drain(a), drain(b)
    assert [m.data[0] for m in got_a] == list(range(0, 40, 2))
    assert [m.data[0] for m in got_b] == list(range(1, 40, 2))
    assert {m.arbitration_id for m in got_b} == {0x101}


def test_nothing_listening_ends_the_replay_with_one_error(start_kernel: KernelFactory,
                                                          tmp_path: Path) -> None:
    log = two_channel_log(tmp_path / "two.blf")
    kernel = start_kernel("a:1000000")
    replay = Child.python("replay", ["-m", "bench", "replay", str(log), "--line", "0=a",
                                     "--socket", str(kernel.socket_path)])
    assert replay.wait(60) == 2
    assert replay.output.splitlines()[-1].startswith(
        "hil-bench replay: error: no node acknowledges the replayed frames on a")
    assert "20 frame(s) on channels no --line names are not replayed" in replay.output


@pytest.mark.parametrize(("line", "needle"), [
    (["a"], "the log has channels 0, 1; say which goes where (--line 0=a)"),
    (["7=a"], "the log has no channel 7 (it has 0, 1)"),
    (["0=a", "0=b"], "channel 0 is given twice"),
    (["=a"], "write [CHANNEL=]LINE"),
])
def test_a_channel_mapping_mistake_is_one_line(tmp_path: Path, line: list[str],
                                                needle: str) -> None:
    log = two_channel_log(tmp_path / "two.blf")
    args = [arg for spec in line for arg in ("--line", spec)]
    done = subprocess.run([sys.executable, "-m", "bench", "replay", str(log), *args],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and needle in done.stderr, done.stderr
    assert done.stderr.startswith("hil-bench replay: error: --line")
    assert len(done.stderr.splitlines()) == 1
