"""The kernel's socket side: listening, reading packets, handing them on, dropping peers.

A plain object: the kernel hands it what to call for each packet (``receive``) and for each
peer that leaves (``departed``), and runs it from its own loop. The rules: a malformed packet,
or a participant breaking the protocol, drops that one connection with a log line naming it;
nothing a client sends can stop the kernel. The only blocking call is the selector's
``select``, and its timeout is the kernel's to choose.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import select
import selectors
import signal
import socket
import struct
import time
from collections.abc import Callable
from pathlib import Path
from types import FrameType

from bench.bus import protocol as p
from bench.bus.paths import check_listen_path
from bench.bus.server.peer import Peer
from bench.errors import ConfigError, ProtocolError
from bench.units import NS_PER_S

log = logging.getLogger("bench.kernel")

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux; the stdlib does not name it
ARRIVAL = struct.Struct("qq")  # struct timespec
ARRIVAL_SPACE = socket.CMSG_SPACE(ARRIVAL.size)
TRUNCATED = int(socket.MSG_TRUNC)  # a plain int: `flags & socket.MSG_TRUNC` is an enum operation
# in Python (~1 us), paid on every packet the kernel reads

# accept() when the process or the system has no descriptor or buffer left for the connection
OUT_OF_DESCRIPTORS = frozenset({errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM})

# (peer, packet type, body, when it reached the socket or None) -> None; raises ProtocolError
Receive = Callable[[Peer, int, memoryview, float | None], None]


class Multiplexer:
    """Accepts participants, reads their packets into ``receive``, writes what is queued."""

    def __init__(self, socket_path: Path, realtime: bool, receive: Receive,
                 departed: Callable[[Peer, str], None], bus_time: Callable[[], int]) -> None:
        self.socket_path = Path(socket_path)
        self.realtime = realtime  # every packet waiting is read at once, and stamped on arrival
        self.receive = receive
        self.departed = departed
        self.bus_time = bus_time  # for the log line of a departure
        self.closing = False  # the run has ended: departures are expected, logged as INFO
        self.peers: dict[int, Peer] = {}
        self.backlog: set[Peer] = set()  # peers with packets waiting for a writable socket
        self.undelivered: set[Peer] = set()  # observers with records not yet packed
        self.selector = selectors.DefaultSelector()
        self.stop_reason: str | None = None
        self._listener: socket.socket | None = None
        self._wakeup: tuple[socket.socket, socket.socket] | None = None
        # one descriptor held back, so that a connection can still be refused when the
        # process has no other left (see _refuse_one)
        self._spare: int | None = os.open(os.devnull, os.O_RDONLY)

    # -- lifecycle -------------------------------------------------------------------------

    def listen(self) -> None:
        path = self.socket_path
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
        self.selector.register(listener, selectors.EVENT_READ, None)
        self._listener = listener

    def install_signal_handlers(self) -> None:
        """SIGINT, SIGTERM and SIGHUP set ``stop_reason`` (the kernel then ends the run
        cleanly); a self-pipe wakes the selector for them."""
        pair = socket.socketpair()
        for end in pair:
            end.setblocking(False)
        self.selector.register(pair[0], selectors.EVENT_READ, "wakeup")
        signal.set_wakeup_fd(pair[1].fileno(), warn_on_full_buffer=False)
        self._wakeup = pair

        def stop(signum: int, _frame: FrameType | None) -> None:
            self.stop_reason = f"stopped by {signal.Signals(signum).name}"

        for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(signum, stop)

    def close(self) -> None:
        for peer in list(self.peers.values()):
            self._close_peer(peer)
        if self._listener is not None:
            self.selector.unregister(self._listener)
            self._listener.close()
            self._listener = None
            self.socket_path.unlink(missing_ok=True)
        if self._spare is not None:
            os.close(self._spare)
            self._spare = None
        if self._wakeup is not None:
            signal.set_wakeup_fd(-1)
            for end in self._wakeup:
                end.close()
            self._wakeup = None
        self.selector.close()

    # -- I/O -----------------------------------------------------------------------------

    def wait_precisely(self, timeout: float) -> None:
        """Wait up to ``timeout`` seconds, to the microsecond, for any socket to be readable
        (``select``'s timeval; epoll counts milliseconds); :meth:`poll` serves it."""
        with contextlib.suppress(OSError, ValueError):
            select.select(list(self.selector.get_map()), [], [], timeout)

    def poll(self, timeout: float | None) -> bool:
        """Wait up to ``timeout`` for sockets, serve what is ready; True if a peer was reaped
        (its last packets may have handed the kernel frames)."""
        for key, mask in self.selector.select(timeout):
            if key.data is None:
                self._accept()
            elif key.data == "wakeup":
                with_contents = key.fileobj
                assert isinstance(with_contents, socket.socket)
                with contextlib.suppress(BlockingIOError):
                    with_contents.recv(4096)
            else:
                peer: Peer = key.data
                if mask & selectors.EVENT_WRITE and peer.sock.fileno() >= 0:
                    peer.flush()
                if mask & selectors.EVENT_READ and peer.sock.fileno() >= 0:
                    self._read(peer)
        return self.update_interest()

    def _arrival(self, ancillary: list[tuple[int, int, bytes]]) -> float | None:
        """The monotonic wall time the packet reached the socket (SO_TIMESTAMPNS), if known;
        never later than now (a step of the system clock must not delay a frame)."""
        for level, kind, data in ancillary:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(data) >= 16:
                seconds, nanoseconds = ARRIVAL.unpack_from(data)
                now = time.monotonic()
                return min(now, seconds + nanoseconds / NS_PER_S - (time.time() - now))
        return None

    def _accept(self) -> None:
        assert self._listener is not None
        while True:
            try:
                sock, _ = self._listener.accept()
            except BlockingIOError:
                return
            except OSError as exc:
                if exc.errno not in OUT_OF_DESCRIPTORS:
                    raise
                if self._refuse_one(exc):
                    continue
                return  # not even the spare let it in: tried again at the next poll
            sock.setblocking(False)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, p.SOCKET_BUFFER)
            if self.realtime:  # when each packet arrived, for untimed frames' release time
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
            peer = Peer(sock, backlog=self.backlog)
            self.peers[sock.fileno()] = peer
            self.selector.register(sock, selectors.EVENT_READ, peer)

    def _refuse_one(self, exc: OSError) -> bool:
        """Out of file descriptors: the waiting connection would keep the listener readable
        (a busy loop) and the run would die on the next one. The spare descriptor kept for
        this is given up, the connection accepted and closed at once, with one log line, and
        the spare taken again (libuv's and nginx's way)."""
        assert self._listener is not None
        if self._spare is not None:
            os.close(self._spare)
            self._spare = None
        try:
            sock, _ = self._listener.accept()
            sock.close()
            log.warning("a connection was refused at bus time %.6f s: %s (the run goes on "
                        "without it)", self.bus_time() / NS_PER_S, exc.strerror or exc)
            return True
        except OSError:
            return False  # the system itself is out of them (ENFILE): it waits
        finally:
            with contextlib.suppress(OSError):
                self._spare = os.open(os.devnull, os.O_RDONLY)

    def _read(self, peer: Peer, drain: bool = False) -> None:
        """Read one packet (virtual time: the selector is level-triggered and reports the rest
        again), or in real time all that are there, so that they are in the ports before the
        kernel arbitrates.

        A client that closes with unread data makes the next read fail with ECONNRESET, which
        Linux reports *before* the packets it had already sent; those were sent successfully,
        so they are read and handled before the connection is dropped.
        """
        reset = False
        while peer.sock.fileno() >= 0:
            try:
                data, ancillary, flags, _ = peer.sock.recvmsg(p.MAX_PACKET, ARRIVAL_SPACE)
            except BlockingIOError:
                if reset:
                    self.drop(peer, "connection reset", self._departure_level(peer))
                return
            except ConnectionResetError:
                if reset:  # reported twice in a row: nothing more to read
                    self.drop(peer, "connection reset", self._departure_level(peer))
                    return
                reset = True
                continue
            except OSError as exc:
                self.drop(peer, f"socket error: {exc}", logging.WARNING)
                return
            if not data:
                self.drop(peer, "connection closed", self._departure_level(peer))
                return
            try:
                if flags & TRUNCATED:
                    raise ProtocolError(f"packet longer than {p.MAX_PACKET} bytes")
                if not peer.greeted and data[0] != p.HELLO:
                    raise ProtocolError("the first packet must be HELLO")
                arrival = self._arrival(ancillary) if ancillary else None
                self.receive(peer, data[0], memoryview(data)[1:], arrival)
            except (ProtocolError, struct.error) as exc:
                self.drop(peer, f"protocol error: {exc}", logging.ERROR)
                return
            if not (reset or drain or self.realtime):
                return

    def _reap(self, peer: Peer) -> None:
        """A peer we can no longer write to: handle what it still sent us, then drop it."""
        self._read(peer, drain=True)
        self.drop(peer, peer.broken or "connection lost", self._departure_level(peer))

    def _departure_level(self, peer: Peer) -> int:
        return logging.INFO if self.closing or not peer.timed else logging.WARNING

    def update_interest(self) -> bool:
        """Write interest follows each queue; broken peers are reaped. True if any was."""
        reaped = False
        for peer in list(self.backlog):
            if peer.broken and peer.sock.fileno() >= 0:
                self._reap(peer)
                reaped = True
            if peer.sock.fileno() < 0:
                self.backlog.discard(peer)
                continue
            want = selectors.EVENT_READ | (selectors.EVENT_WRITE if peer.outq else 0)
            if want != peer.interest:
                self.selector.modify(peer.sock, want, peer)
                peer.interest = want
            if not peer.outq:
                self.backlog.discard(peer)
        return reaped

    def flush_observers(self) -> None:
        for peer in self.undelivered:
            peer.deliver_pending()
        self.undelivered.clear()

    def drain(self, seconds: float) -> None:
        """Give receivers up to ``seconds`` to take what is queued for them."""
        deadline = time.monotonic() + seconds
        for peer in self.peers.values():
            peer.deliver_pending()
        while any(peer.outq for peer in self.peers.values()) and time.monotonic() < deadline:
            self.poll(max(0.0, deadline - time.monotonic()))

    def drop(self, peer: Peer, reason: str, level: int) -> None:
        if peer.sock.fileno() < 0:
            return
        log.log(level, "participant %s left at bus time %.6f s: %s", peer.label,
                self.bus_time() / NS_PER_S, reason)
        self.departed(peer, reason)
        self._close_peer(peer)

    def _close_peer(self, peer: Peer) -> None:
        self.backlog.discard(peer)  # nothing queued for a closed socket may hold the clock
        self.undelivered.discard(peer)
        peer.outq.clear()
        fileno = peer.sock.fileno()
        if fileno >= 0:
            self.selector.unregister(peer.sock)
            self.peers.pop(fileno, None)
            peer.sock.close()
