"""The kernel's answers to participants' packets: greeting, opening lines, serial links and
signals, filters, frames, yields, queries, departures.

Handed to the :class:`~bench.bus.server.multiplexer.Multiplexer` as what to call for each packet;
it changes the clock's roster, the lines' queues and attachments, never the clock itself. A
request that cannot be served gets an ERROR packet and the connection lives on; a packet that
breaks the protocol raises :class:`~bench.errors.ProtocolError`, and the multiplexer drops that
one connection.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from typing import Any

from bench.bus import protocol as p
from bench.bus.config import KernelConfig
from bench.bus.protocol import SERIAL_BASE
from bench.bus.reports import Departure, KernelStats
from bench.bus.server._core import Delivery
from bench.bus.server.attachments import Attachments
from bench.bus.server.clock import BusClock, Roster
from bench.bus.server.confinement import Confinement
from bench.bus.server.lateness import Lateness
from bench.bus.server.line import CanLine, Frame
from bench.bus.server.peer import Peer, Port
from bench.bus.server.serial_links import SerialLinks
from bench.bus.server.signals import SignalBoard
from bench.bus.server.wakes import WakeQueue
from bench.errors import ProtocolError, UnknownLineError
from bench.units import NS_PER_S

STARTED_PREFIX = "hil-bench bus: bus time starts with "
log = logging.getLogger("bench.kernel")


class Requests:
    def __init__(self, config: KernelConfig, clock: BusClock, roster: Roster, wakes: WakeQueue,
                 lines: list[CanLine], attachments: Attachments, faults: Confinement,
                 signals: SignalBoard, serial: SerialLinks,
                 report: Callable[[], KernelStats]) -> None:
        self.config, self.clock, self.roster, self.wakes = config, clock, roster, wakes
        self.lines, self.attachments, self.faults = lines, attachments, faults
        self.signals, self.serial, self.report = signals, serial, report
        self.by_name = {line.name: line for line in lines}
        self.names: set[str] = set()  # greeted participants
        self.departures: list[Departure] = []
        self.arrival: float | None = None  # realtime: when the packet being handled arrived
        self.lateness = Lateness()  # realtime: steps, overruns, the receivers' lag
        self.delivery: Delivery  # (the kernel's, made after this: it needs the sockets)
        self.table: dict[int, Callable[[Peer, memoryview], None]] = {
            p.HELLO: self.on_hello, p.OPEN: self.on_open, p.FILTER: self.on_filter,
            p.SEND: self.on_send, p.YIELD: self.on_yield, p.QUERY: self.on_query,
            p.OPEN_SIGNAL: self.on_open_signal, p.LAG_REPORT: self.lateness.on_report,
            p.AHEAD: self.on_ahead,
        }

    def receive(self, peer: Peer, kind: int, body: memoryview, arrival: float | None) -> None:
        handler = self.table.get(kind)
        if handler is None:
            raise ProtocolError(f"unknown packet type 0x{kind:02X}")
        self.arrival = arrival
        handler(peer, body)

    def release_time(self) -> int:
        return self.clock.release_time(self.arrival, self.roster.held)

    def on_hello(self, peer: Peer, body: memoryview) -> None:
        version, timed = p.unpack(p.HELLO_BODY, body, "HELLO")
        name = p.decode_text(body[p.HELLO_BODY.size :], "participant name")
        if version != p.VERSION:
            raise ProtocolError(f"protocol version {version}, this kernel speaks {p.VERSION}")
        if name in self.names:
            peer.send(bytes((p.ERROR,)) + f"a participant named {name!r} is connected".encode())
            raise ProtocolError(f"duplicate participant name {name!r}")
        peer.name, peer.timed, peer.greeted = name, bool(timed & 1), True
        peer.lookahead = peer.timed and bool(timed & p.HELLO_LOOKAHEAD)
        self.names.add(name)
        if peer.timed:
            if self.clock.ended:
                raise ProtocolError("the run has ended")
            self.roster.greet(peer)
        joined_at = self.release_time()  # realtime: the wall clock's bus time, not the last event
        peer.send(bytes((p.WELCOME,))
                  + p.WELCOME_BODY.pack(int(self.clock.realtime), joined_at, self.clock.t0))
        log.info("participant %s joined (%s)", peer.label, "timed" if peer.timed else "observer")

    def on_open(self, peer: Peer, body: memoryview) -> None:
        (options,) = p.unpack(p.OPEN_BODY, body, "OPEN")
        name = p.decode_text(body[p.OPEN_BODY.size :], "line name")
        line = self.by_name.get(name)
        if line is None:
            self.open_serial(peer, name, bool(options & p.OPT_WAKE_ON_RX))
            return
        if line.index in peer.ports:
            peer.send(bytes((p.ERROR,)) + f"line {name!r} is already open here".encode())
            return
        port = Port(line.index, bool(options & p.OPT_WAKE_ON_RX), self.config.tx_queue,
                    wake_on_tx=bool(options & p.OPT_WAKE_ON_TX))
        self.attachments.attach(peer, port)
        peer.send(
            bytes((p.OPENED,)) + p.OPENED_BODY.pack(line.index, line.bitrate, port.tx_queue)
        )

    def open_serial(self, peer: Peer, name: str, wake_on_rx: bool) -> None:
        if any(self.serial.specs[port - SERIAL_BASE].name == name
               for port in peer.ports if port >= SERIAL_BASE):
            peer.send(bytes((p.ERROR,)) + f"serial link {name!r} is already open here".encode())
            return
        opened = self.serial.open(peer, name, self.config.tx_queue, wake_on_rx)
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

    def on_ahead(self, peer: Peer, body: memoryview) -> None:
        """Its signal values hold from ``lead`` ns after each of its wakes, at least (a plant
        that publishes what its sensors show after its next step): lookahead participants
        sampling them may run that far ahead of its wakes (server/lookahead.py). Checked from
        its first yield on, in virtual time: one value earlier is a protocol error."""
        (lead,) = p.unpack(p.TIME_BODY, body, "AHEAD")
        if not peer.timed or peer.joined:
            raise ProtocolError("AHEAD comes from a timed participant before its first yield")
        if lead < 0:
            raise ProtocolError(f"AHEAD {lead} ns: a lead is not negative")
        peer.publish_lead = lead

    def on_filter(self, peer: Peer, body: memoryview) -> None:
        line, flags = p.unpack(p.FILTER_HEAD, body, "FILTER")
        port = peer.ports.get(line)
        if port is None or line >= SERIAL_BASE:
            raise ProtocolError("FILTER for a line that is not open")
        if flags & p.FILTER_SET_WAKE_ON_TX:
            port.wake_on_tx = bool(flags & p.FILTER_WAKE_ON_TX)
        port.self_ack = bool(flags & p.FILTER_SELF_ACK)
        port.silent = bool(flags & p.FILTER_SILENT)
        port.one_shot = bool(flags & p.FILTER_ONE_SHOT)
        self.attachments.set_filters(port, bool(flags & p.FILTER_ACCEPT_ALL),
                                     body[p.FILTER_HEAD.size :],
                                     listed=bool(flags & p.FILTER_WAKE_LISTED))

    def on_send(self, peer: Peer, body: memoryview) -> None:
        if peer.timed and not peer.awaiting:
            raise ProtocolError("a timed participant sends only inside its step (with YIELD)")
        self.accept_frames(peer, body)

    def on_yield(self, peer: Peer, body: memoryview) -> None:
        if not (peer.timed and peer.awaiting):
            raise ProtocolError("YIELD from a participant that was not woken")
        next_wake, frames = p.split_timed(body)
        if self.arrival is not None and peer.joined:  # realtime: from its wake to this yield
            self.lateness.step(peer, self.arrival)
        self.accept_frames(peer, frames)
        self.finish_yield(peer, next_wake)

    def finish_yield(self, peer: Peer, next_wake: int) -> None:
        """A yield whose frames are in: its next wake scheduled, the roster told (also the
        native core's, for the yields it takes: bench/bus/server/native_yields.py)."""
        now = self.clock.now
        too_early = next_wake < now or (next_wake == now and peer.joined)
        if self.clock.realtime and not self.roster.held:  # bus time runs on the wall clock
            self.schedule_late(peer, next_wake)
        elif next_wake != p.NO_WAKE and too_early:
            raise ProtocolError(
                f"next wake {next_wake} ns is not after the current bus time {now} ns"
            )
        else:
            self.wakes.schedule(peer, None if next_wake == p.NO_WAKE else next_wake)
        if not self.clock.realtime:  # (real time: values come late, the kernel's to place)
            peer.lead_enforced = peer.publish_lead
        if self.roster.yielded(peer):
            self.clock.start()
            log.info("%d timed participants joined: bus time starts", self.roster.joined)
            print(f"{STARTED_PREFIX}{self.roster.joined} participants", flush=True)

    def schedule_late(self, peer: Peer, next_wake: int) -> None:
        """Realtime: the bus went on while ``peer`` computed. It asks for a wake (or a frame
        came that was to wake it) that may have passed: it is woken at the wall clock's bus
        time then (and an overrun counted where its step was too long)."""
        wanted = [t for t in (None if next_wake == p.NO_WAKE else next_wake, peer.rx_wake)
                  if t is not None]
        peer.rx_wake = None
        if not wanted:
            self.wakes.schedule(peer, None)
            return
        soonest = self.release_time() + 1  # the next instant of the bus's own time
        if next_wake != p.NO_WAKE and peer.joined and self.arrival is not None:
            self.lateness.overran(peer, next_wake, self.arrival)
        self.wakes.schedule(peer, max(min(wanted), soonest, self.clock.now + 1))

    def accept_frames(self, peer: Peer, body: memoryview, start: int = 0) -> None:
        """A step's or a sender's records. Realtime: what a timed participant asked for at or
        before the current bus time came after its instant (it computed meanwhile): its frames
        start at their time if their line allows (:meth:`CanLine.submit_late`), anything else
        happens when it reached the kernel. The plain frames are taken in C
        (``bench/bus/server/_accept.c``), every other record here, in their order; from the
        record at ``start``, where the native core left off."""
        if len(body) % p.RECORD_SIZE:
            raise ProtocolError(f"frame records: {len(body)} bytes is not a multiple of "
                                f"{p.RECORD_SIZE}")
        now = self.clock.now
        release_now = self.release_time() if self.clock.realtime else now
        late_before = now if self.clock.realtime and peer.timed else -1
        late_frames: dict[int, list[Frame]] = {}
        offset = start
        while (offset := self.delivery.accept(peer, body, offset, now, release_now,
                                              late_before)) < len(body):
            self.accept_one(peer, p.FRAME_RECORD.unpack_from(body, offset), release_now,
                            late_before, late_frames)
            offset += p.RECORD_SIZE
        for line, frames in late_frames.items():
            started = self.lines[line].submit_late(frames, now, release_now)
            if started is not None:
                self.delivery.started(self.lines[line], started)

    def accept_one(self, peer: Peer, record: p.Record, release_now: int, late_before: int,
                   late_frames: dict[int, list[Frame]]) -> None:
        """One record that is not a plain frame taken now: a signal, a serial byte, an abort, a
        late frame, or a protocol error."""
        line, asked, can_id, flags, dlc, data = record
        now = self.clock.now
        late = asked != p.NOW and asked <= late_before
        if line == p.SIGNAL_LINE:
            at = release_now if asked == p.NOW or late else asked
            if at < now:
                raise ProtocolError(f"signal published for {at} ns, before {now} ns")
            if at < now + peer.lead_enforced:
                raise ProtocolError(f"signal published for {at} ns, less than the "
                                    f"{peer.lead_enforced} ns ahead of its wake at {now} ns "
                                    "it declared (AHEAD)")
            self.signals.publish_or_refuse(peer, can_id, at, data)
            return
        port = peer.ports.get(line)
        if port is None:
            raise ProtocolError(f"frame for line index {line}, which it has not opened")
        if asked == p.NOW or late or (asked < release_now and not peer.timed):
            release = release_now  # untimed (the current bus time), or late
        elif asked < now:
            raise ProtocolError(f"frame released at {asked} ns, before bus time {now}")
        else:
            release = asked
        if line >= SERIAL_BASE:
            if late:
                release = self.serial.late_release(peer, port, asked, now, release_now)
            self.serial.write(peer, port, release, dlc, bytes(data))
            return
        extended = bool(flags & p.FLAG_EXTENDED)
        if flags & ~(p.FLAG_EXTENDED | p.FLAG_REMOTE | p.FLAG_ABORT) or dlc > 8 or can_id >> (
            29 if extended else 11
        ):
            raise ProtocolError(f"invalid frame: ID 0x{can_id:X}, flags 0x{flags:X}, DLC {dlc}")
        if flags & p.FLAG_ABORT:
            self.abort(peer, port, line, release, can_id, extended)
            return
        port.in_flight += 1
        if port.in_flight > port.tx_queue:
            raise ProtocolError(f"more than {port.tx_queue} frames in its transmit queue")
        peer.seq += 1
        frame = Frame(can_id, flags, dlc, bytes(data), extended, bool(flags & p.FLAG_REMOTE),
                      asked if late else release, peer, peer.name, peer.seq)
        frame.port = port
        if late:
            late_frames.setdefault(line, []).append(frame)
        else:  # (a plain frame is the C's: only reached if the C left it, e.g. a line not here)
            self.lines[line].submit(frame)

    def abort(self, peer: Peer, port: Port, line: int, at: int, can_id: int,
              extended: bool) -> None:
        """A transmit request reset: the peer's frames of ``can_id`` not yet on the wire are
        taken back, each confirmed to it as aborted (its queue slot is free again)."""
        for frame in self.lines[line].take_back(peer, can_id, extended):
            port.in_flight -= 1
            peer.pending.append(p.pack_record(line, at, can_id, frame.flags | p.FLAG_OWN
                                              | p.FLAG_ABORT, frame.dlc, frame.data))

    def on_query(self, peer: Peer, body: memoryview) -> None:
        what = p.parse_json(body).get("what")
        if what == "lines":
            reply: Mapping[str, Any] = {
                "lines": [{"name": ln.name, "bitrate": ln.bitrate} for ln in self.lines]
            }
        elif what == "stats":
            reply = self.report()
        elif what == "clock":
            reply = self.clock_origin()
        elif what == "inject":
            reply = self.on_inject(p.parse_json(body))
        else:
            raise ProtocolError(f"unknown query {what!r}")
        peer.send(p.json_packet(p.REPLY, reply))

    def clock_origin(self) -> dict[str, Any]:
        """Where bus time 0 sits on the wall clock (Unix time), for python-can clients that
        want absolute timestamps; ``started`` is false while bus time waits for participants
        (the origin then moves when it starts)."""
        return {"clock": "realtime" if self.clock.realtime else "virtual",
                "started": not self.roster.held, "now_s": self.clock.now / NS_PER_S,
                "t0_unix": time.time() - time.monotonic() + self.clock.t0,
                "t0_monotonic": self.clock.t0}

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
        self.signals.forget(peer)
        self.serial.forget(peer)
        for index in peer.ports:
            if index < SERIAL_BASE:
                self.attachments.detach(peer, index)
        self.roster.forget(peer)
        if peer.greeted:
            self.names.discard(peer.name)
            self.departures.append(
                {"name": peer.name, "pid": peer.pid, "bus_time_s": self.clock.now / NS_PER_S,
                 "reason": reason}
            )
