"""``hil-bench replay``: a log played back in virtual time reproduces itself byte for byte."""

from __future__ import annotations

from pathlib import Path

from bench.demo import run_demo
from bench.procs import Child
from hil_tests.conftest import KernelFactory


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
