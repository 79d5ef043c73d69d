"""``hil-bench decode``: print every frame decoded with a DBC, from a log file (in bulk) or live
from any python-can bus. Unknown IDs and frames that fail to decode are printed as such; each
channel of a log is decoded with its own DBC (``bench.cli.dbc_args``), in time linear in the
frames whatever the mix of known and unknown ones."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import can
import numpy as np
from cantools.database.errors import DecodeError

from bench.cli.dbc_args import HELP, DbcMap, channel_key, report_undescribed
from bench.decode.bulk import FrameArrays, decode_arrays
from bench.decode.logs import read_frames
from bench.decode.output import FORMATS, FrameWriter
from bench.errors import ConfigError
from bench.interrupts import stop_requests

LIVE_PREFIX = "hil-bench decode: live on "


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("decode", help="decode frames with a DBC, live or from a log")
    parser.add_argument("log", nargs="?", type=Path, help="a log file (any format python-can "
                        "reads); without it, decode live from --interface/--channel")
    parser.add_argument("--dbc", action="append", required=True,
                        metavar="[CHANNEL[:NAME]=]FILE", help=HELP)
    parser.add_argument("--interface", help="python-can interface for live decoding (simcan)")
    parser.add_argument("--channel", help="the line or channel to decode live")
    parser.add_argument("--socket", help="live on simcan: the kernel's socket (default: "
                        "$HIL_BENCH_SOCKET, else the per-user default)")
    parser.add_argument("--format", choices=FORMATS, default="text",
                        help="text (one line per frame), jsonl (one JSON object per frame) or "
                             "csv (one row per signal)")
    parser.add_argument("--filter", help="only these messages: MSG[,MSG...]")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="live: stop after this many seconds of wall time (not bus time)")
    parser.set_defaults(run=run)


def selected(dbc_map: DbcMap, text: str | None) -> set[str] | None:
    if not text:
        return None
    names = set(text.split(","))
    unknown = sorted(names - {m.name for item in dbc_map.items for m in item.db.messages})
    if unknown:
        raise ConfigError(f"--filter: no message {', '.join(unknown)} in the DBC")
    return names


def run(args: argparse.Namespace) -> int:
    dbc_map = DbcMap.parse(args.dbc)
    only = selected(dbc_map, args.filter)
    writer = FrameWriter(args.format)
    if args.log is not None:
        if args.interface or args.channel or args.socket:
            raise ConfigError("give either a log file or --interface/--channel, not both")
        if args.duration is not None:
            raise ConfigError("--duration is for live decoding; a file is decoded whole")
        return decode_file(dbc_map, args.log, only, writer)
    if not (args.interface and args.channel):
        raise ConfigError("decode live needs --interface and --channel (or give a log file)")
    if args.duration is not None and args.duration <= 0:
        raise ConfigError("--duration must be a positive number of seconds")
    item = dbc_map.require([args.channel])[args.channel]
    extra = {"socket": args.socket} if args.socket else {}
    if args.socket and args.interface != "simcan":
        raise ConfigError("--socket is the simcan kernel's; other interfaces take --channel")
    return decode_live(item.db, args.interface, args.channel, only, writer, args.duration,
                       item.label(args.channel), extra)


def decode_file(dbc_map: DbcMap, path: Path, only: set[str] | None,
                writer: FrameWriter) -> int:
    frames = read_frames(path)
    arrays = FrameArrays.of(frames)
    channels = np.array([channel_key(m.channel) for m in frames], dtype=object)
    # each row: which DBC decoded it (or None) and where its values are; one pass per channel
    decoded_by: list[tuple[Any, str, Any, int] | None] = [None] * len(frames)
    undescribed: dict[str, int] = {}
    for channel in sorted(set(channels.tolist())):
        rows = np.flatnonzero(channels == channel)
        item = dbc_map.lookup(channel)
        if item is None:
            undescribed[channel] = len(rows)
            continue
        label = item.label(channel)
        decoded, rejected = decode_arrays(item.db, arrays.take(rows))
        for name, block in decoded.items():
            if only is None or name in only:
                spec = item.db.get_message_by_name(name)
                assert block.index is not None
                for k, i in enumerate(rows[block.index].tolist()):
                    decoded_by[i] = (spec, label, block, k)
        if only is None:
            for i in rows[rejected].tolist():
                decoded_by[i] = (None, label, item.db, -1)
    for msg, row in zip(frames, decoded_by, strict=True):
        if row is None:
            continue
        spec, label, block, k = row
        if spec is None:
            writer.undecoded(msg.timestamp, label, msg.arbitration_id, bytes(msg.data),
                             _why(block, msg))
        else:
            writer.decoded(float(block.timestamps[k]), label, spec.frame_id, spec,
                           block.frame(k))
    report_undescribed(undescribed, "decode")
    return 0


def _why(db: Any, msg: can.Message) -> str:
    try:
        spec = db.get_message_by_frame_id(msg.arbitration_id)
    except KeyError:
        return "unknown ID"
    return f"undecodable {spec.name} (DLC {msg.dlc}, the DBC says {spec.length})" if (
        msg.dlc != spec.length) else f"undecodable {spec.name}"


def decode_live(db: Any, interface: str, channel: str, only: set[str] | None,
                writer: FrameWriter, duration: float | None, label: str,
                extra: dict[str, Any]) -> int:
    try:
        bus = can.Bus(interface=interface, channel=channel, **extra)
    except (can.CanError, ValueError, OSError) as exc:
        raise ConfigError(f"cannot open {interface}:{channel}: {exc}") from exc
    stopping = stop_requests()  # before saying it is live: a signal right after is caught
    print(f"{LIVE_PREFIX}{interface}:{channel}", file=sys.stderr, flush=True)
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
                    writer.undecoded(msg.timestamp, label, msg.arbitration_id,
                                     bytes(msg.data), "unknown ID")
                continue
            if only is not None and spec.name not in only:
                continue
            try:
                values = spec.decode(msg.data, allow_truncated=False, allow_excess=False)
            except (DecodeError, ValueError) as exc:
                writer.undecoded(msg.timestamp, label, msg.arbitration_id, bytes(msg.data),
                                 f"undecodable {spec.name}: {exc}")
                continue
            writer.decoded(msg.timestamp, label, spec.frame_id, spec, values)
            writer.out.flush()
    finally:
        bus.shutdown()
    return 0
