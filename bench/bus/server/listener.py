"""The kernel's listening socket: where participants connect, and how a connection is taken
in or, when the process has no descriptor left, refused without losing the run.

Only a socket is ever replaced at the path (a stale one a killed kernel left); the socket is
0600, made under a umask that leaves no moment when others could open it.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import socket
from collections.abc import Callable
from pathlib import Path

from bench.bus import protocol as p
from bench.bus.paths import check_listen_path
from bench.errors import ConfigError
from bench.units import NS_PER_S

log = logging.getLogger("bench.kernel")

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux; the stdlib does not name it
# accept() when the process or the system has no descriptor or buffer left for the connection
OUT_OF_DESCRIPTORS = frozenset({errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM})


class Listener:
    """The listening socket at ``path``; :meth:`accept` gives the connections waiting."""

    def __init__(self, path: Path, realtime: bool, bus_time: Callable[[], int]) -> None:
        self.path, self.realtime, self.bus_time = path, realtime, bus_time
        self.sock: socket.socket | None = None
        # one descriptor held back, so that a connection can still be refused when the
        # process has no other left (see _refuse_one)
        self._spare: int | None = os.open(os.devnull, os.O_RDONLY)

    def listen(self) -> socket.socket:
        path = self.path
        check_listen_path(path)  # only a socket is ever replaced
        if path.exists():
            probe = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
            try:
                probe.connect(str(path))
            except OSError:
                path.unlink()  # a stale socket left by a kernel that was killed
            else:
                raise ConfigError(f"a kernel is already listening at {path}")
            finally:
                probe.close()
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        old_umask = os.umask(0o177)
        try:
            listener.bind(str(path))
        finally:
            os.umask(old_umask)
        os.chmod(path, 0o600)
        listener.listen(256)
        listener.setblocking(False)
        self.sock = listener
        return listener

    def accept(self) -> list[socket.socket]:
        """The connections waiting, set up (non-blocking, a large send buffer, and in real
        time each packet stamped with when it arrived)."""
        assert self.sock is not None
        taken: list[socket.socket] = []
        while True:
            try:
                sock, _ = self.sock.accept()
            except BlockingIOError:
                return taken
            except OSError as exc:
                if exc.errno not in OUT_OF_DESCRIPTORS:
                    raise
                if self._refuse_one(exc):
                    continue
                return taken  # not even the spare let it in: tried again at the next poll
            sock.setblocking(False)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, p.SOCKET_BUFFER)
            if self.realtime:  # when each packet arrived, for untimed frames' release time
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
            taken.append(sock)

    def _refuse_one(self, exc: OSError) -> bool:
        """Out of file descriptors: the waiting connection would keep the listener readable
        (a busy loop) and the run would die on the next one. The spare descriptor kept for
        this is given up, the connection accepted and closed at once, with one log line, and
        the spare taken again (libuv's and nginx's way)."""
        assert self.sock is not None
        if self._spare is not None:
            os.close(self._spare)
            self._spare = None
        try:
            sock, _ = self.sock.accept()
            sock.close()
            log.warning("a connection was refused at bus time %.6f s: %s (the run goes on "
                        "without it)", self.bus_time() / NS_PER_S, exc.strerror or exc)
            return True
        except OSError:
            return False  # the system itself is out of them (ENFILE): it waits
        finally:
            with contextlib.suppress(OSError):
                self._spare = os.open(os.devnull, os.O_RDONLY)

    def close(self) -> None:
        if self.sock is not None:
            self.sock.close()
            self.sock = None
            self.path.unlink(missing_ok=True)
        if self._spare is not None:
            os.close(self._spare)
            self._spare = None
