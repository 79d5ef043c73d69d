"""One message's decoded frames written as text, JSON lines or CSV rows, a column at a time.

:class:`~bench.decode.output.FrameWriter` writes one frame per call; this writes the same
characters for a whole block of frames of one message: each signal's values are formatted by
one ``map`` over the column (``str`` for exact integers, ``repr(round(v, 9))`` for floats, the
choice's name where the DBC has one), then the lines are joined. The output is
``FrameWriter``'s, character for character (tested on every signal kind); only the number of
Python operations per frame differs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable
from itertools import repeat
from typing import Any

import numpy as np

from bench.decode.bulk import DecodedFrames


def _floats(values: list[float]) -> list[str]:
    return list(map(repr, map(round, values, repeat(9))))


def _named(values: list[Any], table: dict[int, str], plain: Callable[[Any], str]) -> list[str]:
    return [table[int(v)] if int(v) in table else plain(v) for v in values]


def _plain_column(values: np.ndarray) -> list[str]:
    """``f"{_plain(v)}"`` for each value (output.py's text form)."""
    items = values.tolist()
    if values.dtype.kind == "f":
        return _floats(items)
    return list(map(str, items))


def _json_column(values: np.ndarray) -> list[str]:
    """``json.dumps(_plain(v))`` for each value."""
    items = values.tolist()
    if values.dtype.kind != "f":
        return list(map(str, items))
    if not np.isfinite(values).all():
        return [json.dumps(round(v, 9)) if math.isfinite(v) else json.dumps(v) for v in items]
    return _floats(items)


def patterns(block: DecodedFrames, rows: np.ndarray) -> Iterable[tuple[np.ndarray, list[str]]]:
    """Rows (positions in the block) grouped by which signals they have (a multiplexer
    selects some), each group with its signals' names in the DBC's order."""
    names = list(block.signals)
    if all(block.present[n][rows].all() for n in names):
        yield rows, names
        return
    present = np.stack([block.present[n][rows] for n in names], axis=1)
    kinds, which = np.unique(present, axis=0, return_inverse=True)
    for k, kind in enumerate(kinds):
        yield rows[which.ravel() == k], [n for n, on in zip(names, kind, strict=True) if on]


def text_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> list[str]:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals}
    head = f" {line} 0x{spec.frame_id:03X} {spec.name} ({sender})"
    stamps = list(map("{:12.6f}".format, block.timestamps[rows].tolist()))
    columns = [stamps]
    for name in names:
        unit = f" {units[name]}" if units.get(name) else ""
        values = _column(block, name, rows, _plain_column, str)
        columns.append([f"{name}={v}{unit}" for v in values])
    return [f"{t}{head} {' '.join(values)}\n" if values else f"{t}{head} \n"
            for t, *values in zip(*columns, strict=True)]


def json_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> list[str]:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals}
    stamps = block.timestamps[rows]
    times = (list(map(repr, stamps.tolist())) if np.isfinite(stamps).all()
             else [json.dumps(t) for t in stamps.tolist()])
    head = (f', "line": {json.dumps(line)}, "id": {spec.frame_id}, "message": '
            f'{json.dumps(spec.name)}, "sender": {json.dumps(sender)}, "signals": {{')
    columns = [[f"{json.dumps(name)}: {v}" for v in _column(block, name, rows, _json_column,
                                                             json.dumps)] for name in names]
    named_units = {n: u for n, u in units.items() if u}
    tail = "}, \"units\": " + json.dumps({n: named_units[n] for n in names
                                           if n in named_units}) + "}\n"
    return [f'{{"timestamp": {t}{head}{", ".join(values)}{tail}'
            for t, *values in zip(times, *columns, strict=True)]


def csv_rows(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
             spec: Any) -> list[list[list[Any]]]:
    """Per frame, the rows ``FrameWriter`` gives ``csv.writer``: one per signal."""
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals}
    stamps = list(map("{:.6f}".format, block.timestamps[rows].tolist()))
    head = [line, f"0x{spec.frame_id:X}", spec.name, sender]
    per_signal = []
    for name in names:
        values = block.signals[name][rows].tolist()
        table = block.choices.get(name)
        if table is not None:
            values = [table.get(int(v), v) for v in values]
        per_signal.append((name, values, units.get(name, "")))
    return [[[t, *head, name, values[i], unit] for name, values, unit in per_signal]
            for i, t in enumerate(stamps)]


def _column(block: DecodedFrames, name: str, rows: np.ndarray,
            plain: Callable[[np.ndarray], list[str]],
            quote: Callable[[Any], str]) -> list[str]:
    values = block.signals[name][rows]
    table = block.choices.get(name)
    if table is None:
        return plain(values)
    texts = plain(values)
    names = {int(k): quote(v) for k, v in table.items()}
    return [names.get(int(v), text) for v, text in zip(values.tolist(), texts, strict=True)]
