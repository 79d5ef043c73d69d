"""Children that start in milliseconds: one interpreter that has imported what they all import
forks each of them (``python -m MODULE`` children only).

Why: a run starts five or six Python processes (kernel, board processes, plant, host), and each
paid ~0.3 CPU s importing the same libraries (python-can, numpy, the bus) before doing anything:
most of a run's fixed cost, and on the one CPU a virtual-time run is placed on, most of its
start-up's wall time too.

How: the server is started once per parent process as a fresh interpreter (``python -m
bench.forkserver``: no threads, no descriptor but its control socket), imports :data:`PRELOAD`
and waits. Per child the parent sends one request on a ``SOCK_SEQPACKET`` pair: JSON (the
arguments after the interpreter, the environment, the working directory) with the child's
output pipe attached. The server forks; the child takes that pipe as stdout and stderr and
/dev/null as stdin, the environment and directory asked for (``PYTHONPATH``'s entries at the
front of ``sys.path``, as a fresh interpreter puts them), dies with the server
(``PR_SET_PDEATHSIG``), which ends with the parent process, and runs its module as
``python -m`` does (runpy). The server tells the parent each child's pid, and its exit code
when it ends (:mod:`bench.fork_client`); it ends when the parent's end of its socket closes.
It ignores SIGINT, SIGTERM and SIGHUP, so a Ctrl-C to the terminal stops the children as it
would fresh ones, and leaves the server to serve the rest.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import io
import json
import os
import runpy
import select
import shlex
import signal
import socket
import sys
import threading
import traceback

import setproctitle

from bench.parent_death import die_with

# What every kind of child imports: the libraries (cantools: every board's and host's DBC),
# the bus, the board processes, the kernel.
PRELOAD = ("numpy", "can", "cantools", "bench.bus.client.participant",
           "bench.bus.server.kernel_main", "bench.cli.main", "firmware_emulators.processes.packed",
           "firmware_emulators.processes.runner")
SERVER_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def serve(control: socket.socket) -> None:
    """Fork a child per request until the parent closes its end."""
    for signum in SERVER_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    children: dict[int, int] = {}  # pidfd -> pid
    server = os.getpid()
    while True:
        ready, _, _ = select.select([control.fileno(), *children], [], [])
        for source in ready:
            if source == control.fileno():
                try:
                    message, fds, _, _ = socket.recv_fds(control, 1 << 20, 1)
                except OSError:
                    message = b""
                if not message:
                    return  # the parent is gone
                pid = os.fork()
                if pid == 0:
                    start_child(control, list(children), server, json.loads(message), fds[0])
                for fd in fds:
                    os.close(fd)
                children[os.pidfd_open(pid)] = pid
                reply: dict[str, int] = {"pid": pid}
            else:
                pid = children.pop(source)
                os.close(source)
                _, status = os.waitpid(pid, 0)
                reply = {"exited": pid, "code": os.waitstatus_to_exitcode(status)}
            try:
                control.send(json.dumps(reply).encode())
            except OSError:
                return  # the parent is gone (its children end with this process)


def start_child(control: socket.socket, pidfds: list[int], server: int,
                request: dict[str, object], output: int) -> None:
    """In the forked child: become the process a fresh ``python -m`` would be, run it, exit."""
    code = 1
    try:
        control.close()
        for fd in pidfds:
            os.close(fd)
        become(request, output, server)
        code = run_as_main(request["argv"])  # type: ignore[arg-type]
    finally:
        os._exit(code)


def become(request: dict[str, object], output: int, server: int) -> None:
    """Signals, death with the server, standard streams, environment, directory, import
    path and command line as a fresh ``python -m`` child of the parent would have them."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for signum in SERVER_SIGNALS[1:]:
        signal.signal(signum, signal.SIG_DFL)
    die_with(server)
    stdin = os.open(os.devnull, os.O_RDONLY)
    os.dup2(stdin, 0)
    os.dup2(output, 1)
    os.dup2(output, 2)
    os.close(stdin)
    os.close(output)
    env: dict[str, str] = request["env"]  # type: ignore[assignment]
    unbuffered = bool(env.get("PYTHONUNBUFFERED"))
    sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), line_buffering=unbuffered,
                                  write_through=unbuffered)
    sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), line_buffering=True,
                                  errors="backslashreplace")
    os.environ.clear()
    os.environ.update(env)
    cwd = str(request["cwd"])
    os.chdir(cwd)
    extra = [entry for entry in env.get("PYTHONPATH", "").split(os.pathsep) if entry]
    sys.path[0:1] = [cwd, *extra]
    argv: list[str] = request["argv"]  # type: ignore[assignment]
    setproctitle.setproctitle(shlex.join([sys.executable, *argv]))  # ps shows what it runs


def run_as_main(argv: list[str]) -> int:
    """``argv`` (``-m MODULE ARGS``) run as ``__main__``, ended as the interpreter ends a
    program: non-daemon threads waited for, ``atexit`` functions run, the streams flushed;
    its exit code (an uncaught KeyboardInterrupt: death by SIGINT, after its traceback)."""
    sys.argv = [argv[1], *argv[2:]]
    code = 1
    try:
        runpy.run_module(argv[1], run_name="__main__", alter_sys=True)
        code = 0
    except SystemExit as exc:
        code = exit_code(exc)
    except KeyboardInterrupt:
        traceback.print_exc()
        code = -signal.SIGINT
    except BaseException:  # what a fresh interpreter prints for an uncaught exception
        traceback.print_exc()
    with contextlib.suppress(BaseException):
        threading._shutdown()  # type: ignore[attr-defined]
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    if code == -signal.SIGINT:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGINT)
    return code


def exit_code(exc: SystemExit) -> int:
    """The exit code the interpreter gives for ``SystemExit(exc.code)``."""
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code
    print(exc.code, file=sys.stderr)
    return 1


def preload_and_serve(control: socket.socket) -> None:
    for name in PRELOAD:
        importlib.import_module(name)
    # the import path its own PYTHONPATH made is not its children's: each puts its own first
    inherited = {entry for entry in os.environ.get("PYTHONPATH", "").split(os.pathsep) if entry}
    sys.path[1:] = [entry for entry in sys.path[1:] if entry not in inherited]
    setproctitle.getproctitle()  # finds the command line's memory now, while it is as it was
    serve(control)


def serve_forked(control: socket.socket) -> None:
    """The server in a process just forked from the ``hil-bench`` command (its modules already
    imported): it keeps no descriptor of the command's but ``control`` and stderr, and shows in
    ``ps`` as the fresh server would."""
    keep = {2, control.fileno()}
    for name in os.listdir("/proc/self/fd"):
        if int(name) not in keep:
            with contextlib.suppress(OSError):  # (the listing's own, already closed)
                os.close(int(name))
    null = os.open(os.devnull, os.O_RDWR)  # (the lowest free number: 0)
    for fd in (0, 1):
        if fd != null:
            os.dup2(null, fd)
    setproctitle.setproctitle(shlex.join([sys.executable, "-m", "bench.forkserver"]))
    preload_and_serve(control)


def main() -> None:
    preload_and_serve(socket.socket(fileno=int(sys.argv[1])))


if __name__ == "__main__":
    main()
