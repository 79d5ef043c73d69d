"""``hil-bench timing LOG --dbc [CHANNEL=]FILE``: the timing report of any bus log, as JSON.

The same report a scenario run writes (``bench.timing.report``), minus what a log cannot hold:
response times (a log has no queueing instants) and the boards' CPU load. Channels are the
log's: a BLF or ASC of a scenario run has channel 0 for ``palexo.left`` and 1 for
``palexo.right``; a DBC given without ``CHANNEL=`` applies to the frames of every other
channel, and a single DBC to every frame (formats without channels: csv).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from bench.errors import ConfigError


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("timing", help="timing report (JSON) of a bus log")
    parser.add_argument("log", type=Path, help="any log python-can reads")
    parser.add_argument("--dbc", action="append", required=True, metavar="[CHANNEL=]FILE")
    parser.add_argument("--chain", action="append", default=[], metavar="CAUSE->EFFECT",
                        help="a latency chain: from each CAUSE frame to the next EFFECT frame")
    parser.add_argument("--bitrate", type=int, default=1_000_000)
    parser.add_argument("--from", dest="start", type=float, default=0.0, metavar="SECONDS")
    parser.add_argument("-o", "--output", type=Path, help="write here instead of stdout")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import can

    from bench.host.dbc import load_dbc
    from bench.timing.report import SCHEMA, chain_report, line_report, message_stamps

    dbcs: dict[str, Any] = {}
    for item in args.dbc:
        channel, sep, path = item.rpartition("=")
        dbcs[channel if sep else "*"] = load_dbc(Path(path))
    if not args.log.is_file():
        raise ConfigError(f"no log file {args.log}")
    frames: dict[str, list[can.Message]] = {key: [] for key in dbcs}
    try:
        with can.LogReader(str(args.log)) as reader:
            for msg in reader:
                key = (next(iter(dbcs)) if len(dbcs) == 1  # one DBC: every frame is its line's
                       else str(msg.channel) if str(msg.channel) in dbcs else "*")
                if key in frames:
                    frames[key].append(msg)
    except (ValueError, OSError) as exc:
        raise ConfigError(f"cannot read {args.log}: {exc}") from None
    stamps = [m.timestamp for msgs in frames.values() for m in msgs]
    if not stamps:
        raise ConfigError(f"{args.log}: no frames on the channels given with --dbc")
    end = max(stamps)
    chains = []
    for text in args.chain:
        cause, sep, effect = text.partition("->")
        if not sep:
            raise ConfigError(f"--chain {text!r}: write CAUSE->EFFECT")
        where = {name: key for key, db in dbcs.items() for name in
                 (m.name for m in db.messages)}
        missing = [n for n in (cause, effect) if n not in where]
        if missing:
            raise ConfigError(f"--chain {text!r}: no message {', '.join(missing)} in the DBCs")
        chains.append((where[cause], cause, where[effect], effect))
    report = {
        "schema": SCHEMA, "window_s": [args.start, end],
        "lines": {key: line_report(frames[key], db, args.bitrate, args.start, end + 1e-9)
                  for key, db in dbcs.items()},
        "chains": chain_report(message_stamps(frames, dbcs), chains, args.start),
    }
    text = json.dumps(report, indent=1, sort_keys=True)
    if args.output:
        args.output.write_text(text + "\n")
    else:
        print(text)
    return 0
