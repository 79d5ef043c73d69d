"""Telemetry samples as CSV: one row per frame, the host's receive time first (bus time on the
bench's links, wall time on a real port), then every field of the frame by its name."""

from __future__ import annotations

import csv
from collections.abc import Iterable
from dataclasses import astuple
from pathlib import Path
from typing import TextIO

from firmware_emulators.firmware.knee.telemetry import FIELDS, Telemetry

HEADER = ("received_s", *FIELDS)


class TelemetryCsv:
    def __init__(self, stream: TextIO) -> None:
        self.writer = csv.writer(stream)
        self.writer.writerow(HEADER)
        self.rows = 0

    def write(self, received_s: float, sample: Telemetry) -> None:
        self.writer.writerow((f"{received_s:.6f}", *(
            f"{v:.6g}" if isinstance(v, float) else v for v in astuple(sample))))
        self.rows += 1


def write_csv(path: Path, samples: Iterable[tuple[float, Telemetry]]) -> int:
    with path.open("w", newline="") as stream:
        out = TelemetryCsv(stream)
        for received_s, sample in samples:
            out.write(received_s, sample)
        return out.rows
