"""The kernel's answers to participants' packets: greeting, opening lines, serial links and
signals, filters, frames, yields, queries, departures.

Split from :mod:`bench.bus.kernel`, which owns the state these handlers change (declared here
for the type checker) and moves the clock. A request that cannot be served gets an ERROR
packet and the connection lives on; a packet that breaks the protocol raises
:class:`~bench.errors.ProtocolError`, and the server drops that one connection.
"""

from __future__ import annotations

import logging
import time
from abc import abstractmethod
from typing import Any

from bench.bus import protocol as p
from bench.bus.config import KernelConfig
from bench.bus.confinement import Confinement
from bench.bus.line import NS_PER_S, CanLine, Frame
from bench.bus.peer import Peer, Port
from bench.bus.serial_links import SERIAL_BASE, SerialLinks
from bench.bus.server import Server
from bench.bus.signals import SignalBoard
from bench.bus.wakes import WakeQueue
from bench.errors import ProtocolError, UnknownLineError

STARTED_PREFIX = "hil-bench bus: bus time starts with "
log = logging.getLogger("bench.kernel")


class Handlers(Server):
    config: KernelConfig
    realtime: bool
    lines: list[CanLine]
    by_name: dict[str, CanLine]
    attached: list[list[tuple[Peer, Port]]]
    receivers: list[list[tuple[Peer, Port]]]
    timed: list[Peer]
    wakes: WakeQueue
    faults: Confinement
    signals: SignalBoard
    serial: SerialLinks
    awaiting: int
    joined: int
    held: bool
    t0: float
    wall_start: float
    cpu_start: float
    departures: list[dict[str, Any]]

    @abstractmethod
    def report(self) -> dict[str, Any]:
        """The end-of-run report (the kernel's), also answered to a stats query."""

    def bus_time_now(self) -> int:
        """The bus time an untimed frame is released at: now, or in realtime the wall clock
        when its packet reached the kernel's socket (not when the kernel got round to reading
        it: a frame that was waiting while the kernel slept towards an instant competes in
        that instant's arbitration, as in a controller's queue)."""
        if self.realtime and not self.held:
            wall = self.arrival if self.arrival is not None else time.monotonic()
            return max(self.now, int((wall - self.t0) * NS_PER_S))
        return self.now

    def on_hello(self, peer: Peer, body: memoryview) -> None:
        version, timed = p.unpack(p.HELLO_BODY, body, "HELLO")
        name = p.decode_text(body[p.HELLO_BODY.size :], "participant name")
        if version != p.VERSION:
            raise ProtocolError(f"protocol version {version}, this kernel speaks {p.VERSION}")
        if any(other.name == name for other in self.peers.values() if other.greeted):
            peer.send(bytes((p.ERROR,)) + f"a participant named {name!r} is connected".encode())
            raise ProtocolError(f"duplicate participant name {name!r}")
        peer.name, peer.timed, peer.greeted = name, bool(timed), True
        if peer.timed:
            if self.ended:
                raise ProtocolError("the run has ended")
            self.timed.append(peer)
            self.awaiting += 1  # it holds the clock until its first yield
            peer.awaiting = True
            peer.woken_wall = time.monotonic()
        joined_at = self.bus_time_now()  # realtime: the wall clock's bus time, not the last event
        peer.send(bytes((p.WELCOME,)) + p.WELCOME_BODY.pack(int(self.realtime), joined_at, self.t0))
        log.info("participant %s joined (%s)", peer.label, "timed" if peer.timed else "observer")

    def on_open(self, peer: Peer, body: memoryview) -> None:
        (options,) = p.unpack(p.OPEN_BODY, body, "OPEN")
        name = p.decode_text(body[p.OPEN_BODY.size :], "line name")
        line = self.by_name.get(name)
        if line is None:
            self.open_serial(peer, name)
            return
        if line.index in peer.ports:
            peer.send(bytes((p.ERROR,)) + f"line {name!r} is already open here".encode())
            return
        port = Port(
            line.index, bool(options & p.OPT_WAKE_ON_RX), self.config.tx_queue,
        )
        peer.ports[line.index] = port
        self.attached[line.index].append((peer, port))
        self.update_receivers(line.index)
        peer.send(
            bytes((p.OPENED,)) + p.OPENED_BODY.pack(line.index, line.bitrate, port.tx_queue)
        )

    def open_serial(self, peer: Peer, name: str) -> None:
        if any(self.serial.specs[port - SERIAL_BASE].name == name
               for port in peer.ports if port >= SERIAL_BASE):
            peer.send(bytes((p.ERROR,)) + f"serial link {name!r} is already open here".encode())
            return
        opened = self.serial.open(peer, name, self.config.tx_queue)
        if opened is None:
            serial = ", ".join(self.serial.by_name)
            links = f"; serial links: {serial}" if serial else ""
            error = UnknownLineError(
                f"unknown line {name!r}; this kernel has: {', '.join(self.by_name)}{links}"
            )
            peer.send(bytes((p.ERROR,)) + str(error).encode())
            return
        index, baud = opened
        peer.send(bytes((p.OPENED,)) + p.OPENED_BODY.pack(index, baud, self.config.tx_queue))

    def on_open_signal(self, peer: Peer, body: memoryview) -> None:
        (mode,) = p.unpack(p.OPEN_SIGNAL_BODY, body, "OPEN_SIGNAL")
        name = p.decode_text(body[p.OPEN_SIGNAL_BODY.size :], "signal name")
        if not 1 <= mode <= 3:
            raise ProtocolError(f"signal mode {mode}: 1 subscribe, 2 publish, 3 both")
        index = self.signals.open(peer, name, bool(mode & 1), bool(mode & 2))
        peer.send(bytes((p.SIGNAL_OPENED,)) + p.SIGNAL_OPENED_BODY.pack(index))

    def on_filter(self, peer: Peer, body: memoryview) -> None:
        line, accept_all = p.unpack(p.FILTER_HEAD, body, "FILTER")
        entries = body[p.FILTER_HEAD.size :]
        if line not in peer.ports or len(entries) % p.FILTER_ENTRY.size:
            raise ProtocolError("FILTER for a line that is not open, or a torn entry")
        parsed = [tuple(e) for e in p.FILTER_ENTRY.iter_unpack(entries)]
        receive = [(i, m, kind) for i, m, kind in parsed if not kind & p.FILTER_WAKE]
        wake = [(i, m, kind & ~p.FILTER_WAKE) for i, m, kind in parsed if kind & p.FILTER_WAKE]
        port = peer.ports[line]
        port.filters = None if accept_all else receive
        port.wake_filters = wake or None
        self.update_receivers(line)

    def update_receivers(self, line: int) -> None:
        self.receivers[line] = [(q, port) for q, port in self.attached[line] if port.filters != []]

    def on_send(self, peer: Peer, body: memoryview) -> None:
        if peer.timed and not peer.awaiting:
            raise ProtocolError("a timed participant sends only inside its step (with YIELD)")
        self.accept_frames(peer, body)

    def on_yield(self, peer: Peer, body: memoryview) -> None:
        if not (peer.timed and peer.awaiting):
            raise ProtocolError("YIELD from a participant that was not woken")
        next_wake, frames = p.split_timed(body)
        self.accept_frames(peer, frames)
        first = not peer.joined
        too_early = next_wake < self.now or (next_wake == self.now and not first)
        if next_wake != p.NO_WAKE and too_early:
            raise ProtocolError(
                f"next wake {next_wake} ns is not after the current bus time {self.now} ns"
            )
        self.wakes.schedule(peer, None if next_wake == p.NO_WAKE else next_wake)
        peer.awaiting = False
        self.awaiting -= 1
        if first:
            peer.joined = True
            self.joined += 1
            if self.held and self.joined >= self.config.participants:
                self.held = False
                self.t0 = time.monotonic() - self.now / NS_PER_S
                self.wall_start = time.monotonic()
                self.cpu_start = time.process_time()
                log.info("%d timed participants joined: bus time starts", self.joined)
                print(f"{STARTED_PREFIX}{self.joined} participants", flush=True)

    def accept_frames(self, peer: Peer, body: memoryview) -> None:
        release_now = self.bus_time_now()
        for line, asked, can_id, flags, dlc, data in p.iter_records(body):
            if line == p.SIGNAL_LINE:
                at = release_now if asked == p.NOW else asked
                if at < self.now:
                    raise ProtocolError(f"signal published for {at} ns, before {self.now} ns")
                self.signals.publish(peer, can_id, at, data)
                continue
            port = peer.ports.get(line)
            if port is None:
                raise ProtocolError(f"frame for line index {line}, which it has not opened")
            if asked == p.NOW or (asked < release_now and not peer.timed):
                release = release_now  # untimed: the current bus time
            elif asked < self.now:
                raise ProtocolError(f"frame released at {asked} ns, before bus time {self.now}")
            else:
                release = asked
            if line >= SERIAL_BASE:
                self.serial.write(peer, port, release, dlc, bytes(data))
                continue
            extended = bool(flags & p.FLAG_EXTENDED)
            if flags & ~(p.FLAG_EXTENDED | p.FLAG_REMOTE) or dlc > 8 or can_id >> (
                29 if extended else 11
            ):
                raise ProtocolError(f"invalid frame: ID 0x{can_id:X}, flags 0x{flags:X}, DLC {dlc}")
            port.in_flight += 1
            if port.in_flight > port.tx_queue:
                raise ProtocolError(f"more than {port.tx_queue} frames in its transmit queue")
            peer.seq += 1
            frame = Frame(can_id, flags, dlc, bytes(data), extended, bool(flags & p.FLAG_REMOTE),
                          release, peer, peer.name, peer.seq)
            frame.port = port
            self.lines[line].submit(frame)

    def on_query(self, peer: Peer, body: memoryview) -> None:
        what = p.parse_json(body).get("what")
        if what == "lines":
            reply: dict[str, Any] = {
                "lines": [{"name": ln.name, "bitrate": ln.bitrate} for ln in self.lines]
            }
        elif what == "stats":
            reply = self.report()
        elif what == "inject":
            reply = self.on_inject(p.parse_json(body))
        else:
            raise ProtocolError(f"unknown query {what!r}")
        peer.send(p.json_packet(p.REPLY, reply))

    def on_inject(self, request: dict[str, Any]) -> dict[str, Any]:
        """``{"what": "inject", "line": NAME, "count": N, "can_id": ID or null}``: the next N
        frames (of that ID) on the line suffer a bit error."""
        line = self.by_name.get(str(request.get("line")))
        count, can_id = request.get("count", 1), request.get("can_id")
        if line is None or not isinstance(count, int) or count < 1 or not (
            can_id is None or isinstance(can_id, int)
        ):
            raise ProtocolError(f"inject needs a known line, a count >= 1, an ID or null: "
                                f"{request}")
        self.faults.inject(line.index, can_id, count)
        return {"ok": True}

    def forget(self, peer: Peer, reason: str) -> None:
        """Take a departed participant out of the clock and off its lines."""
        peer.gone = True
        self.undelivered.discard(peer)
        self.signals.forget(peer)
        self.serial.forget(peer)
        for index in peer.ports:
            if index >= SERIAL_BASE:
                continue
            self.attached[index] = [(q, port) for q, port in self.attached[index] if q is not peer]
            self.update_receivers(index)
        if peer in self.timed:
            self.timed.remove(peer)
            if peer.awaiting:
                self.awaiting -= 1
            if peer.joined:
                self.joined -= 1
        if peer.greeted:
            self.departures.append(
                {"name": peer.name, "pid": peer.pid, "bus_time_s": self.now / NS_PER_S,
                 "reason": reason}
            )
