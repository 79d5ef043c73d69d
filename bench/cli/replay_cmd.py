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
from pathlib import Path
from typing import Any

from bench.bus.client.participant import Participant
from bench.bus.client.replay import Replayer
from bench.cli.exit_codes import INTERRUPTED
from bench.decode.logs import channel_key, read_frames
from bench.errors import ConfigError, KernelStopped
from bench.interrupts import interrupting_signal, raise_on_termination

READY_PREFIX = "hil-bench replay: replaying "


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
