"""The KNEE host as a participant: ``KneeHostCommand`` every 10 ms (mode, the moving
average's k), and the GUI link's bytes logged with the bus time each one's stop bit ended
(``--serial-log``): what a PC on the COM port would receive, deterministic in virtual time.

    python -m bench.systems.knee.host --mode walk --k 20 --serial-log gui.bin

The serial log is a flat binary file of (bus time ns: u64 little-endian, byte: u8) records
(:func:`read_serial_log`).
"""

from __future__ import annotations

import argparse
import struct
from collections.abc import Sequence
from contextlib import ExitStack
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.bus.client.serve import serve
from bench.host.controller import command_every
from firmware_emulators.firmware.knee.network import GUI_LINK, HOST, LINE, database

PERIOD_NS = 10_000_000
RECORD = struct.Struct("<QB")


def read_serial_log(path: Path) -> tuple[list[int], bytes]:
    """The bus times (ns) and the bytes of a serial log."""
    data = path.read_bytes()
    records = list(RECORD.iter_unpack(data[: len(data) - len(data) % RECORD.size]))
    return [t for t, _ in records], bytes(b for _, b in records)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", required=True, choices=("idle", "walk", "sit_to_stand"))
    parser.add_argument("--k", type=int, default=20, help="moving-average samples")
    parser.add_argument("--serial-log", type=Path, help="log the GUI link's bytes here")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    command = {"Mode": args.mode, "FilterLength": args.k}

    def set_up(node: Participant, opened: ExitStack) -> None:
        command_every(node, database(), HOST, LINE, "KneeHostCommand", command, PERIOD_NS)
        if args.serial_log is not None:
            log = opened.enter_context(args.serial_log.open("wb"))
            node.serial(GUI_LINK).on_byte = lambda t, byte: log.write(RECORD.pack(t, byte))

    return serve(HOST, args.socket, set_up, "host")


if __name__ == "__main__":
    raise SystemExit(main())
