"""One client connection to a kernel: connect, greet, open lines, exchange packets.

Both kinds of client use it: the python-can ``simcan`` bus (an observer that sends untimed
frames) and :class:`~bench.bus.client.participant.Participant` (a timed process in the clock).
A connection that fails gives one clear error naming the socket it tried and how to start a
kernel; an unknown line gives one clear error listing the lines that exist.
"""

from __future__ import annotations

import os
import select
import socket
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import can

from bench.bus import protocol as p
from bench.bus.paths import SOCKET_ENV, resolve_socket_path
from bench.bus.rt_sched import lock_memory_if_asked
from bench.bus.wire import validate
from bench.errors import (
    BenchError,
    BenchTimeoutError,
    KernelStopped,
    KernelUnreachableError,
    ProtocolError,
    UnknownLineError,
)
from bench.units import NS_PER_S

REPLY_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class OpenedLine:
    index: int
    name: str
    bitrate: int
    tx_queue: int


def message_record(line: int, release_ns: int, msg: can.Message) -> bytes:
    """The SEND record of a python-can message (validated for classic CAN first)."""
    validate(msg)
    flags = (p.FLAG_EXTENDED if msg.is_extended_id else 0) | (
        p.FLAG_REMOTE if msg.is_remote_frame else 0
    )
    data = b"" if msg.is_remote_frame else bytes(msg.data)
    return p.pack_record(line, release_ns, msg.arbitration_id, flags, msg.dlc, data)


def record_message(record: p.Record, channel: str, epoch: float = 0.0) -> can.Message:
    """The python-can message of a delivered frame record, stamped with its bus time (plus
    ``epoch``, the absolute time of bus time 0, for absolute timestamps)."""
    _, time_ns, can_id, flags, dlc, data = record
    timestamp = epoch + time_ns / NS_PER_S
    if flags & p.FLAG_ERROR:
        return can.Message(timestamp=timestamp, is_error_frame=True, channel=channel,
                           arbitration_id=can_id, is_rx=not flags & p.FLAG_OWN, check=False)
    remote = bool(flags & p.FLAG_REMOTE)
    return can.Message(
        timestamp=timestamp,
        arbitration_id=can_id,
        is_extended_id=bool(flags & p.FLAG_EXTENDED),
        is_remote_frame=remote,
        dlc=dlc,
        data=None if remote else data[:dlc],
        channel=channel,
        is_rx=not flags & p.FLAG_OWN,
        check=False,
    )


def connect(path: Path) -> socket.socket:
    """A connected socket to the kernel at ``path``, or one clear error saying how to start one."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    try:
        sock.connect(str(path))
    except OSError as exc:
        sock.close()
        raise KernelUnreachableError(
            f"no hil-bench kernel at {path} ({exc.strerror or exc}): start one with "
            f"`hil-bench bus --line NAME:BITRATE`, or set {SOCKET_ENV} to its socket"
        ) from None
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, p.SOCKET_BUFFER)
    lock_memory_if_asked()  # a process of a run started with --mlock
    return sock


def receive(sock: socket.socket, path: Path, timeout: float | None) -> bytes | None:
    """The next packet on ``sock``, or None when ``timeout`` seconds pass without one; the
    kernel gone is :class:`KernelStopped`."""
    if timeout is not None:
        ready, _, _ = select.select([sock], [], [], max(0.0, timeout))
        if not ready:
            return None
    try:
        packet = sock.recv(p.MAX_PACKET)
    except OSError as exc:
        raise KernelStopped(f"lost the kernel at {path} ({exc})") from None
    if not packet:
        raise KernelStopped(f"the kernel at {path} closed the connection")
    return packet


class Link:
    """A connection to the kernel at ``socket_path`` (see :mod:`bench.bus.paths`)."""

    def __init__(self, name: str, timed: bool, socket_path: str | os.PathLike[str] | None = None):
        self.path = resolve_socket_path(socket_path)
        self.sock = connect(self.path)
        self._greet(name, timed)

    def _greet(self, name: str, timed: bool) -> None:
        self.backlog: list[bytes] = []  # packets read while waiting for a reply
        self.lines: dict[int, OpenedLine] = {}
        self.send(bytes((p.HELLO,)) + p.HELLO_BODY.pack(p.VERSION, int(timed)) + name.encode())
        body = self._reply(p.WELCOME, "greeting")
        clock, self.now_ns, self.t0 = p.unpack(p.WELCOME_BODY, body, "WELCOME")
        self.realtime = bool(clock)
        self.name = name

    def send(self, packet: bytes) -> None:
        try:
            self.sock.sendall(packet)
        except OSError as exc:
            raise KernelStopped(f"the kernel at {self.path} went away ({exc})") from None

    def recv(self, timeout: float | None) -> bytes | None:
        """The next packet, or None when ``timeout`` seconds pass without one."""
        if self.backlog:
            return self.backlog.pop(0)
        return receive(self.sock, self.path, timeout)

    def _reply(self, kind: int, what: str) -> memoryview:
        deadline = time.monotonic() + REPLY_TIMEOUT_S
        held: list[bytes] = []
        try:
            while True:
                packet = self.recv(deadline - time.monotonic())
                if packet is None:
                    raise BenchTimeoutError(f"no {what} reply from the kernel at {self.path}")
                if packet[0] == kind:
                    return memoryview(packet)[1:]
                if packet[0] == p.ERROR:
                    text = packet[1:].decode(errors="replace")
                    error = UnknownLineError if text.startswith("unknown line") else BenchError
                    raise error(text)
                if packet[0] == p.ENDED:
                    raise KernelStopped(p.ended_reason(packet))
                held.append(packet)
        finally:
            self.backlog[:0] = held

    def open(self, line: str, *, wake_on_rx: bool = False,
             wake_on_tx: bool = False) -> OpenedLine:
        """Attach to ``line``. Every frame sent comes back as a transmit confirmation
        (FLAG_OWN), which frees its queue slot; clients keep it only when asked to; with
        ``wake_on_tx`` it wakes a timed participant at the frame's end."""
        options = (p.OPT_WAKE_ON_RX if wake_on_rx else 0) | (p.OPT_WAKE_ON_TX if wake_on_tx
                                                               else 0)
        self.send(bytes((p.OPEN,)) + p.OPEN_BODY.pack(options) + line.encode())
        index, bitrate, tx_queue = p.unpack(p.OPENED_BODY, self._reply(p.OPENED, "open"), "OPENED")
        opened = OpenedLine(index, line, bitrate, tx_queue)
        self.lines[index] = opened
        return opened

    def open_signal(self, name: str, subscribe: bool, publish: bool) -> int:
        """Attach to the I/O signal ``name``; its index in signal records."""
        mode = (1 if subscribe else 0) | (2 if publish else 0)
        self.send(bytes((p.OPEN_SIGNAL,)) + p.OPEN_SIGNAL_BODY.pack(mode) + name.encode())
        (index,) = p.unpack(p.SIGNAL_OPENED_BODY, self._reply(p.SIGNAL_OPENED, "signal"),
                            "SIGNAL_OPENED")
        return int(index)

    def set_filters(self, line: int, filters: list[dict[str, Any]] | None,
                    wake: list[dict[str, Any]] | None = None) -> None:
        """python-can filter dicts (``can_id``, ``can_mask``, optional ``extended``);
        ``wake``: of the accepted frames, those that wake a wake-on-rx port (None: all;
        ``[]``: none, the frames wait for its next wake)."""
        entries = b""
        for flag, group in ((0, filters or []), (p.FILTER_WAKE, wake or [])):
            for f in group:
                kind = p.FILTER_ANY if "extended" not in f else (
                    p.FILTER_EXT if f["extended"] else p.FILTER_STD
                )
                entries += p.FILTER_ENTRY.pack(f["can_id"], f["can_mask"], kind | flag)
        flags = (p.FILTER_ACCEPT_ALL if filters is None else 0) | (
            0 if wake is None else p.FILTER_WAKE_LISTED)
        head = p.FILTER_HEAD.pack(line, flags)
        self.send(bytes((p.FILTER,)) + head + entries)

    def query(self, what: str, **arguments: Any) -> dict[str, Any]:
        self.send(p.json_packet(p.QUERY, {"what": what, **arguments}))
        return p.parse_json(self._reply(p.REPLY, f"{what} query"))

    def close(self) -> None:
        self.sock.close()


def expect_records(packet: bytes) -> list[p.Record]:
    if packet[0] != p.DELIVER:
        raise ProtocolError(f"unexpected packet type 0x{packet[0]:02X} from the kernel")
    return list(p.iter_records(memoryview(packet)[1:]))
