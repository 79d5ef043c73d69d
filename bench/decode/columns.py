"""One message's decoded frames written as text, JSON lines or CSV rows, a column at a time.

:class:`~bench.decode.output.FrameWriter` writes one frame per call; this writes the same
characters for a whole block of frames of one message: each signal's values are formatted
over the column at once (``str`` for exact integers, ``repr(round(v, 9))`` for floats, the
choice's name where the DBC has one), then each line is filled from the columns between the
fixed text around them (:mod:`bench.decode.speedups`: in C where built). The output is
``FrameWriter``'s, character for character (tested on every signal kind); only the number of
Python operations per frame differs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from bench.decode.bulk import DecodedFrames
from bench.decode.speedups import FIXED6_W12, REPR, REPR_ROUND9, fill, float_texts, int_texts
from bench.decode.speedups import Cell as Column  # texts, or numbers and their format

INT = -1  # the format of an integer column: str(v)


def numbers(values: np.ndarray, mode: int = REPR_ROUND9) -> Column:
    """A column of numbers, formatted when the row is written: floats in ``mode``, integers
    as ``str``."""
    if values.dtype.kind == "f":
        return np.ascontiguousarray(values, dtype=np.float64), mode
    if values.dtype.kind in "iu":
        wide = np.int64 if values.dtype.kind == "i" else np.uint64
        return np.ascontiguousarray(values, dtype=wide), INT
    return list(map(str, values.tolist()))


def texts(column: Column) -> list[str]:
    """The column's texts."""
    if isinstance(column, list):
        return column
    values, mode = column
    return int_texts(values) if mode == INT else float_texts(values, mode)


def _json_column(values: np.ndarray) -> Column:
    """``json.dumps(_plain(v))`` for each value."""
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        return [json.dumps(round(v, 9)) if math.isfinite(v) else json.dumps(v)
                for v in values.tolist()]
    return numbers(values)


def patterns(block: DecodedFrames, rows: np.ndarray) -> Iterable[tuple[np.ndarray, list[str]]]:
    """Rows (positions in the block) grouped by which signals they have (a multiplexer
    selects some), each group with its signals' names in the DBC's order."""
    names = list(block.signals)
    if all(block.present[n][rows].all() for n in names):
        yield rows, names
        return
    present = np.stack([block.present[n][rows] for n in names], axis=1)
    if len(names) < 20:  # each row's signals as one small number: counted, not sorted
        codes = present.astype(np.int64) @ (1 << np.arange(len(names), dtype=np.int64))
        for code in np.flatnonzero(np.bincount(codes)).tolist():
            yield rows[codes == code], [n for k, n in enumerate(names) if code >> k & 1]
        return
    kinds, which = np.unique(present, axis=0, return_inverse=True)
    for k, kind in enumerate(kinds):
        yield rows[which.ravel() == k], [n for n, on in zip(names, kind, strict=True) if on]


SMALL_CHOICES = 1 << 16  # choice values below this are looked up in a table, not sorted


def _slots(head: str, names: list[str], label: Callable[[int, str], str],
           between: Callable[[int, str], str], tail: str) -> list[str]:
    """The fixed text around each value of a row: ``head``, then per signal its ``label``
    before the value and what follows it (``between``), the last one followed by ``tail``."""
    parts = ["", head]
    for k, name in enumerate(names):
        parts[-1] += label(k, name)
        parts.append(between(k, name))
    parts[-1] += tail
    return parts


Rows = tuple[list[str], list[Column]]  # the fixed parts of a row, and its columns


def lines(rows: Rows) -> list[str]:
    """Each row's text: the parts with one cell of each column between them."""
    parts, cells = rows
    return fill(parts, [texts(column) for column in cells])


def text_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> Rows:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals}
    last = len(names) - 1
    parts = _slots(f" {line} 0x{spec.frame_id:03X} {spec.name} ({sender}) ", names,
                   lambda k, name: f"{name}=",
                   lambda k, name: (f" {units[name]}" if units.get(name) else "")
                   + (" " if k < last else ""), "\n")
    values = [_column(block, name, rows, numbers, str) for name in names]  # output.py's form
    return parts, [numbers(block.timestamps[rows], FIXED6_W12), *values]


def json_lines(block: DecodedFrames, rows: np.ndarray, names: list[str], line: str,
               spec: Any) -> Rows:
    sender = ",".join(spec.senders or [])
    units = {s.name: s.unit or "" for s in spec.signals if s.unit}
    stamps = block.timestamps[rows]
    times = (numbers(stamps, REPR) if np.isfinite(stamps).all()
             else [json.dumps(t) for t in stamps.tolist()])
    head = (f', "line": {json.dumps(line)}, "id": {spec.frame_id}, "message": '
            f'{json.dumps(spec.name)}, "sender": {json.dumps(sender)}, "signals": {{')
    tail = "}, \"units\": " + json.dumps({n: units[n] for n in names if n in units}) + "}\n"
    parts = _slots(head, names, lambda k, name: (", " if k else "") + f"{json.dumps(name)}: ",
                   lambda k, name: "", tail)
    parts[0] = '{"timestamp": '
    values = [_column(block, name, rows, _json_column, json.dumps) for name in names]
    return parts, [times, *values]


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
            plain: Callable[[np.ndarray], Column], quote: Callable[[Any], str]) -> Column:
    """One signal's column: ``plain`` for values, ``quote(name)`` for a choice's name
    (formatted once per distinct value, then spread)."""
    values = block.signals[name][rows]
    table = block.choices.get(name)
    if table is None:
        return plain(values)
    names = {int(k): quote(v) for k, v in table.items()}
    small = values.dtype.kind in "iu" and len(values) and values.min() >= 0 and \
        values.max() < SMALL_CHOICES
    if small:  # a table indexed by the value: no sort
        distinct = np.flatnonzero(np.bincount(values))
    else:
        distinct, where = np.unique(values, return_inverse=True)
    spelled = [names.get(int(v), text) for v, text in zip(
        distinct.tolist(), texts(plain(distinct.astype(values.dtype))), strict=True)]
    if small:
        lookup = np.empty(int(distinct[-1]) + 1, dtype=object)
        lookup[distinct] = spelled
        return lookup[values].tolist()
    return np.array(spelled, dtype=object)[where.ravel()].tolist()
