"""``hil-bench replay LOG --line [CHANNEL=]LINE ...``: play a log back onto kernel lines with
its original timing, and leave once every frame is on the wire.

The replayer is a timed participant: each frame is released at the bus time its SOF had in the
log (its timestamp, the end of its EOF, less its duration at the line's bitrate), shifted so the
first frame starts now. Replayed alone onto idle lines of the same bitrate, every frame ends
at exactly its logged time (plus the shift); other traffic arbitrates with it as it would have.

Channels map to lines: ``--line 0=palexo.left --line 1=palexo.right``; a bare ``--line LINE``
takes the log's channel of that name, or the log's only channel. Frames of a channel no
``--line`` names are not replayed (and said so). A line where nothing acknowledges (no other
node listens) ends the replay with one error after a run of ACK errors, as a real controller's
counters would show it, instead of retrying forever.
"""

from __future__ import annotations

import argparse
import sys
from collections import deque
from pathlib import Path
from typing import Any

import can

from bench.bus import protocol as p
from bench.bus.client.participant import Participant, Port
from bench.bus.wire import frame_bits
from bench.cli.dbc_args import channel_key
from bench.cli.exit_codes import INTERRUPTED
from bench.decode.logs import read_frames
from bench.errors import ConfigError, FrameFormatError, KernelStopped
from bench.interrupts import interrupting_signal, raise_on_termination
from bench.units import NS_PER_S as NS

READY_PREFIX = "hil-bench replay: replaying "
ACK_ERRORS_TO_GIVE_UP = 32  # consecutive: a transmitter with TEC 256 would be bus-off by now
MIN_FRAME_BITS = 47  # a data frame with no data bytes, no stuff bits, plus intermission


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("replay", help="play a log back onto a line, original timing")
    parser.add_argument("log", type=Path, help="any log python-can reads")
    parser.add_argument("--line", action="append", required=True, metavar="[CHANNEL=]LINE",
                        help="the line a channel of the log goes to (repeat for more): "
                             "0=palexo.left; a bare LINE takes the channel of that name or "
                             "the log's only channel")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET, else the "
                        "per-user default)")
    parser.add_argument("--name", default="replay", help="the participant's name on the bus")
    parser.set_defaults(run=run)


def line_of_channel(specs: list[str], channels: list[str]) -> dict[str, str]:
    """Which line each channel of the log goes to (see the module docstring)."""
    mapping: dict[str, str] = {}
    for spec in specs:
        channel, sep, line = spec.rpartition("=")
        if sep and not (channel and line):
            raise ConfigError(f"--line {spec!r}: write [CHANNEL=]LINE")
        if not sep:
            line = spec
            if spec in channels:
                channel = spec
            elif len(channels) == 1:
                channel = channels[0]
            else:
                raise ConfigError(
                    f"--line {spec}: the log has channels {', '.join(channels)}; say which "
                    f"goes where (--line {channels[0]}={spec})")
        if channel in mapping:
            raise ConfigError(f"--line: channel {channel} is given twice")
        if channel not in channels:
            raise ConfigError(f"--line {spec}: the log has no channel {channel} "
                              f"(it has {', '.join(channels) or 'no frames'})")
        mapping[channel] = line
    return mapping


def run(args: argparse.Namespace) -> int:
    frames = [m for m in read_frames(args.log) if not m.is_error_frame]
    channels = sorted({channel_key(m.channel) for m in frames})
    mapping = line_of_channel(args.line, channels)
    left_out = [m for m in frames if channel_key(m.channel) not in mapping]
    if left_out:
        print(f"hil-bench replay: {len(left_out)} frame(s) on channels no --line names are not "
              "replayed", file=sys.stderr)
    frames = [m for m in frames if channel_key(m.channel) in mapping]
    with Participant(args.name, args.socket) as node:
        ports = {line: node.port(line) for line in sorted(set(mapping.values()))}
        for port in ports.values():
            port.set_filters([])  # it only sends: an unread inbox would keep every frame
        replayer = Replayer(node, ports, frames, {c: ports[line] for c, line in mapping.items()})
        raise_on_termination()
        print(f"{READY_PREFIX}{len(frames)} frames onto {', '.join(ports)}", file=sys.stderr,
              flush=True)
        try:
            sent = replayer.run()
        except KernelStopped as stop:
            raise KernelStopped(f"the kernel ended the run ({stop}) after {replayer.sent} of "
                                f"{len(frames)} frames were replayed") from None
        except KeyboardInterrupt:
            print(f"hil-bench replay: interrupted by {interrupting_signal()} after "
                  f"{replayer.sent} of {len(frames)} frames", file=sys.stderr)
            return INTERRUPTED
    lines = ", ".join(f"{channel or '(none)'} -> {line}" for channel, line in mapping.items())
    print(f"replayed {sent} of {len(frames)} frames ({lines})")
    return 0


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
