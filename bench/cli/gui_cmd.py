"""``hil-bench gui PORT_URL``: the KNEE GUI link's telemetry, live: the latest values and the
link's counters (frames, CRC errors, resyncs, gaps), written to CSV and to a Rerun recording
when asked. ``PORT_URL`` is anything pyserial opens: ``simserial://gui`` on a running bench,
the ``/dev/pts/N`` of ``hil-bench serial-pty``, or a real port such as ``/dev/ttyUSB0``."""

from __future__ import annotations

import argparse
import sys
import time
from contextlib import ExitStack
from dataclasses import astuple
from pathlib import Path
from typing import Any

from bench.interrupts import stop_requests
from bench.user_files import output_file, seconds

READY_PREFIX = "hil-bench gui: reading "


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("gui", help="read the KNEE telemetry from a serial port, live")
    parser.add_argument("port", metavar="PORT_URL",
                        help="simserial://LINK, a pty such as /dev/pts/3, or /dev/ttyUSB0")
    parser.add_argument("--duration", type=float, metavar="SECONDS",
                        help="stop after this much wall time (default: until Ctrl-C or the "
                             "run ends)")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE.csv",
                        help="write every frame here (CSV)")
    parser.add_argument("--record", type=Path, metavar="FILE.rrd",
                        help="record every field for Rerun")
    parser.add_argument("--baud", type=int, default=None,
                        help="the port's baud rate (default: the link's 115200)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.systems.knee.gui_reader import TelemetryReader
    from firmware_emulators.firmware.knee.telemetry import BAUD

    if args.duration is not None:
        seconds(args.duration, "--duration")
    for path, option in ((args.output, "--output"), (args.record, "--record")):
        if path is not None:
            output_file(path, option)
    stopping = stop_requests()
    reader = TelemetryReader(args.port, args.baud or BAUD)
    with ExitStack() as stack:
        stack.callback(reader.close)
        sinks = _sinks(stack, args)
        print(f"{READY_PREFIX}{args.port}", file=sys.stderr, flush=True)
        started = time.monotonic()
        live = _live(stack, reader)
        while not stopping and not reader.ended:
            if args.duration is not None and time.monotonic() - started >= args.duration:
                break
            for received, sample in reader.poll():
                for sink in sinks:
                    sink(received, sample)
            if live is not None:
                live.update(_table(reader))
    counters = reader.decoder.counters()
    print(f"gui {args.port}: {counters['frames']} frames, {counters['crc_errors']} CRC errors, "
          f"{counters['resyncs']} resyncs, {counters['gaps']} missing by sequence number"
          + (f"; {reader.ended}" if reader.ended else ""), file=sys.stderr)
    return 0


def _sinks(stack: ExitStack, args: argparse.Namespace) -> list[Any]:
    sinks: list[Any] = []
    if args.output is not None:
        from bench.systems.knee.gui_csv import TelemetryCsv

        # line-buffered: each frame's row is in the file as it arrives (tail -f, a test)
        csv_out = TelemetryCsv(stack.enter_context(args.output.open("w", newline="",
                                                                    buffering=1)))
        sinks.append(csv_out.write)
    if args.record is not None:
        import rerun as rr

        from bench.record.layout import serial_path
        from firmware_emulators.firmware.knee.telemetry import FIELDS

        rec = rr.RecordingStream("hil-bench gui")
        rec.set_sinks(rr.FileSink(str(args.record)))
        stack.callback(rec.flush)

        def record(_received: float, sample: Any) -> None:
            rec.set_time("device_time", duration=sample.time_ms / 1000)
            for field, value in zip(FIELDS, astuple(sample), strict=True):
                where = f"fuzzy/{field}" if field.startswith("firing") else field
                rec.log(serial_path("gui", where), rr.Scalars(float(value)))

        sinks.append(record)
    return sinks


def _live(stack: ExitStack, reader: Any) -> Any:
    if not sys.stdout.isatty():
        return None
    from rich.live import Live

    return stack.enter_context(Live(_table(reader), refresh_per_second=10))


def _table(reader: Any) -> Any:
    from rich.table import Table

    table = Table(title=f"KNEE telemetry on {reader.url}")
    table.add_column("field")
    table.add_column("value", justify="right")
    if reader.latest is not None:
        from firmware_emulators.firmware.knee.telemetry import FIELDS

        for field, value in zip(FIELDS, astuple(reader.latest), strict=True):
            table.add_row(field, f"{value:.4g}" if isinstance(value, float) else str(value))
    for key, value in reader.decoder.counters().items():
        table.add_row(f"[dim]{key}[/]", str(value))
    return table
