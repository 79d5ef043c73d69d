"""Child processes the bench starts (kernel, boards, helpers), ended by PID and never leaked.

Output is drained by threads into memory so a chatty child can never block on a full pipe,
and is available for error reports (``output``).

Whatever ends the parent, its children end with it: each child asks the kernel for SIGKILL
when its parent dies (Linux ``PR_SET_PDEATHSIG``), so a ``hil-bench run`` killed with SIGKILL
or SIGHUP leaves no board running. SIGKILL, not SIGTERM: with the parent gone nothing a child
could still write would be read, and SIGKILL also ends a child that is stopped or busy.

A ``python -m`` child is forked by a fork server that has imported what they all import
(:mod:`bench.forkserver`), not started as a fresh interpreter: the same process to it, in
milliseconds instead of ~0.3 CPU s. And a child starts with SIGINT at its default, whatever
the parent's disposition (a job started with ``&`` ignores SIGINT, and its children would
inherit that): SIGINT stops a child the same way however the bench itself was started.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from bench import fork_client
from bench.errors import BenchTimeoutError
from bench.parent_death import tied_to_parent


def prestart_fork_server(here: bool = False) -> None:
    """Start this process's fork server now (``bench.fork_client.prestart``) unless forking
    is turned off."""
    if os.environ.get(fork_client.FORK_ENV, "1") != "0":
        fork_client.prestart(here)


class Child:
    """One child process with its stdout/stderr collected line by line."""

    def __init__(
        self, name: str, argv: Sequence[str], env: dict[str, str] | None = None,
        cpus: set[int] | None = None,
    ):
        self.name = name
        self.argv = list(argv)
        self.lines: list[str] = []
        self._changed = threading.Condition()
        environment = {**os.environ, **(env or {})}
        forked = fork_client.spawn(self.argv, environment) if (
            fork_client.forks(self.argv)) else None
        self.proc: subprocess.Popen[str] | fork_client.Forked = forked or subprocess.Popen(
            self.argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=environment,
            preexec_fn=tied_to_parent(),  # noqa: PLW1509 (nothing in it takes a lock)
        )
        if cpus:
            os.sched_setaffinity(self.proc.pid, cpus)
        self._drain = threading.Thread(target=self._read, name=f"drain-{name}", daemon=True)
        self._drain.start()

    @classmethod
    def python(
        cls, name: str, args: Sequence[str], env: dict[str, str] | None = None,
        cpus: set[int] | None = None,
    ) -> Child:
        """Run ``python -m ...``/``python script`` with the interpreter running the bench."""
        return cls(name, [sys.executable, *args], env, cpus)

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            with self._changed:
                self.lines.append(line.rstrip("\n"))
                self._changed.notify_all()
        with self._changed:
            self._changed.notify_all()

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def output(self) -> str:
        with self._changed:
            return "\n".join(self.lines)

    def wait_for_line(self, prefix: str, timeout: float) -> str:
        """The first output line starting with ``prefix``; raise if the child exits first."""
        deadline = time.monotonic() + timeout
        with self._changed:
            while True:
                for line in self.lines:
                    if line.startswith(prefix):
                        return line
                if self.proc.poll() is not None and not self._drain.is_alive():
                    raise BenchTimeoutError(
                        f"{self.name} exited with code {self.proc.returncode} before printing "
                        f"{prefix!r}:\n{chr(10).join(self.lines[-20:])}"
                    )
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BenchTimeoutError(f"{self.name} did not print {prefix!r} in {timeout} s")
                self._changed.wait(min(left, 0.1))

    def wait(self, timeout: float | None) -> int:
        try:
            code = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise BenchTimeoutError(
                f"{self.name} (pid {self.pid}) still runs after {timeout} s"
            ) from None
        self._drain.join(timeout=5)
        return code

    def __enter__(self) -> Child:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self, timeout: float = 5.0) -> int:
        """SIGTERM, then SIGKILL if it does not exit within ``timeout``; return its exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        code = self.proc.wait()
        self._drain.join(timeout=5)
        return code


def one_cpu() -> set[int]:
    """The CPU a lock-stepped virtual-time run is placed on: its participants hand control to
    each other in turn, and on one CPU a hand-over is a plain context switch instead of a
    cross-CPU wake-up (see docs/performance.md). The one this process runs on now, of those it
    may use: runs started side by side (a campaign's jobs, two terminals) are on different
    CPUs as the scheduler spread them, not all on one."""
    allowed = os.sched_getaffinity(0)
    now = current_cpu()
    return {now} if now in allowed else {max(allowed)}


def current_cpu() -> int:
    """The CPU this thread last ran on (``processor``, the 39th field of its stat; -1 if the
    kernel does not say)."""
    try:
        stat = Path("/proc/thread-self/stat").read_text()
        return int(stat.rpartition(")")[2].split()[36])
    except (OSError, ValueError, IndexError):
        return -1


class ChildGroup:
    """Children that are stopped together, in reverse start order."""

    def __init__(self) -> None:
        self.children: list[Child] = []

    def add(self, child: Child) -> Child:
        self.children.append(child)
        return child

    def stop_all(self, timeout: float = 5.0) -> None:
        """SIGTERM to every child still running, in reverse start order, then one shared
        ``timeout`` for all of them before SIGKILL: ending N children takes at most
        ``timeout`` seconds, not N times it."""
        running = [c for c in reversed(self.children) if c.proc.poll() is None]
        for child in running:
            with contextlib.suppress(ProcessLookupError):
                child.proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + timeout
        for child in running:
            child.stop(max(0.0, deadline - time.monotonic()))

    def __enter__(self) -> ChildGroup:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
