"""Timed participants: processes that take part in the kernel's clock.

A participant registers timers (``call_at``, ``call_every``) and opens ports on lines; then
``run`` hands control to the kernel. Each time the kernel wakes it (ADVANCE to bus time ``now``)
it receives the frames that ended by ``now``, runs the timers due at ``now``, and yields back
with the frames it sent and the time of its next timer. ``sleep_until`` is the same loop for
script-style code. What a participant computes depends only on bus time and what it received,
so virtual-time runs are deterministic; the wall clock is read in real time only, to measure
the lag of the frames it reads (:mod:`bench.bus.client.receiver_lag`).

In real time the bus does not wait for anybody: a participant whose step runs past its next
wake is woken when it yields, late, and a periodic timer then runs once for the periods it
missed (``skipped_periods``); the kernel counts its missed wakes.
"""

from __future__ import annotations

import heapq
import itertools
import os
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

import can

from bench.bus import protocol as p
from bench.bus.client.link import Link, OpenedLine, message_record, record_message
from bench.bus.client.receiver_lag import ReceiverLag
from bench.errors import (
    ConfigError,
    FrameFormatError,
    KernelStopped,
    PastTimeError,
    ProtocolError,
    TxQueueFullError,
)

Callback = Callable[[], None]


class Timer:
    """A registered timer; ``cancel()`` stops it."""

    def __init__(self, when: int, period: int | None, callback: Callback) -> None:
        self.when, self.period, self.callback = when, period, callback
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True


class Port:
    """A participant's attachment to one line: send frames, receive them."""

    def __init__(self, owner: Participant, line: OpenedLine, receive_own: bool) -> None:
        self.owner, self.line, self.receive_own = owner, line, receive_own
        self.in_flight = 0
        self.inbox: deque[can.Message] = deque()
        self.on_message: Callable[[can.Message], None] | None = None
        # Raw path for emulated controllers: every record, own confirmations included.
        self.on_record: Callable[[p.Record], None] | None = None

    @property
    def tx_free(self) -> int:
        return self.line.tx_queue - self.in_flight

    def send(self, msg: can.Message, at_ns: int | None = None) -> None:
        """Queue ``msg`` to enter arbitration at ``at_ns`` (default: the current bus time)."""
        release = self._reserve(at_ns)
        self.owner.outbox.append(message_record(self.line.index, release, msg))

    def send_frame(
        self, can_id: int, data: bytes, extended: bool = False, at_ns: int | None = None
    ) -> None:
        """:meth:`send` for firmware that holds raw frames: no ``can.Message`` is built."""
        if len(data) > 8 or not 0 <= can_id < (1 << (29 if extended else 11)):
            raise FrameFormatError(
                f"ID 0x{can_id:X} with {len(data)} data bytes does not fit a classic CAN frame"
            )
        release = self._reserve(at_ns)
        flags = p.FLAG_EXTENDED if extended else 0
        self.owner.outbox.append(
            p.pack_record(self.line.index, release, can_id, flags, len(data), data)
        )

    def abort_frames(self, can_id: int, extended: bool = False,
                     at_ns: int | None = None) -> None:
        """Take back this port's frames of ``can_id`` that have not started on the wire (a
        controller's transmit request reset); each comes back with FLAG_ABORT | FLAG_OWN."""
        at = self.owner.now if at_ns is None else at_ns
        flags = p.FLAG_ABORT | (p.FLAG_EXTENDED if extended else 0)
        self.owner.outbox.append(p.pack_record(self.line.index, at, can_id, flags, 0, b""))

    def _reserve(self, at_ns: int | None) -> int:
        """Take a transmit slot for a frame released at ``at_ns``; return the release time."""
        if self.in_flight >= self.line.tx_queue:
            raise TxQueueFullError(
                f"{self.owner.name}: all {self.line.tx_queue} transmit slots on line "
                f"{self.line.name} are busy"
            )
        release = self.owner.now if at_ns is None else at_ns
        # realtime: a time before the wake is a model's (an ISR that started when its late
        # wake was due); the kernel starts the frame then if its line allows, else now
        if release < self.owner.now and not self.owner.realtime:
            raise PastTimeError(f"cannot send in the past ({release} < {self.owner.now} ns)")
        self.in_flight += 1
        return release

    def set_filters(self, filters: list[dict[str, Any]] | None,
                    wake: list[dict[str, Any]] | None = None) -> None:
        """Which frames this port receives; ``wake``: which of them wake it (None: all,
        ``[]``: none)."""
        self.owner.link.set_filters(self.line.index, filters, wake)

    def _receive(self, record: p.Record) -> None:
        own = record[3] & p.FLAG_OWN
        if own and not record[3] & p.FLAG_ERROR:  # confirmed: the slot is free again
            self.in_flight -= 1
        if self.on_record is not None:
            self.on_record(record)
            return
        if own and not self.receive_own:
            return
        msg = record_message(record, self.line.name)
        if self.on_message is not None:
            self.on_message(msg)
        else:
            self.inbox.append(msg)


class SignalIn:
    """A subscribed I/O signal: the last value published for a bus time up to now (hold)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.value: float | None = None
        self.updated_ns = -1
        self.updates = 0

    def _update(self, time_ns: int, data: bytes) -> None:
        (self.value,) = p.SIGNAL_VALUE.unpack_from(data)
        self.updated_ns = time_ns
        self.updates += 1


class SignalOut:
    """A published I/O signal."""

    def __init__(self, owner: Participant, name: str, index: int) -> None:
        self.owner, self.name, self.index = owner, name, index

    def publish(self, value: float, at_ns: int | None = None) -> None:
        """``value`` holds from ``at_ns`` (default: now; later for values computed ahead)."""
        self.owner.publish_many(((self, value),), at_ns)


class SerialEndpoint:
    """A participant's end of a serial link: bytes out with their release time, bytes in with
    the bus time their stop bit ended (see bench.bus.server.serial_links)."""

    def __init__(self, owner: Participant, line: OpenedLine) -> None:
        self.owner, self.line = owner, line
        self.baud = line.bitrate
        self.in_flight = 0
        self.received: deque[tuple[int, int]] = deque()  # (bus time ns, byte)
        self.on_byte: Callable[[int, int], None] | None = None

    @property
    def free(self) -> int:
        """Bytes that may still be written before the link's transmit queue is full."""
        return self.line.tx_queue - self.in_flight

    def write(self, data: bytes, at_ns: int | None = None) -> None:
        """Queue ``data``; more than :attr:`free` raises here, before the kernel sees any."""
        if len(data) > self.free:
            raise TxQueueFullError(
                f"{self.owner.name}: {len(data)} bytes for serial link {self.line.name}, "
                f"{self.free} of its {self.line.tx_queue} transmit slots free")
        at = self.owner.now if at_ns is None else at_ns
        for start in range(0, len(data), 8):
            chunk = data[start : start + 8]
            self.owner.outbox.append(
                p.pack_record(self.line.index, at, 0, 0, len(chunk), chunk.ljust(8, b"\x00"))
            )
        self.in_flight += len(data)

    def _receive(self, record: p.Record) -> None:
        if record[3] & p.FLAG_OWN:
            self.in_flight -= 1
            return
        if self.on_byte is not None:
            self.on_byte(record[1], record[5][0])
        else:
            self.received.append((record[1], record[5][0]))


class Participant:
    """A timed process on the simulated network (see the module docstring)."""

    def __init__(self, name: str, socket_path: str | os.PathLike[str] | None = None,
                 link: Link | None = None) -> None:
        """Join the kernel at ``socket_path`` on a connection of its own, or on ``link`` (a
        channel of a process's shared connection: :mod:`bench.bus.client.shared_link`)."""
        self.link = Link(name, True, socket_path) if link is None else link
        self.name = name
        self.now = self.link.now_ns
        self.outbox: list[bytes] = []
        self.ports: dict[int, Port] = {}
        self._timers: list[tuple[int, int, Timer]] = []
        self._order = itertools.count()
        self.ended: str | None = None
        self.signals_in: dict[int, SignalIn] = {}
        self.serial_ports: dict[int, SerialEndpoint] = {}
        # real time: the lag of the frames it reads, and the timer periods it came too late for
        self.lag = ReceiverLag(self.link) if self.link.realtime else None
        self.skipped_periods = 0

    @property
    def realtime(self) -> bool:
        return self.link.realtime

    def port(self, line: str, *, receive_own: bool = False, wake_on_rx: bool = False,
             wake_on_tx: bool = False) -> Port:
        """Open ``line``; with ``wake_on_rx`` every accepted frame wakes this participant,
        with ``wake_on_tx`` the end of each frame it sent (a transmit interrupt)."""
        opened = self.link.open(line, wake_on_rx=wake_on_rx, wake_on_tx=wake_on_tx)
        port = Port(self, opened, receive_own)
        self.ports[opened.index] = port
        return port

    def serial(self, link: str) -> SerialEndpoint:
        """Attach to the kernel's serial link ``link``."""
        endpoint = SerialEndpoint(self, self.link.open(link))
        self.serial_ports[endpoint.line.index] = endpoint
        return endpoint

    def signal_in(self, name: str) -> SignalIn:
        """Subscribe to the I/O signal ``name`` (sample-and-hold; see bench.bus.server.signals)."""
        index = self.link.open_signal(name, subscribe=True, publish=False)
        signal = self.signals_in.setdefault(index, SignalIn(name))
        return signal

    def signal_out(self, name: str) -> SignalOut:
        return SignalOut(self, name, self.link.open_signal(name, subscribe=False, publish=True))

    def publish_ahead(self, lead_ns: int) -> None:
        """Promise, before the first yield, that from then on every value this participant
        publishes holds from at least ``lead_ns`` after the wake it is published in (a plant
        publishing what its sensors show after its next step): C boards sampling those
        signals may then run ahead of its wakes that far (virtual time; the kernel refuses a
        value that breaks the promise, bench/bus/server/lookahead.py)."""
        if lead_ns < 0:
            raise ConfigError(f"a lead of {lead_ns} ns: give 0 or more")
        self.link.send(bytes((p.AHEAD,)) + p.TIME_BODY.pack(lead_ns))

    def publish_many(self, values: Sequence[tuple[SignalOut, float]],
                     at_ns: int | None = None) -> None:
        """Each signal's value, holding from ``at_ns`` (default: now; later for values
        computed ahead): a plant's sensors after a step, in one call."""
        at = self.now if at_ns is None else at_ns
        if at < self.now and not self.realtime and values:  # (realtime: late, the kernel's)
            raise PastTimeError(f"cannot publish {values[0][0].name} in the past ({at} < "
                                f"{self.now})")
        pack, line = p.SIGNAL_RECORD.pack, p.SIGNAL_LINE
        self.outbox.extend([pack(line, at, signal.index, 0, 8, float(value))
                            for signal, value in values])

    def call_at(self, when_ns: int, callback: Callback) -> Timer:
        return self._add(Timer(max(when_ns, self.now), None, callback))

    def call_every(self, period_ns: int, callback: Callback, first_ns: int | None = None) -> Timer:
        if period_ns <= 0:
            raise ConfigError("a timer period must be positive")
        first = self.now + period_ns if first_ns is None else max(first_ns, self.now)
        return self._add(Timer(first, period_ns, callback))

    def _add(self, timer: Timer) -> Timer:
        heapq.heappush(self._timers, (timer.when, next(self._order), timer))
        return timer

    def _next_timer(self) -> int:
        timers = self._timers
        while timers and timers[0][2].cancelled:
            heapq.heappop(timers)
        return timers[0][0] if timers else p.NO_WAKE

    def step(self, wake_at: int | None = None) -> None:
        """Yield to the kernel, then handle one wake: frames first, then due timers."""
        self.yield_to_kernel(wake_at)
        while not self.take(self.link.recv(None)):
            pass
        self.fire_timers()

    def yield_to_kernel(self, wake_at: int | None = None) -> None:
        """The frames of this step, and when to be woken next (its timer or ``wake_at``)."""
        next_wake = self._next_timer()
        if wake_at is not None and (next_wake == p.NO_WAKE or wake_at < next_wake):
            next_wake = wake_at
        records, self.outbox = b"".join(self.outbox), []
        self.link.send(p.timed_packet(p.YIELD, next_wake, records))

    def take(self, packet: bytes | None) -> bool:
        """Handle one packet from the kernel while yielded; True once it is the wake
        (ADVANCE: bus time moved, its frames dispatched; the timers are the caller's to
        fire). A process that hosts several participants calls this as packets come."""
        assert packet is not None
        kind, body = packet[0], memoryview(packet)[1:]
        lag = self.lag
        if kind == p.DELIVER:
            if lag is not None:
                lag.add(body, time.monotonic())
            self._dispatch(body)
            return False
        if kind == p.ADVANCE:
            self.now, rest = p.split_timed(body)
            if lag is not None:
                read_at = time.monotonic()
                if lag.t0 is None:
                    lag.start()
                lag.add(rest, read_at, self.now)
            self._dispatch(rest)
            return True
        if kind == p.ENDED:
            self.now, reason = p.split_timed(body)
            self.ended = bytes(reason).decode(errors="replace")
            if lag is not None:
                lag.send_report(self.skipped_periods)
            raise KernelStopped(self.ended)
        raise ProtocolError(f"unexpected packet type 0x{kind:02X} while waiting")

    def _dispatch(self, body: memoryview) -> None:
        for record in p.iter_records(body):
            if record[0] == p.SIGNAL_LINE:
                self.signals_in[record[2]]._update(record[1], record[5])
            elif record[0] in self.serial_ports:
                self.serial_ports[record[0]]._receive(record)
            else:
                self.ports[record[0]]._receive(record)

    def fire_timers(self) -> None:
        """Run every timer due at the current bus time, in time then registration order.
        Woken late (real time: its last step overran), a periodic timer runs once for the
        latest period it missed, not once for each: a late interrupt on a real CPU is one
        pending flag (the periods it skipped are counted)."""
        timers, now = self._timers, self.now
        while timers and timers[0][0] <= now:
            _, _, timer = heapq.heappop(timers)
            if timer.cancelled:
                continue
            if timer.period is not None:
                behind = (now - timer.when) // timer.period
                if behind:
                    self.skipped_periods += behind
                    timer.when += behind * timer.period
                timer.when += timer.period
                self._add(timer)
            timer.callback()

    def sleep_until(self, when_ns: int) -> None:
        """Let bus time pass until ``when_ns``, handling frames and timers on the way."""
        while self.now < when_ns:
            self.step(wake_at=when_ns)

    def run(self) -> str:
        """Serve timers and frames until the kernel ends the run; return its reason."""
        try:
            while True:
                self.step()
        except KernelStopped as stop:
            return str(stop)

    def close(self) -> None:
        self.link.close()

    def __enter__(self) -> Participant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
