"""The parent's side of the fork server (:mod:`bench.forkserver`): start it, ask it for
children, and hold each as a :class:`Forked`, the part of ``subprocess.Popen`` the bench uses
(``pid``, ``stdout``, ``poll``, ``wait``, ``send_signal``, ``kill``, ``returncode``).

One server per parent process, started at its first ``python -m`` child. A process that was
itself forked (a pool's worker) starts its own. The ``hil-bench`` command forks its server from
itself once it has imported its command (``here``): the server then imports only what the
children need beyond that, not the libraries again (a run's fixed cost: docs/performance.md).
A process that imports the CLI to call it (a test, the plugin) starts a fresh interpreter
instead, so that nothing of its own state reaches the children. ``HIL_BENCH_FORK=0`` turns
the server off: every child is then a fresh interpreter, as before it existed. If the server
dies, the children it forked die with it (they are told so: exit code -9), and later children
are fresh interpreters (it is not started again).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import select
import signal
import socket
import subprocess
import sys
import threading
import traceback
from collections.abc import Sequence
from typing import IO

FORK_ENV = "HIL_BENCH_FORK"
REPLY_TIMEOUT_S = 30.0


class Forked:
    """A child the fork server started; its exit code comes from the server."""

    def __init__(self, pid: int, args: Sequence[str]) -> None:
        self.pid, self.args = pid, list(args)
        self.returncode: int | None = None
        self.stdout: IO[str] | None = None
        self._ended = threading.Event()

    def _exited(self, code: int) -> None:
        self.returncode = code
        self._ended.set()

    def poll(self) -> int | None:
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if not self._ended.wait(timeout):
            raise subprocess.TimeoutExpired(self.args, timeout or 0.0)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, signum: int) -> None:
        """As ``Popen.send_signal``: nothing once it has ended, or while the server has
        reaped it and its word of that is on the way (its pid is not reused before)."""
        if self.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, signum)

    def terminate(self) -> None:
        self.send_signal(15)

    def kill(self) -> None:
        self.send_signal(9)


class ForkServer:
    """A running fork server and the children it forked for this process."""

    def __init__(self, here: bool = False) -> None:
        """Started without ``PR_SET_PDEATHSIG``: that signal comes when the *thread* that
        started a process ends, and one server serves every thread of the parent. It ends
        when its end of the control socket closes instead: when the parent process ends,
        however it ends (the children it forked have the death signal, from its one thread).
        ``here``: forked from this process, if it has one thread (a fork copies only the
        calling thread), else a fresh interpreter."""
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        with theirs:
            self.process: subprocess.Popen[bytes] | ForkedServer
            if here and len(os.listdir("/proc/self/task")) == 1:
                self.process = ForkedServer(fork_here(theirs))
            else:
                self.process = subprocess.Popen(
                    [sys.executable, "-m", "bench.forkserver", str(theirs.fileno())],
                    pass_fds=[theirs.fileno()], stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL)  # (its errors, if any, on the parent's stderr)
        self.sock = ours
        self.alive = True
        self.children: dict[int, Forked] = {}
        self._started: queue.Queue[Forked | None] = queue.Queue()
        self._asking = threading.Lock()
        threading.Thread(target=self._listen, name="fork-server", daemon=True).start()

    def _listen(self) -> None:
        """Each reply: a child's pid (registered before anyone can wait for it), or an exit."""
        while True:
            try:
                message = self.sock.recv(4096)
            except OSError:
                message = b""
            if not message:
                break
            reply = json.loads(message)
            if "pid" in reply:
                child = self.children[reply["pid"]] = Forked(reply["pid"], [])
                self._started.put(child)
            else:
                ended = self.children.pop(reply["exited"], None)
                if ended is not None:
                    ended._exited(reply["code"])
        self.alive = False  # the server is gone, and its children with it
        self._started.put(None)
        for child in list(self.children.values()):
            child._exited(-9)

    def close(self) -> None:
        """End the server (shutdown wakes this side's reader; the server sees the end)."""
        with contextlib.suppress(OSError):
            self.sock.shutdown(socket.SHUT_RDWR)
        self.sock.close()
        self.process.wait()

    def spawn(self, argv: Sequence[str], env: dict[str, str]) -> Forked | None:
        """``argv`` (``python -m MODULE ...``) forked by the server; None if it is gone."""
        read, write = os.pipe()
        child: Forked | None = None
        try:
            with self._asking:
                request = {"argv": list(argv[1:]), "env": env, "cwd": os.getcwd()}
                socket.send_fds(self.sock, [json.dumps(request).encode()], [write])
                os.close(write)
                write = -1
                child = self._started.get(timeout=REPLY_TIMEOUT_S)
        except (OSError, queue.Empty):  # gone, or not answering: a fresh interpreter instead
            self.alive = False
        finally:
            if write >= 0:
                os.close(write)
        if child is None:
            os.close(read)
            return None
        child.args = list(argv)
        child.stdout = open(read, errors="replace")  # noqa: SIM115 (the drain thread's to close)
        return child


class ForkedServer:
    """A server forked from this process: the part of ``Popen`` a server is held by."""

    def __init__(self, pid: int) -> None:
        self.pid = pid
        self.returncode: int | None = None
        self._pidfd = os.pidfd_open(pid)

    def kill(self) -> None:
        if self.returncode is None:
            os.kill(self.pid, signal.SIGKILL)

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            if not select.select([self._pidfd], [], [], timeout)[0]:
                raise subprocess.TimeoutExpired(["bench.forkserver"], timeout or 0.0)
            _, status = os.waitpid(self.pid, 0)
            self.returncode = os.waitstatus_to_exitcode(status)
            os.close(self._pidfd)
        return self.returncode


def fork_here(control: socket.socket) -> int:
    """A server forked from this process, serving on ``control``; its pid. What this process
    printed is flushed first, or a child's new streams would write it again."""
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            from bench import forkserver

            forkserver.serve_forked(control)
            code = 0
        except BaseException:  # as a fresh server's traceback would be: on stderr
            traceback.print_exc()
        finally:
            os._exit(code)
    return pid


_servers: dict[int, ForkServer] = {}  # by the pid of the process it serves
_server_lock = threading.Lock()


def server_pids() -> set[int]:
    """The fork servers this process started (they live as long as it does)."""
    return {server.process.pid for server in _servers.values()}


def forks(argv: Sequence[str]) -> bool:
    """Whether ``argv`` is a child the fork server starts: ``python -m MODULE``."""
    return (len(argv) >= 2 and argv[0] == sys.executable and argv[1] == "-m"
            and os.environ.get(FORK_ENV, "1") != "0")


def spawn(argv: Sequence[str], env: dict[str, str]) -> Forked | None:
    """Fork ``argv`` from this process's server (started on first use); None if it cannot."""
    server = prestart()
    return server.spawn(argv, env) if server.alive else None


def prestart(here: bool = False) -> ForkServer:
    """This process's server, started now if it is not yet (``here``: see :class:`ForkServer`):
    a command that will start children calls it before it starts any, so that the server's
    imports overlap its own work."""
    with _server_lock:
        server = _servers.get(os.getpid())
        if server is None:
            server = _servers[os.getpid()] = ForkServer(here)
    return server
