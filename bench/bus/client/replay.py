"""A log played back onto the kernel's lines as a timed participant: each frame released at
its logged start of frame (its EOF timestamp less its wire time at the line's bit rate),
shifted to start now if the log began earlier, through the port's transmit queue, and the run
waits for the last confirmation. A line where no node acknowledges (every confirmation an ACK
error, ``ACK_ERRORS_TO_GIVE_UP`` in a row) is one clear error instead of a replay that never
ends (``hil-bench replay``)."""

from __future__ import annotations

from collections import deque

import can

from bench.bus import protocol as p
from bench.bus.client.participant import Participant, Port
from bench.bus.wire import frame_bits
from bench.decode.logs import channel_key
from bench.errors import ConfigError, FrameFormatError
from bench.units import NS_PER_S as NS

ACK_ERRORS_TO_GIVE_UP = 32  # consecutive: a transmitter with TEC 256 would be bus-off by now
MIN_FRAME_BITS = 47  # a data frame with no data bytes, no stuff bits, plus intermission


class Replayer:
    """Releases each frame at its logged SOF time and waits for the last confirmation."""

    def __init__(self, node: Participant, ports: dict[str, Port], frames: list[can.Message],
                 port_of: dict[str, Port]) -> None:
        self.node, self.ports = node, ports
        self.ack_errors = 0
        self.sent = 0
        starts = []
        for msg in frames:
            port = port_of[channel_key(msg.channel)]
            try:
                bits = frame_bits(msg)
            except FrameFormatError as exc:
                raise ConfigError(f"{exc}") from None
            starts.append(round(msg.timestamp * NS - bits * NS / port.line.bitrate))
        shift = max(0, node.now - min(starts, default=0))
        order = sorted(range(len(frames)), key=lambda i: (starts[i], i))
        self.pending = deque((starts[i] + shift, frames[i], port_of[channel_key(
            frames[i].channel)]) for i in order)
        self.poll_ns = max(1, round(MIN_FRAME_BITS * NS / max(p.line.bitrate
                                                               for p in ports.values())))
        for port in ports.values():
            port.set_filters([])
            port.on_record = self.count_ack_errors

    def count_ack_errors(self, record: p.Record) -> None:
        if not record[3] & p.FLAG_OWN:
            return
        if not record[3] & p.FLAG_ERROR:
            self.ack_errors = 0
        elif p.ERROR_INFO.unpack(bytes(record[5])[:p.ERROR_INFO.size])[3] == p.ERROR_ACK:
            self.ack_errors += 1

    def release_due(self) -> None:
        node, pending = self.node, self.pending
        while pending and pending[0][0] <= node.now and pending[0][2].tx_free:
            _, msg, port = pending.popleft()
            port.send(msg)
            self.sent += 1

    def run(self) -> int:
        node = self.node
        while self.pending or any(port.in_flight for port in self.ports.values()):
            self.release_due()
            if self.ack_errors >= ACK_ERRORS_TO_GIVE_UP:
                lines = ", ".join(self.ports)
                raise ConfigError(f"no node acknowledges the replayed frames on {lines} "
                                  f"({self.ack_errors} ACK errors in a row): nothing listens "
                                  "there; start the receiving nodes (or a logger) first")
            blocked = bool(self.pending) and self.pending[0][0] <= node.now
            wake = node.now + self.poll_ns if blocked or not self.pending else self.pending[0][0]
            node.step(wake_at=wake)  # a confirmation frees a slot at a frame's end at the soonest
        return self.sent
