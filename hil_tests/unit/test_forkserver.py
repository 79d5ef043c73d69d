"""The fork server: a ``python -m`` child forked from it is the process a fresh interpreter
would be (arguments, environment, directory, import path, output, exit code, signals), and
dies with it."""

from __future__ import annotations

import os
import signal
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

from bench import fork_client
from bench.fork_client import ForkServer
from bench.procs import Child

CHILD = textwrap.dedent("""
    import atexit, os, sys, threading, time
    atexit.register(print, "atexit ran", flush=True)
    print("argv", sys.argv[1:], flush=True)
    print("env", os.environ.get("FORK_TEST_VALUE"), "cwd", os.getcwd(), flush=True)
    if sys.argv[1] == "raise":
        raise ValueError("from the child")
    if sys.argv[1] == "thread":
        threading.Thread(target=lambda: (time.sleep(0.2), print("thread ended"))).start()
        raise SystemExit(0)
    if sys.argv[1] == "sleep":
        print("sleeping", flush=True)
        time.sleep(60)
    raise SystemExit(int(sys.argv[1]))
""")


@pytest.fixture
def server() -> Iterator[ForkServer]:
    own = ForkServer()
    yield own
    own.close()


@pytest.fixture
def module(tmp_path: Path) -> dict[str, str]:
    """A module only importable through PYTHONPATH, and the environment naming it."""
    (tmp_path / "fork_test_child.py").write_text(CHILD)
    return {**os.environ, "PYTHONPATH": str(tmp_path), "FORK_TEST_VALUE": "42"}


def gone_within(pid: int, seconds: float, reaped: bool = False) -> bool:
    """The process ended within ``seconds`` (a zombie counts, unless it must be ``reaped``)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if reaped:
            if not psutil.pid_exists(pid):
                return True
        else:
            try:
                if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                    return True
            except psutil.NoSuchProcess:
                return True
        time.sleep(0.01)
    return False


def run(server: ForkServer, env: dict[str, str], *args: str) -> fork_client.Forked:
    child = server.spawn([sys.executable, "-m", "fork_test_child", *args], env)
    assert child is not None
    return child


def test_a_forked_child_is_what_python_dash_m_would_be(server: ForkServer,
                                                      module: dict[str, str],
                                                      tmp_path: Path) -> None:
    child = run(server, module, "3", "x y")
    assert child.wait(10) == 3
    assert child.stdout is not None
    assert child.stdout.read().splitlines() == [
        "argv ['3', 'x y']", f"env 42 cwd {os.getcwd()}", "atexit ran"]
    threaded = run(server, module, "thread")  # a non-daemon thread is waited for
    assert threaded.wait(10) == 0
    assert threaded.stdout is not None
    assert threaded.stdout.read().splitlines()[-2:] == ["thread ended", "atexit ran"]
    failing = run(server, module, "raise")
    assert failing.wait(10) == 1
    assert failing.stdout is not None
    out = failing.stdout.read()
    assert "Traceback" in out and "ValueError: from the child" in out


def test_signals_end_it_as_they_end_a_fresh_interpreter(server: ForkServer,
                                                        module: dict[str, str]) -> None:
    for signum, code in ((signal.SIGTERM, -signal.SIGTERM), (signal.SIGINT, -signal.SIGINT)):
        child = run(server, module, "sleep")
        assert child.stdout is not None
        while "sleeping" not in child.stdout.readline():
            pass
        assert psutil.Process(child.pid).ppid() == server.process.pid
        child.send_signal(signum)
        assert child.wait(10) == code


def test_its_children_die_with_it(server: ForkServer, module: dict[str, str]) -> None:
    child = run(server, module, "sleep")
    assert child.stdout is not None
    child.stdout.readline()
    server.process.kill()
    server.process.wait(10)
    assert child.wait(10) == -9  # told by the server's end
    assert gone_within(child.pid, 5.0)  # PR_SET_PDEATHSIG
    assert server.spawn([sys.executable, "-m", "fork_test_child", "0"], module) is None


def test_the_bench_forks_its_python_children_unless_told_not_to(
        monkeypatch: pytest.MonkeyPatch, module: dict[str, str]) -> None:
    monkeypatch.setenv("PYTHONPATH", module["PYTHONPATH"])
    forked = Child.python("forked", ["-m", "fork_test_child", "0"])
    assert forked.wait(10) == 0
    assert isinstance(forked.proc, fork_client.Forked)
    monkeypatch.setenv(fork_client.FORK_ENV, "0")
    fresh = Child.python("fresh", ["-m", "fork_test_child", "0"])
    assert fresh.wait(10) == 0 and not isinstance(fresh.proc, fork_client.Forked)
    assert "argv ['0']" in fresh.output and "argv ['0']" in forked.output


def test_a_command_that_starts_children_starts_its_server_first(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from bench.cli import main as cli
    from bench.procs import prestart_fork_server

    started: list[bool] = []
    monkeypatch.setattr(fork_client, "prestart", started.append)
    monkeypatch.setenv(fork_client.FORK_ENV, "0")
    prestart_fork_server()
    assert not started  # turned off: every child a fresh interpreter
    monkeypatch.delenv(fork_client.FORK_ENV)
    with pytest.raises(SystemExit):  # argparse's one line, exit 2
        cli.main(["run", "no-such-scenario"])
    # before its arguments are parsed, whatever comes of them; a fresh interpreter, since a
    # caller's process (this test's) is not the command's own
    assert started == [False]
    assert cli.main(["list"]) == 0
    assert started == [False]  # a command that starts no children starts no server


def test_the_command_forks_its_server_from_itself(tmp_path: Path) -> None:
    """``hil-bench run`` as its own process: the server is its child, not a fresh interpreter
    (its command line is the server's; the parent's imports are shared), and it has no
    descriptor of the command's but the control socket and stderr."""
    script = tmp_path / "probe.py"
    script.write_text(textwrap.dedent("""
        import os, sys
        from bench import fork_client
        server = fork_client.prestart(here=True)
        assert isinstance(server.process, fork_client.ForkedServer), type(server.process)
        child = server.spawn([sys.executable, "-m", "platform"], dict(os.environ))
        assert child is not None and child.wait(10) == 0, child
        print("child said", child.stdout.read().strip())
        fds = sorted(int(fd) for fd in os.listdir(f"/proc/{server.process.pid}/fd"))
        title = open(f"/proc/{server.process.pid}/cmdline").read().replace(chr(0), " ")
        print("server fds", fds, "server cmdline", title.strip())
        server.close()
        print("server exit", server.process.returncode)
    """))
    probe = Child.python("probe", [str(script)])
    assert probe.wait(30) == 0, probe.output
    lines = probe.output.splitlines()
    assert lines[0].startswith("child said Linux"), lines
    assert lines[1].endswith(" -m bench.forkserver"), lines
    fds = lines[1].split("[", 1)[1].split("]", 1)[0].split(", ")
    assert fds[:3] == ["0", "1", "2"] and len(fds) <= 5, fds  # + control (+ a pidfd)
    assert lines[2] == "server exit 0"


def test_the_servers_own_import_path_is_not_its_childrens(tmp_path: Path) -> None:
    """A server started while PYTHONPATH named a directory does not give it to a child whose
    PYTHONPATH does not (a session's server outlives the environment it started in)."""
    stale = tmp_path / "stale"
    stale.mkdir()
    (stale / "fork_test_stale.py").write_text("print('stale')\n")
    saved = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(stale)
    try:
        own = ForkServer()
    finally:
        if saved is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = saved
    try:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        child = own.spawn([sys.executable, "-m", "fork_test_stale"], env)
        assert child is not None and child.wait(10) == 1  # not found: No module named ...
        assert child.stdout is not None and "No module named" in child.stdout.read()
        ok = own.spawn([sys.executable, "-m", "fork_test_stale"], {**env, "PYTHONPATH": str(
            stale)})
        assert ok is not None and ok.wait(10) == 0
    finally:
        own.close()


def test_a_signal_to_a_child_that_has_just_ended_is_nothing(server: ForkServer,
                                                           module: dict[str, str]) -> None:
    child = run(server, module, "0")
    assert gone_within(child.pid, 5.0, reaped=True)  # by the server, whose word may still come
    child.returncode = None  # as before its word has come: Popen's race, handled alike
    child.send_signal(signal.SIGTERM)
    child.kill()
