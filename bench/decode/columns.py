"""One message's decoded frames written as text, JSON lines or CSV rows, a column at a time.

:class:`~bench.decode.output.FrameWriter` writes one frame per call; this writes the same
characters for a whole block of frames of one message: each signal's values are formatted by
one ``map`` over the column (``str`` for exact integers, ``repr(round(v, 9))`` for floats, the
choice's name where the DBC has one), then each line is one %-template filled from the
columns. The output is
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
    """``repr(round(v, 9))`` for each value. Where ``repr(v)`` already has at most nine
    decimals and no exponent, ``round(v, 9) == v`` (that decimal is within half an ulp of
    ``v``, so the nearest nine-decimal number is too), and only the others are rounded."""
    texts = list(map(repr, values))
    size = len(texts)
    dots = np.fromiter(map(str.find, texts, repeat(".")), np.int64, size)
    exponents = np.fromiter(map(str.find, texts, repeat("e")), np.int64, size)
    lengths = np.fromiter(map(len, texts), np.int64, size)
    for i in np.flatnonzero((exponents >= 0) | ((dots >= 0) & (lengths - dots > 10))).tolist():
        texts[i] = repr(round(values[i], 9))
    return texts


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


def _fixed(text: str) -> str:
    """``text`` as the constant part of a %-template."""
    return text.replace("%", "%%")


def text_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> list[str]:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals}
    head = f" {line} 0x{spec.frame_id:03X} {spec.name} ({sender}) "
    fields = " ".join(_fixed(f"{name}=") + "%s" + _fixed(f" {units[name]}" if units.get(name)
                                                         else "") for name in names)
    template = "%s" + _fixed(head) + fields + "\n"
    stamps = list(map("{:12.6f}".format, block.timestamps[rows].tolist()))
    values = [_column(block, name, rows, _plain_column, str) for name in names]
    return list(map(template.__mod__, zip(stamps, *values, strict=True)))


def json_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> list[str]:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals if s.unit}
    stamps = block.timestamps[rows]
    times = (list(map(repr, stamps.tolist())) if np.isfinite(stamps).all()
             else [json.dumps(t) for t in stamps.tolist()])
    head = (f', "line": {json.dumps(line)}, "id": {spec.frame_id}, "message": '
            f'{json.dumps(spec.name)}, "sender": {json.dumps(sender)}, "signals": {{')
    fields = ", ".join(_fixed(f"{json.dumps(name)}: ") + "%s" for name in names)
    tail = "}, \"units\": " + json.dumps({n: units[n] for n in names if n in units}) + "}\n"
    template = '{"timestamp": %s' + _fixed(head) + fields + _fixed(tail)
    values = [_column(block, name, rows, _json_column, json.dumps) for name in names]
    return list(map(template.__mod__, zip(times, *values, strict=True)))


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
    """One signal's texts: ``plain`` for values, ``quote(name)`` for a choice's name
    (formatted once per distinct value, then spread)."""
    values = block.signals[name][rows]
    table = block.choices.get(name)
    if table is None:
        return plain(values)
    distinct, where = np.unique(values, return_inverse=True)
    names = {int(k): quote(v) for k, v in table.items()}
    texts = [names.get(int(v), text) for v, text in zip(distinct.tolist(), plain(distinct),
                                                        strict=True)]
    return np.array(texts, dtype=object)[where.ravel()].tolist()
