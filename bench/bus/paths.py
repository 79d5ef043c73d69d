"""Where a kernel listens and how a client finds it.

A client looks, in order, at: an explicit ``socket=`` argument, the ``HIL_BENCH_SOCKET``
environment variable, then the per-user default ``$XDG_RUNTIME_DIR/hil-bench/kernel.sock``
(or ``/tmp/hil-bench-<uid>/kernel.sock`` without ``XDG_RUNTIME_DIR``). The directory is made
0700 and the socket 0600, so only the user who started the kernel can reach it.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from bench.errors import ConfigError

SOCKET_ENV = "HIL_BENCH_SOCKET"
SOCKET_NAME = "kernel.sock"


def default_socket_path() -> Path:
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    base = Path(runtime) / "hil-bench" if runtime else Path(f"/tmp/hil-bench-{os.getuid()}")
    return base / SOCKET_NAME


def resolve_socket_path(explicit: str | os.PathLike[str] | None = None) -> Path:
    """The socket a client should connect to (see the module docstring for the order)."""
    if explicit:
        return Path(explicit)
    env = os.environ.get(SOCKET_ENV)
    return Path(env) if env else default_socket_path()


def prepare_socket_dir(socket_path: Path) -> None:
    """Create the socket's directory private to this user, or refuse one others can open."""
    directory = socket_path.parent
    directory.mkdir(mode=0o700, parents=True, exist_ok=True)
    info = directory.stat()
    if info.st_uid != os.getuid():
        raise ConfigError(f"{directory} belongs to another user; choose another socket path")
    if stat.S_IMODE(info.st_mode) & 0o077:
        raise ConfigError(
            f"{directory} can be opened by other users (mode {stat.S_IMODE(info.st_mode):o}); "
            "put the kernel socket in a directory only you can open (mode 700)"
        )


def check_listen_path(socket_path: Path, option: str = "") -> None:
    """A path a kernel may listen at: in a directory only this user can open, and nothing
    there but, at most, a socket (a stale one is replaced; a regular file, a directory or a
    link is never removed). One clear error before anything starts."""
    where = f"{option} {socket_path}" if option else str(socket_path)
    try:
        prepare_socket_dir(socket_path)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    except OSError as exc:
        raise ConfigError(f"{where}: cannot make its directory: {exc.strerror}") from None
    try:
        mode = socket_path.lstat().st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISSOCK(mode):
        kind = ("a directory" if stat.S_ISDIR(mode) else "a symbolic link"
                if stat.S_ISLNK(mode) else "a file")
        raise ConfigError(f"{where} is {kind}, not a socket: give a path where nothing is, "
                          "or a kernel's old socket")
