"""The kernel's socket side: listening, reading packets, handing them on, dropping peers.

A plain object: the kernel hands it what to call for each packet (``receive``) and for each
peer that leaves (``departed``), and runs it from its own loop. The rules: a malformed packet,
or a participant breaking the protocol, drops that one participant with a log line naming it
(its connection, or its channel of a shared one; a BUNDLE that cannot be parsed drops the
connection); nothing a client sends can stop the kernel. The only blocking call is the
selector's ``select``, and its timeout is the kernel's to choose. What is queued for a shared
connection's channels leaves as one BUNDLE before every wait (:meth:`Multiplexer.uncork`).
"""

from __future__ import annotations

import contextlib
import logging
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
from bench.bus.server.listener import SO_TIMESTAMPNS, Listener
from bench.bus.server.peer import Connection, Peer
from bench.errors import ProtocolError
from bench.units import NS_PER_S

log = logging.getLogger("bench.kernel")

ARRIVAL = struct.Struct("qq")  # struct timespec
ARRIVAL_SPACE = socket.CMSG_SPACE(ARRIVAL.size)
TRUNCATED = int(socket.MSG_TRUNC)  # a plain int: `flags & socket.MSG_TRUNC` is an enum operation
# in Python (~1 us), paid on every packet the kernel reads


# (peer, packet type, body, when it reached the socket or None) -> None; raises ProtocolError
Receive = Callable[[Peer, int, memoryview, float | None], None]


class Multiplexer:
    """Accepts participants, reads their packets into ``receive``, writes what is queued."""

    def __init__(self, socket_path: Path, realtime: bool, receive: Receive,
                 departed: Callable[[Peer, str], None], bus_time: Callable[[], int],
                 undelivered: set[Peer]) -> None:
        self.socket_path = Path(socket_path)
        self.realtime = realtime  # every packet waiting is read at once, and stamped on arrival
        self.receive = receive
        self.departed = departed
        self.bus_time = bus_time  # for the log line of a departure
        self.closing = False  # the run has ended: departures are expected, logged as INFO
        self.connections: dict[int, Connection] = {}  # by file descriptor
        self.peers: dict[int, Peer] = {}  # by id()
        self.backlog: set[Connection] = set()  # with packets waiting for a writable socket
        self.corks: set[Connection] = set()  # shared, with packets for channels not yet sent
        self.undelivered = undelivered  # observers with records not yet packed
        self.selector = selectors.DefaultSelector()
        self.stop_reason: str | None = None
        self.listener = Listener(self.socket_path, realtime, bus_time)
        # virtual time: the plain case of a packet's yields, taken natively; the offset it
        # leaves the rest from (bench/bus/server/native_yields.py)
        self.native: Callable[[Connection, bytes], int] | None = None
        self._wakeup: tuple[socket.socket, socket.socket] | None = None

    # -- lifecycle -------------------------------------------------------------------------

    def listen(self) -> None:
        self.selector.register(self.listener.listen(), selectors.EVENT_READ, None)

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
        for conn in list(self.connections.values()):
            self._close(conn)
        if self.listener.sock is not None:
            self.selector.unregister(self.listener.sock)
        self.listener.close()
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
        self.uncork()
        with contextlib.suppress(OSError, ValueError):
            select.select(list(self.selector.get_map()), [], [], timeout)

    def uncork(self) -> None:
        """What is queued for shared connections' channels, sent: one BUNDLE each."""
        if self.corks:
            for conn in self.corks:
                conn.uncork()
            self.corks.clear()

    def poll(self, timeout: float | None) -> bool:
        """Wait up to ``timeout`` for sockets, serve what is ready; True if a peer was reaped
        (its last packets may have handed the kernel frames)."""
        self.uncork()
        for key, mask in self.selector.select(timeout):
            if key.data is None:
                self._accept()
            elif key.data == "wakeup":
                with_contents = key.fileobj
                assert isinstance(with_contents, socket.socket)
                with contextlib.suppress(BlockingIOError):
                    with_contents.recv(4096)
            else:
                conn: Connection = key.data
                if mask & selectors.EVENT_WRITE and conn.sock.fileno() >= 0:
                    conn.flush()
                if mask & selectors.EVENT_READ and conn.sock.fileno() >= 0:
                    self._read(conn)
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
        for sock in self.listener.accept():
            conn = Connection(sock, backlog=self.backlog, corks=self.corks)
            self.connections[sock.fileno()] = conn
            self.selector.register(sock, selectors.EVENT_READ, conn)

    def _read(self, conn: Connection, drain: bool = False) -> None:
        """Read one packet (virtual time: the selector is level-triggered and reports the rest
        again), or in real time all that are there, so that they are in the ports before the
        kernel arbitrates.

        A client that closes with unread data makes the next read fail with ECONNRESET, which
        Linux reports *before* the packets it had already sent; those were sent successfully,
        so they are read and handled before the connection is dropped.
        """
        reset = False
        while conn.sock.fileno() >= 0:
            try:
                data, ancillary, flags, _ = conn.sock.recvmsg(p.MAX_PACKET, ARRIVAL_SPACE)
            except BlockingIOError:
                if reset:
                    self.drop_connection(conn, "connection reset")
                return
            except ConnectionResetError:
                if reset:  # reported twice in a row: nothing more to read
                    self.drop_connection(conn, "connection reset")
                    return
                reset = True
                continue
            except OSError as exc:
                self.drop_connection(conn, f"socket error: {exc}", logging.WARNING)
                return
            if not data:
                self.drop_connection(conn, "connection closed")
                return
            if flags & TRUNCATED:
                self.drop_connection(conn, f"protocol error: packet longer than {p.MAX_PACKET} "
                                           "bytes", logging.ERROR)
                return
            arrival = self._arrival(ancillary) if ancillary else None
            if conn.plain is None and conn.channels is None:  # its first packet says which
                if data[0] == p.BUNDLE:
                    conn.channels = {}
                else:
                    conn.plain = self._peer(conn, None)
            if conn.plain is not None:
                if self.native is None or self.native(conn, data) < len(data):
                    self._receive(conn.plain, memoryview(data), arrival)
            else:
                self._unbundle(conn, data, arrival)
            if not (reset or drain or self.realtime):
                return

    def _unbundle(self, conn: Connection, data: bytes, arrival: float | None) -> None:
        """Hand each entry of a shared connection's BUNDLE to its channel's participant."""
        assert conn.channels is not None
        start = self.native(conn, data) if self.native is not None else 0
        if start >= len(data):
            return
        try:
            if data[0] != p.BUNDLE:
                raise ProtocolError("a shared connection sends BUNDLE packets only")
            entries = list(p.iter_bundle(memoryview(data)[max(1, start):]))
        except ProtocolError as exc:
            self.drop_connection(conn, f"protocol error: {exc}", logging.ERROR)
            return
        for channel, packet in entries:
            if channel in conn.dropped:
                continue  # sent before the process heard that its participant was dropped
            peer = conn.channels.get(channel)
            if not packet:  # the client closed the channel: its participant leaves
                if peer is not None:
                    self.drop(peer, "left", self._departure_level(peer), tell=False)
                continue
            if peer is None:
                peer = conn.channels[channel] = self._peer(conn, channel)
            self._receive(peer, packet, arrival)
            if conn.sock.fileno() < 0:
                return

    def _peer(self, conn: Connection, channel: int | None) -> Peer:
        peer = Peer(conn, channel)
        self.peers[id(peer)] = peer
        return peer

    def _receive(self, peer: Peer, packet: memoryview, arrival: float | None) -> None:
        try:
            if not peer.greeted and packet[0] != p.HELLO:
                raise ProtocolError("the first packet must be HELLO")
            self.receive(peer, packet[0], packet[1:], arrival)
        except (ProtocolError, struct.error) as exc:
            self.drop(peer, f"protocol error: {exc}", logging.ERROR)

    def _reap(self, conn: Connection) -> None:
        """A connection we can no longer write to: handle what it still sent, then drop it."""
        self._read(conn, drain=True)
        self.drop_connection(conn, conn.broken or "connection lost")

    def _departure_level(self, peer: Peer) -> int:
        return logging.INFO if self.closing or not peer.timed else logging.WARNING

    def update_interest(self) -> bool:
        """Write interest follows each queue; broken connections are reaped. True if any was."""
        reaped = False
        for conn in list(self.backlog):
            if conn.broken and conn.sock.fileno() >= 0:
                self._reap(conn)
                reaped = True
            if conn.sock.fileno() < 0:
                self.backlog.discard(conn)
                continue
            want = selectors.EVENT_READ | (selectors.EVENT_WRITE if conn.outq else 0)
            if want != conn.interest:
                self.selector.modify(conn.sock, want, conn)
                conn.interest = want
            if not conn.outq:
                self.backlog.discard(conn)
        return reaped

    def flush_observers(self) -> None:
        """Records pending for observers packed and sent, with what is corked for channels."""
        for peer in self.undelivered:
            peer.deliver_pending()
        self.undelivered.clear()
        self.uncork()

    def drain(self, seconds: float) -> None:
        """Give receivers up to ``seconds`` to take what is queued for them."""
        deadline = time.monotonic() + seconds
        for peer in self.peers.values():
            peer.deliver_pending()
        self.uncork()
        while (any(conn.outq for conn in self.connections.values())
               and time.monotonic() < deadline):
            self.poll(max(0.0, deadline - time.monotonic()))

    def drop(self, peer: Peer, reason: str, level: int, tell: bool = True) -> None:
        """``peer`` leaves: its connection is closed, or on a shared one its channel (and the
        process is told so, unless it closed the channel itself)."""
        conn = peer.conn
        if peer.channel is None:
            self.drop_connection(conn, reason, level)
            return
        if conn.channels is None or conn.channels.get(peer.channel) is not peer:
            return
        self._depart(peer, reason, level)
        del conn.channels[peer.channel]
        if tell and conn.sock.fileno() >= 0:
            conn.dropped.add(peer.channel)
            conn.queue(peer.channel, b"")

    def drop_connection(self, conn: Connection, reason: str, level: int | None = None) -> None:
        """Every participant on ``conn`` leaves (``level``: by default as its kind says)."""
        if conn.sock.fileno() < 0:
            return
        for peer in conn.peers():
            self._depart(peer, reason, self._departure_level(peer) if level is None else level)
        self._close(conn)

    def _depart(self, peer: Peer, reason: str, level: int) -> None:
        log.log(level, "participant %s left at bus time %.6f s: %s", peer.label,
                self.bus_time() / NS_PER_S, reason)
        self.peers.pop(id(peer), None)
        self.undelivered.discard(peer)
        self.departed(peer, reason)

    def _close(self, conn: Connection) -> None:
        self.backlog.discard(conn)  # nothing queued for a closed socket may hold the clock
        self.corks.discard(conn)
        conn.outq.clear()
        for peer in conn.peers():
            self.peers.pop(id(peer), None)
            self.undelivered.discard(peer)
        fileno = conn.sock.fileno()
        if fileno >= 0:
            self.selector.unregister(conn.sock)
            self.connections.pop(fileno, None)
            conn.sock.close()
