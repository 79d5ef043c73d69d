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
from cantools.database.errors import DecodeError

from bench.cli.dbc_args import HELP, DbcMap, report_undescribed
from bench.decode.output import FORMATS, FrameWriter
from bench.errors import ConfigError
from bench.interrupts import stop_requests
from bench.user_files import seconds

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
    parser.add_argument("--format", choices=(*FORMATS, "parquet"), default="text",
                        help="text (one line per frame), jsonl (one JSON object per frame), "
                             "csv (one row per signal), or parquet (a file: one table per "
                             "message under --output DIR)")
    parser.add_argument("--output", type=Path, metavar="DIR",
                        help="--format parquet: the directory of the tables "
                             "(DIR/LINE/MESSAGE.parquet)")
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
    if args.format == "parquet" and args.output is None:
        raise ConfigError("--format parquet writes one table per message: give --output DIR")
    if args.output is not None and args.format != "parquet":
        raise ConfigError("--output is for --format parquet; the other formats go to stdout")
    if args.log is not None:
        if args.interface or args.channel or args.socket:
            raise ConfigError("give either a log file or --interface/--channel, not both")
        if args.duration is not None:
            raise ConfigError("--duration is for live decoding; a file is decoded whole")
        from bench.decode.file_decode import decode_file

        report_undescribed(decode_file(dbc_map, args.log, only, args.format, sys.stdout,
                                       args.output), "decode")
        return 0
    if args.format == "parquet":
        raise ConfigError("--format parquet decodes a log file; live decoding prints text, "
                          "jsonl or csv")
    writer = FrameWriter(args.format)
    if not (args.interface and args.channel):
        raise ConfigError("decode live needs --interface and --channel (or give a log file)")
    if args.duration is not None:
        seconds(args.duration, "--duration")
    item = dbc_map.require([args.channel])[args.channel]
    extra = {"socket": args.socket} if args.socket else {}
    if args.socket and args.interface != "simcan":
        raise ConfigError("--socket is the simcan kernel's; other interfaces take --channel")
    return decode_live(item.db, args.interface, args.channel, only, writer, args.duration,
                       item.label(args.channel), extra)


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
