"""``hil-bench replay``: play a log back onto a kernel line with its original timing.

The replayer is a timed participant: each frame is released at the bus time its SOF had in the
log (its timestamp, the end of its EOF, less its duration at the line's bitrate), shifted so the
first frame starts now. Replayed alone onto an idle line of the same bitrate, every frame ends
at exactly its logged time (plus the shift); other traffic arbitrates with it as it would have.
"""

from __future__ import annotations

import argparse
from collections import deque
from pathlib import Path
from typing import Any

import can

from bench.bus.participant import Participant
from bench.bus.wire import frame_bits
from bench.errors import ConfigError, FrameFormatError

NS = 1_000_000_000


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("replay", help="play a log back onto a line, original timing")
    parser.add_argument("log", type=Path)
    parser.add_argument("--line", required=True)
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET)")
    parser.add_argument("--name", default="replay")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if not args.log.exists():
        raise ConfigError(f"no log file at {args.log}")
    try:
        frames = [m for m in can.LogReader(str(args.log)) if not m.is_error_frame]
    except (ValueError, OSError) as exc:
        raise ConfigError(f"cannot read {args.log}: {exc}") from exc
    with Participant(args.name, args.socket) as node:
        port = node.port(args.line)
        port.set_filters([])
        bit_ns = NS / port.line.bitrate
        try:
            starts = [round(m.timestamp * NS - frame_bits(m) * bit_ns) for m in frames]
        except FrameFormatError as exc:
            raise ConfigError(f"{args.log}: {exc}") from exc
        shift = max(0, node.now - min(starts, default=0))
        pending = deque(sorted(zip(starts, range(len(frames)), strict=True)))

        def release_due() -> None:
            while pending and pending[0][0] + shift <= node.now and port.tx_free:
                start, index = pending.popleft()
                port.send(frames[index], at_ns=max(node.now, start + shift))
            if pending:
                node.call_at(max(node.now + 1, pending[0][0] + shift), release_due)

        node.call_at(pending[0][0] + shift if pending else node.now, release_due)
        node.run()
    print(f"replayed {len(frames) - len(pending)} of {len(frames)} frames onto {args.line}")
    return 0
