"""How ``hil-bench decode`` prints a frame: text, JSON lines or CSV (one row per signal)."""

from __future__ import annotations

import csv
import json
import sys
from typing import Any, TextIO

FORMATS = ("text", "jsonl", "csv")
CSV_HEADER = ["timestamp", "line", "id", "message", "sender", "signal", "value", "unit"]


class FrameWriter:
    def __init__(self, fmt: str, out: TextIO = sys.stdout) -> None:
        self.fmt, self.out = fmt, out
        self._csv = csv.writer(out) if fmt == "csv" else None
        if self._csv is not None:
            self._csv.writerow(CSV_HEADER)

    def decoded(self, t: float, line: str, can_id: int, spec: Any,
                signals: dict[str, Any]) -> None:
        sender = ",".join(spec.senders or [])
        units = {s.name: s.unit or "" for s in spec.signals}
        if self._csv is not None:
            for name, value in signals.items():
                self._csv.writerow([f"{t:.6f}", line, f"0x{can_id:X}", spec.name, sender, name,
                                    value, units.get(name, "")])
        elif self.fmt == "jsonl":
            self.out.write(json.dumps({
                "timestamp": t, "line": line, "id": can_id, "message": spec.name,
                "sender": sender, "signals": {k: _plain(v) for k, v in signals.items()},
                "units": {k: units[k] for k in signals if units.get(k)},
            }) + "\n")
        else:
            values = " ".join(f"{k}={_plain(v)}{(units.get(k) and ' ' + units[k]) or ''}"
                              for k, v in signals.items())
            self.out.write(f"{t:12.6f} {line} 0x{can_id:03X} {spec.name} ({sender}) {values}\n")

    def undecoded(self, t: float, line: str, can_id: int, data: bytes, why: str) -> None:
        text = undecoded_line(self.fmt, t, line, can_id, data, why)
        if self._csv is not None:
            self._csv.writerow(text)
        else:
            self.out.write(text)


def undecoded_line(fmt: str, t: float, line: str, can_id: int, data: bytes,
                   why: str) -> Any:
    """A frame that was not decoded: its text or JSON line, or its CSV row."""
    if fmt == "csv":
        return [f"{t:.6f}", line, f"0x{can_id:X}", "", "", why, data.hex(), ""]
    if fmt == "jsonl":
        return json.dumps({"timestamp": t, "line": line, "id": can_id, "undecoded": why,
                           "data": data.hex()}) + "\n"
    return f"{t:12.6f} {line} 0x{can_id:03X} {why}: {data.hex(' ')}\n"


def _plain(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 9)
    if isinstance(value, int | str):
        return value
    return str(value)  # a NamedSignalValue
