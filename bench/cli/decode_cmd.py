"""``hil-bench decode``: print every frame decoded with a DBC, from a log file (in bulk) or live
from any python-can bus. Unknown IDs and frames that fail to decode are printed as such."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType
from typing import Any

import can
from cantools.database.errors import DecodeError

from bench.decode.bulk import decode_log
from bench.decode.output import FORMATS, FrameWriter
from bench.errors import ConfigError
from bench.host.dbc import load_dbc

LIVE_PREFIX = "hil-bench decode: live on "


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("decode", help="decode frames with a DBC, live or from a log")
    parser.add_argument("log", nargs="?", type=Path, help="a log file (any format python-can "
                        "reads); without it, decode live from --interface/--channel")
    parser.add_argument("--dbc", required=True, type=Path)
    parser.add_argument("--interface", help="python-can interface for live decoding (simcan)")
    parser.add_argument("--channel", help="the line or channel to decode live")
    parser.add_argument("--format", choices=FORMATS, default="text")
    parser.add_argument("--filter", help="only these messages: MSG[,MSG...]")
    parser.add_argument("--duration", type=float, help="live: stop after this many seconds")
    parser.set_defaults(run=run)


def selected(db: Any, text: str | None) -> set[str] | None:
    if not text:
        return None
    names = set(text.split(","))
    unknown = sorted(names - {m.name for m in db.messages})
    if unknown:
        raise ConfigError(f"--filter: no message {', '.join(unknown)} in the DBC")
    return names


def run(args: argparse.Namespace) -> int:
    db = load_dbc(args.dbc)
    only = selected(db, args.filter)
    writer = FrameWriter(args.format)
    if args.log is not None:
        if args.interface or args.channel:
            raise ConfigError("give either a log file or --interface/--channel, not both")
        return decode_file(db, args.log, only, writer)
    if not (args.interface and args.channel):
        raise ConfigError("decode live needs --interface and --channel (or give a log file)")
    return decode_live(db, args.interface, args.channel, only, writer, args.duration)


def decode_file(db: Any, path: Path, only: set[str] | None, writer: FrameWriter) -> int:
    if not path.exists():
        raise ConfigError(f"no log file at {path}")
    try:
        frames = list(can.LogReader(str(path)))
    except (ValueError, OSError) as exc:
        raise ConfigError(f"cannot read {path}: {exc}") from exc
    decoded, rejected = decode_log(db, frames)
    rows: list[tuple[int, Any, Any, int]] = []
    for name, block in decoded.items():
        if only is None or name in only:
            assert block.index is not None
            rows += [(int(i), db.get_message_by_name(name), block, k)
                     for k, i in enumerate(block.index)]
    if only is None:
        rows += [(frames.index(msg), None, msg, -1) for msg in rejected]
    for index, spec, block, k in sorted(rows, key=lambda row: row[0]):
        msg = frames[index]
        if spec is None:
            writer.undecoded(msg.timestamp, str(msg.channel or ""), msg.arbitration_id,
                             bytes(msg.data), _why(db, msg))
        else:
            writer.decoded(float(block.timestamps[k]), str(msg.channel or ""), spec.frame_id,
                           spec, block.frame(k))
    return 0


def _why(db: Any, msg: can.Message) -> str:
    try:
        spec = db.get_message_by_frame_id(msg.arbitration_id)
    except KeyError:
        return "unknown ID"
    return f"undecodable {spec.name} (DLC {msg.dlc}, the DBC says {spec.length})" if (
        msg.dlc != spec.length) else f"undecodable {spec.name}"


def decode_live(db: Any, interface: str, channel: str, only: set[str] | None,
                writer: FrameWriter, duration: float | None) -> int:
    try:
        bus = can.Bus(interface=interface, channel=channel)
    except (can.CanError, ValueError, OSError) as exc:
        raise ConfigError(f"cannot open {interface}:{channel}: {exc}") from exc
    print(f"{LIVE_PREFIX}{interface}:{channel}", file=sys.stderr, flush=True)
    stopping: list[int] = []

    def stop(signum: int, _frame: FrameType | None) -> None:
        stopping.append(signum)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    end = None if duration is None else time.monotonic() + duration
    specs = {(m.frame_id, m.is_extended_frame): m for m in db.messages}
    try:
        while not stopping and (end is None or time.monotonic() < end):
            msg = bus.recv(0.2)
            if msg is None and getattr(bus, "ended", None):
                break  # a simcan run is over and every frame it carried was read
            if msg is None or msg.is_error_frame:
                continue
            spec = specs.get((msg.arbitration_id, msg.is_extended_id))
            if spec is None:
                if only is None:
                    writer.undecoded(msg.timestamp, channel, msg.arbitration_id,
                                     bytes(msg.data), "unknown ID")
                continue
            if only is not None and spec.name not in only:
                continue
            try:
                values = spec.decode(msg.data, allow_truncated=False, allow_excess=False)
            except (DecodeError, ValueError) as exc:
                writer.undecoded(msg.timestamp, channel, msg.arbitration_id, bytes(msg.data),
                                 f"undecodable {spec.name}: {exc}")
                continue
            writer.decoded(msg.timestamp, channel, spec.frame_id, spec, values)
            writer.out.flush()
    finally:
        bus.shutdown()
    return 0
