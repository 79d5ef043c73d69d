"""The ``simcan`` python-can interface: any python-can tool attaches to a kernel's CAN line.

``can.Bus(interface="simcan", channel="palexo.left")`` connects to the running kernel (found as
:mod:`bench.bus.paths` says; ``socket=`` overrides) as an *observer*: it receives the line's
frames stamped at the end of their EOF (below: in which clock), and what it sends enters
arbitration at the current bus time. Filters are applied in the kernel, so unwanted frames are
never shipped. ``send(timeout=...)`` blocks while the port's transmit queue is full and then
raises :class:`~bench.errors.TxQueueFullError` (a ``can.CanOperationError``): back-pressure,
never loss.

Timestamps follow the kernel's clock unless ``timestamps=`` says otherwise. On a realtime
kernel they are python-can's convention, Unix time, as every other interface gives and as
``can.logger`` and the ASC/BLF writers expect: bus time plus :attr:`SimcanBus.epoch`, the
wall-clock time of bus time 0 (the wall clock the kernel paces to). Subtract ``epoch`` to get
bus time back, to about 0.2 us (a float's resolution at today's Unix time), or ask for
``timestamps="bus"``. On a virtual-time kernel they are bus time (seconds from the run's start:
exact, and the same in every run), since Unix time there would be the run's start plus a bus
time that runs ahead of it; ``timestamps="absolute"`` asks for that sum all the same.

``fileno()`` is not offered: frames arrive in batches, one socket read may carry many, so the
socket's readiness does not mean "one more message"; python-can's Notifier then reads in a
thread, as it does for other interfaces without a file descriptor.
"""

from __future__ import annotations

import itertools
import logging
import os
import threading
import time
from collections import deque
from collections.abc import Sequence
from typing import Any

import can
from can.typechecking import AutoDetectedConfig, CanFilters

from bench.bus import protocol as p
from bench.bus.client.link import Link, expect_records, message_record, record_message
from bench.bus.client.simcan_state import ActiveOnly
from bench.errors import BenchError, ConfigError, KernelStopped, TxQueueFullError

_names = itertools.count(1)
TIMESTAMPS = ("bus", "absolute")
log = logging.getLogger("bench.simcan")


class SimcanBus(ActiveOnly):
    """A python-can bus on one line of a hil-bench kernel, as an observer (``can.Bus(
    interface="simcan", timed=True)`` is a timed participant instead:
    :mod:`bench.bus.client.interface`)."""

    def __init__(
        self,
        channel: str,
        can_filters: CanFilters | None = None,
        receive_own_messages: bool = False,
        socket: str | None = None,
        name: str | None = None,
        quiet_end: bool = False,
        timestamps: str | None = None,
        **kwargs: Any,
    ) -> None:
        """``quiet_end``: the run's end is expected (a recorder, a logger): say it at debug
        level instead of as a warning. ``timestamps``: ``"bus"``, ``"absolute"``, or None for
        the kernel's clock's (above)."""
        if not isinstance(channel, str) or not channel:
            raise ConfigError("simcan: the channel is a line name, for example 'palexo.left'")
        if timestamps is not None and timestamps not in TIMESTAMPS:
            raise ConfigError(f"simcan: timestamps={timestamps!r}; give one of "
                              f"{', '.join(TIMESTAMPS)}")
        self._link = Link(name or f"simcan-{os.getpid()}-{next(_names)}", False, socket)
        try:
            self._line = self._link.open(channel)
        except BaseException:
            self._link.close()
            raise
        if timestamps is None:
            timestamps = "absolute" if self._link.realtime else "bus"
        self._epoch: float | None = 0.0 if timestamps == "bus" else None  # None: not yet known
        self.channel = channel
        self.channel_info = (
            f"simcan line {channel} ({self._line.bitrate} bit/s) at {self._link.path}"
        )
        self._receive_own = receive_own_messages
        self._end_level = logging.DEBUG if quiet_end else logging.WARNING
        self._queue: deque[can.Message] = deque()
        self._in_flight = 0
        self._ended: str | None = None  # the run is over: reception is quiet, sending fails
        self._end_seen: str | None = None  # a query met the end: read what came before it
        self._reader = threading.Lock()
        self._changed = threading.Condition()
        super().__init__(channel, can_filters=can_filters, **kwargs)

    def _apply_filters(self, filters: CanFilters | None) -> None:
        """In effect when this returns, as SocketCAN's are: the kernel answers the query
        after it has applied the filter (it reads one client's packets in order). While
        another thread is receiving, this waits for its current read (at most its timeout):
        one reader of the socket at a time."""
        entries = None if filters is None else [dict(f) for f in filters]
        if self._ended:
            return
        with self._reader:  # the answer is read here, not by a thread that is receiving
            try:
                self._link.set_filters(self._line.index, entries)
                self._link.query("clock")
            except KernelStopped as exc:
                self._end_seen = self._end_seen or str(exc)

    def _pump(self, timeout: float) -> None:
        """Read and sort one packet, or wait for the thread that is reading to do so."""
        if not self._reader.acquire(blocking=False):
            with self._changed:
                self._changed.wait(timeout)
            return
        try:
            if self._ended:
                time.sleep(timeout)  # a bus whose run is over is a quiet bus
                return
            packet = self._link.recv(timeout)
            if packet is None:
                return
            if packet[0] == p.ENDED:
                self._ended = p.ended_reason(packet)
                raise KernelStopped(self._ended)
            records = expect_records(packet)
            epoch = self._epoch if self._epoch is not None else self._absolute_epoch()
            with self._changed:
                for record in records:
                    own = record[3] & p.FLAG_OWN
                    if own and not record[3] & p.FLAG_ERROR:
                        self._in_flight -= 1
                    if not own or self._receive_own:
                        self._queue.append(record_message(record, self.channel, epoch))
                self._changed.notify_all()
        except KernelStopped as exc:
            self._ended = self._ended or self._end_seen or str(exc)
            log.log(self._end_level, "simcan line %s: %s; no more frames will arrive",
                    self.channel, exc)
        except BenchError as exc:
            raise can.CanOperationError(f"simcan line {self.channel}: {exc}") from exc
        finally:
            self._reader.release()

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            with self._changed:
                if self._queue:
                    return self._queue.popleft(), True
            remaining = 1.0 if deadline is None else deadline - time.monotonic()
            if remaining <= 0:
                return None, True
            self._pump(remaining)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self._ended:
            raise can.CanOperationError(f"simcan line {self.channel}: {self._ended}")
        record = message_record(self._line.index, p.NOW, msg)
        deadline = None if timeout is None else time.monotonic() + timeout
        while self._in_flight >= self._line.tx_queue and not self._ended:
            remaining = 1.0 if deadline is None else deadline - time.monotonic()
            if remaining <= 0:
                raise TxQueueFullError(
                    f"simcan line {self.channel}: all {self._line.tx_queue} transmit slots "
                    f"stayed busy for {timeout} s (the line is saturated)"
                )
            self._pump(remaining)
        with self._changed:
            self._in_flight += 1
        try:
            self._link.send(bytes((p.SEND,)) + record)
        except KernelStopped as exc:
            raise can.CanOperationError(f"simcan line {self.channel}: {exc}") from exc

    def _absolute_epoch(self) -> float:
        """Asked of the kernel when the first frame arrives: by then bus time has started,
        so the origin no longer moves."""
        try:
            origin = self._link.query("clock")
        except KernelStopped as exc:  # the run ended meanwhile: its frames are still read
            self._end_seen = self._end_seen or str(exc)
            self._epoch = time.time() - time.monotonic() + float(self._link.t0)
            return self._epoch
        epoch = float(origin["t0_unix"])
        if origin["started"]:
            self._epoch = epoch
        return epoch

    @property
    def epoch(self) -> float | None:
        """What is added to bus time to stamp messages: 0.0 with bus timestamps; with
        absolute ones the Unix time of bus time 0 (None until the first frame has come)."""
        return self._epoch

    @property
    def bus_time_origin(self) -> float:
        """``time.monotonic()`` at bus time 0 (meaningful in realtime mode)."""
        return float(self._link.t0)

    @property
    def realtime(self) -> bool:
        """The kernel paces bus time to the wall clock (``--clock realtime``)."""
        return bool(self._link.realtime)

    @property
    def ended(self) -> str | None:
        """Why the run ended (``"end time reached"``, ...), None while it runs; frames
        already received can still be read."""
        return self._ended

    def shutdown(self) -> None:
        super().shutdown()
        self._link.close()

    @staticmethod
    def _detect_available_configs() -> Sequence[AutoDetectedConfig]:
        try:
            link = Link(f"simcan-detect-{os.getpid()}", False)
        except BenchError:
            return []
        try:
            lines = link.query("lines")["lines"]
        except BenchError:
            return []
        finally:
            link.close()
        return [{"interface": "simcan", "channel": line["name"]} for line in lines]
