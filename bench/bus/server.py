"""The kernel's socket side: listening, reading packets, dispatching them, dropping peers.

Kept apart from the clock logic in :mod:`bench.bus.kernel`, which subclasses this. The rules:
a malformed packet, or a participant breaking the protocol, drops that one connection with a
log line naming it; nothing a client sends can stop the kernel. The only blocking call is the
selector's ``select``, and its timeout is the watchdog's or the wall clock's next deadline.
"""

from __future__ import annotations

import contextlib
import logging
import os
import selectors
import signal
import socket
import struct
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

from bench.bus import protocol as p
from bench.bus.paths import prepare_socket_dir
from bench.bus.peer import Peer
from bench.errors import ConfigError, ProtocolError

log = logging.getLogger("bench.kernel")

Handler = Callable[[Peer, memoryview], None]
FINE_WAIT_S = 0.002
SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux; the stdlib does not name it
ARRIVAL = struct.Struct("qq")  # struct timespec
ARRIVAL_SPACE = socket.CMSG_SPACE(ARRIVAL.size)
WATCHDOG_CHECK_S = 0.05


class Server(ABC):
    """Accepts participants and feeds their packets to the ``on_*`` handlers of a subclass."""

    config: Any
    awaiting: int
    ended: str | None
    now: int
    wall_due: float | None
    realtime: bool

    def __init__(self, socket_path: Path) -> None:
        self.socket_path = Path(socket_path)
        self.peers: dict[int, Peer] = {}
        self.backlog: set[Peer] = set()  # peers with packets waiting for a writable socket
        self.undelivered: set[Peer] = set()
        self.selector = selectors.DefaultSelector()
        self.stop_reason: str | None = None
        self.arrival: float | None = None  # realtime: when the packet being handled arrived
        self._watchdog_checked = 0.0
        self._listener: socket.socket | None = None
        self._wakeup: tuple[socket.socket, socket.socket] | None = None
        self._handlers: dict[int, Handler] = {
            p.HELLO: self.on_hello,
            p.OPEN: self.on_open,
            p.FILTER: self.on_filter,
            p.SEND: self.on_send,
            p.YIELD: self.on_yield,
            p.QUERY: self.on_query,
            p.OPEN_SIGNAL: self.on_open_signal,
        }

    # Handlers and clock hooks, provided by the kernel.
    @abstractmethod
    def on_hello(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_open(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_filter(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_send(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_yield(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_query(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def on_open_signal(self, peer: Peer, body: memoryview) -> None: ...

    @abstractmethod
    def run_instants(self) -> bool: ...

    @abstractmethod
    def end_run(self, reason: str) -> None: ...

    @abstractmethod
    def forget(self, peer: Peer, reason: str) -> None: ...

    # -- lifecycle -------------------------------------------------------------------------

    def listen(self) -> None:
        path = self.socket_path
        prepare_socket_dir(path)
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
        """SIGINT, SIGTERM and SIGHUP end the run cleanly (the log is closed, the report
        written); a self-pipe wakes the selector for them."""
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

    def serve_forever(self) -> None:
        """Run until the end time, a signal, or :meth:`request_stop`."""
        while not (self.ended or self.stop_reason):
            more = self.run_instants()
            self.flush_observers()
            reaped = self._update_interest()  # reaping may have accepted frames: look again
            if self.ended or self.stop_reason:
                break
            self.poll(0 if more or reaped else self.fine_timeout())
            self.check_watchdog()
        if not self.ended:
            self.end_run(self.stop_reason or "stopped")
        self.drain(1.0)

    def close(self) -> None:
        for peer in list(self.peers.values()):
            self._close_peer(peer)
        if self._listener is not None:
            self.selector.unregister(self._listener)
            self._listener.close()
            self._listener = None
            self.socket_path.unlink(missing_ok=True)
        if self._wakeup is not None:
            signal.set_wakeup_fd(-1)
            for end in self._wakeup:
                end.close()
            self._wakeup = None
        self.selector.close()

    # -- I/O -----------------------------------------------------------------------------

    def poll_timeout(self) -> float | None:
        now = time.monotonic()
        deadlines = [now + WATCHDOG_CHECK_S] if self.awaiting else []
        if self.wall_due is not None:
            deadlines.append(self.wall_due)
        return max(0.0, min(deadlines) - now) if deadlines else None

    def fine_timeout(self) -> float | None:
        """epoll counts whole milliseconds, which would make realtime frames late by up to
        1 ms: a short wait for the wall clock is slept out precisely instead."""
        timeout = self.poll_timeout()
        if timeout is not None and 0 < timeout < FINE_WAIT_S and not self.awaiting:
            time.sleep(timeout)
            return 0.0
        return timeout

    def poll(self, timeout: float | None) -> None:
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
        self._update_interest()

    def _arrival(self, ancillary: list[tuple[int, int, bytes]]) -> float | None:
        """The monotonic wall time the packet reached the socket (SO_TIMESTAMPNS), if known;
        never later than now (a step of the system clock must not delay a frame)."""
        for level, kind, data in ancillary:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(data) >= 16:
                seconds, nanoseconds = ARRIVAL.unpack_from(data)
                now = time.monotonic()
                return min(now, seconds + nanoseconds / 1e9 - (time.time() - now))
        return None

    def _accept(self) -> None:
        assert self._listener is not None
        while True:
            try:
                sock, _ = self._listener.accept()
            except BlockingIOError:
                return
            sock.setblocking(False)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, p.SOCKET_BUFFER)
            if self.realtime:  # when each packet arrived, for untimed frames' release time
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
            peer = Peer(sock, backlog=self.backlog)
            self.peers[sock.fileno()] = peer
            self.selector.register(sock, selectors.EVENT_READ, peer)

    def _read(self, peer: Peer, drain: bool = False) -> None:
        """Read one packet; the selector is level-triggered and reports the rest again.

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
                if flags & socket.MSG_TRUNC:
                    raise ProtocolError(f"packet longer than {p.MAX_PACKET} bytes")
                if not peer.greeted and data[0] != p.HELLO:
                    raise ProtocolError("the first packet must be HELLO")
                handler = self._handlers.get(data[0])
                if handler is None:
                    raise ProtocolError(f"unknown packet type 0x{data[0]:02X}")
                self.arrival = self._arrival(ancillary) if ancillary else None
                handler(peer, memoryview(data)[1:])
            except (ProtocolError, struct.error) as exc:
                self.drop(peer, f"protocol error: {exc}", logging.ERROR)
                return
            if not (reset or drain or self.realtime):
                return  # in real time every packet already there is read before arbitrating

    def _reap(self, peer: Peer) -> None:
        """A peer we can no longer write to: handle what it still sent us, then drop it."""
        self._read(peer, drain=True)
        self.drop(peer, peer.broken or "connection lost", self._departure_level(peer))

    def _departure_level(self, peer: Peer) -> int:
        return logging.INFO if self.ended or not peer.timed else logging.WARNING

    def _update_interest(self) -> bool:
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

    def check_watchdog(self) -> None:
        """Every WATCHDOG_CHECK_S at most (a scan of all peers is not free in lockstep)."""
        now = time.monotonic()
        if not self.awaiting or now - self._watchdog_checked < WATCHDOG_CHECK_S:
            return
        self._watchdog_checked = now
        for peer in list(self.peers.values()):
            if peer.awaiting and now - peer.woken_wall > self.config.watchdog_s:
                self.drop(
                    peer,
                    f"did not yield within {self.config.watchdog_s:g} s of wall time (watchdog)",
                    logging.ERROR,
                )

    def drop(self, peer: Peer, reason: str, level: int) -> None:
        if peer.sock.fileno() < 0:
            return
        log.log(level, "participant %s left at bus time %.6f s: %s", peer.label,
                self.now / 1e9, reason)
        self.forget(peer, reason)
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
