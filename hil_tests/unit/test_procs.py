"""Children of the bench stop the same way however the bench was started, and die with it."""

from __future__ import annotations

import signal
import subprocess
import sys

import psutil

from bench.procs import Child
from hil_tests.helpers import still_running_after

REPORT_SIGINT = ("import signal; "
                 "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")


def test_a_child_has_sigint_at_its_default_even_when_the_parent_ignores_it() -> None:
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a job started with '&'
    try:
        child = Child.python("probe", ["-c", REPORT_SIGINT])
    finally:
        signal.signal(signal.SIGINT, previous)
    assert child.wait(30) == 0
    assert child.output.strip() == "True"


PARENT = """
import sys, time
from bench.procs import Child
from hil_tests.helpers import still_running_after
child = Child.python("sleeper", ["-c", "import time; time.sleep(60)"])
print(child.pid, flush=True)
time.sleep(60)
"""


def test_a_child_ends_when_its_parent_is_killed() -> None:
    parent = subprocess.Popen([sys.executable, "-c", PARENT], stdout=subprocess.PIPE, text=True)
    try:
        assert parent.stdout is not None
        child = psutil.Process(int(parent.stdout.readline()))
        parent.kill()
        parent.wait(10)
        assert still_running_after([child], 2) == []  # it ended with its parent
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
