"""Every long-running command stops cleanly on SIGINT, SIGTERM and SIGHUP: no traceback, exit
0 (a normal end for a command that runs until stopped) or 130 (a run cut short), within
seconds, leaving nothing running (docs/cli-mistakes.md)."""

from __future__ import annotations

import signal
from pathlib import Path

import can
import pytest

from bench.bus.client.link import Link
from bench.procs import Child
from hil_tests.conftest import KernelFactory

SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGHUP]


def long_log(path: Path) -> Path:
    with can.Logger(str(path)) as log:  # 60 s of frames: the replay is still going when stopped
        for i in range(6000):
            log(can.Message(timestamp=0.01 * i, arbitration_id=0x100, data=b"\x01",
                            is_extended_id=False, channel="a"))
    return path


COMMANDS = {  # name: (arguments, the line it prints once it is running)
    "bus": (["bus", "--line", "b:1000000", "--socket", "{dir}/own.sock"],
            "hil-bench bus: listening on "),
    "decode": (["decode", "--dbc", "{dbc}", "--interface", "simcan", "--channel", "a",
                "--socket", "{sock}"], "hil-bench decode: live on "),
    "monitor": (["monitor", "--dbc", "{dbc}", "--channel", "a", "--socket", "{sock}"],
                "hil-bench monitor: watching a"),
    "record": (["record", "--line", "a", "-o", "{dir}/r.blf", "--socket", "{sock}"],
               "hil-bench record: a -> "),
    "replay": (["replay", "{log}", "--line", "a", "--socket", "{sock}"],
               "hil-bench replay: replaying "),
    "serial-pty": (["serial-pty", "--link", "gui", "--socket", "{sock}"],
                   "hil-bench serial-pty: "),
}


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: signal.Signals(s).name)
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_a_long_running_command_stops_cleanly(start_kernel: KernelFactory, tmp_path: Path,
                                              command: str, signum: int) -> None:
    kernel = start_kernel("a:1000000", serial=["gui:115200"], clock="realtime")
    dbc = Path(__file__).resolve().parents[2] / "dbc" / "demo.dbc"
    private = tmp_path / "own"
    private.mkdir(mode=0o700)
    args, ready = COMMANDS[command]
    filled = [a.format(dir=private, sock=kernel.socket_path, dbc=dbc,
                       log=long_log(tmp_path / "long.asc")) for a in args]
    with can.Bus(interface="simcan", channel="a", socket=str(kernel.socket_path)):  # ACKs
        child = Child.python(command, ["-m", "bench", *filled], env={"COLUMNS": "120"})
        try:
            child.wait_for_line(ready, 30)  # its handlers are in place from this line on
            child.proc.send_signal(signum)
            code = child.wait(15)
        finally:
            child.stop()
    assert code in (0, 130), child.output
    assert "Traceback" not in child.output, child.output


def test_sigusr1_prints_every_threads_stack_and_the_command_goes_on(tmp_path: Path) -> None:
    """A command that seems stuck can be asked where it is (``kill -USR1 PID``)."""
    private = tmp_path / "own"
    private.mkdir(mode=0o700)
    child = Child.python("bus", ["-m", "bench", "bus", "--line", "b:1000000", "--socket",
                                 str(private / "own.sock")])
    try:
        child.wait_for_line("hil-bench bus: listening on ", 30)
        link = Link("asker", False, str(private / "own.sock"))  # answered: it is in its loop
        link.query("lines")
        link.close()
        child.proc.send_signal(signal.SIGUSR1)
        child.wait_for_line("Current thread ", 10)
        assert child.proc.poll() is None  # it goes on
        child.proc.send_signal(signal.SIGINT)
        code = child.wait(15)
    finally:
        child.stop()
    assert code == 0, child.output
    assert 'File "' in child.output and "serve_forever" in child.output
