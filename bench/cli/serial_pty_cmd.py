"""``hil-bench serial-pty``: a pseudo-terminal bridged to one of the kernel's serial links,
so any terminal tool (``picocom``, ``screen``, a GUI) can talk to an emulated board's UART.

Bytes that arrive while nobody reads the pty fill its buffer (about 20 kB on Linux); beyond
that they are dropped and counted, as a UART's receive FIFO overruns, instead of blocking the
bridge (and with it the link) until a reader comes."""

from __future__ import annotations

import argparse
import fcntl
import os
import select
import sys
import tty
from typing import Any

import serial

from bench.interrupts import stop_requests

READY_PREFIX = "hil-bench serial-pty: "


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("serial-pty",
                                 help="bridge a pty (/dev/pts/N) to a serial link of the kernel")
    parser.add_argument("--link", required=True, help="the serial link, e.g. gui")
    parser.add_argument("--socket", help="kernel socket (default: $HIL_BENCH_SOCKET)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    url = f"simserial://{args.link}" + (f"?socket={args.socket}" if args.socket else "")
    try:
        port = serial.serial_for_url(url, timeout=0)
    except serial.SerialException as exc:
        print(f"hil-bench serial-pty: error: {exc}", file=sys.stderr)
        return 2
    master, slave = os.openpty()
    tty.setraw(slave)
    fcntl.fcntl(master, fcntl.F_SETFL, fcntl.fcntl(master, fcntl.F_GETFL) | os.O_NONBLOCK)
    dropped = 0
    stopping = stop_requests()
    told: list[bool] = []
    print(f"{READY_PREFIX}{os.ttyname(slave)} <-> serial link {args.link}", flush=True)
    try:
        while not stopping:  # the pty stays open after the run ends, until SIGINT/SIGTERM
            watched = [master] if port.ended else [port.fileno(), master]
            try:
                ready, _, _ = select.select(watched, [], [], 0.5)
            except InterruptedError:
                continue
            if not port.ended and port.fileno() in ready:
                data = port.read(port.in_waiting)
                if data:
                    dropped += len(data) - write_some(master, data)
            if master in ready:
                data = read_some(master)
                if data and not port.ended:
                    port.write(data)
            if port.ended and not told:
                told.append(True)
                print(f"serial link {args.link}: {port.ended}; the pty stays open, bytes written "
                      "to it now go nowhere", file=sys.stderr, flush=True)
    finally:
        port.close()
        os.close(master)
        os.close(slave)
    if dropped:
        print(f"serial link {args.link}: {dropped} bytes dropped while nobody read the pty",
              file=sys.stderr)
    return 0


def read_some(fd: int) -> bytes:
    try:
        return os.read(fd, 4096)
    except BlockingIOError:
        return b""


def write_some(fd: int, data: bytes) -> int:
    """Write what fits (the fd is non-blocking); return how many bytes were written."""
    try:
        return os.write(fd, data)
    except BlockingIOError:
        return 0
