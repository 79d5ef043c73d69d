"""``hil-bench decode FILE``: every frame of a log decoded with its channel's DBC, in bulk.

A chunk of the log at a time (:mod:`bench.decode.chunks`): per channel, the frames of each
message are decoded as arrays (:mod:`bench.decode.bulk`) and formatted a column at a time
(:mod:`bench.decode.columns`); the lines go back into the log's order and out in one write,
made while the next chunk is decoded (:mod:`bench.decode.background_write`).
Frames the DBC does not know, or that do not decode, are printed as such, one at a time (they
are few in a log worth decoding). Text, JSON lines and CSV are what the frame-by-frame writer
of live decoding prints, character for character; Parquet writes one table per message.
"""

from __future__ import annotations

import csv
import gc
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from bench.decode import columns
from bench.decode.background_write import BackgroundWriter
from bench.decode.bulk import decode_arrays
from bench.decode.chunks import LogChunk, read_chunks
from bench.decode.output import CSV_HEADER, undecoded_line
from bench.decode.speedups import rows_text
from bench.errors import ConfigError

if TYPE_CHECKING:
    from bench.decode.parquet_out import ParquetTables

ROWS: dict[str, Callable[..., columns.Rows]] = {
    "text": columns.text_lines, "jsonl": columns.json_lines}


def decode_file(dbc_map: Any, path: Path, only: set[str] | None, fmt: str, out: TextIO,
                output: Path | None = None) -> dict[str, int]:
    """Decode ``path`` with ``dbc_map`` (a :class:`~bench.cli.dbc_args.DbcMap`: which DBC
    for which channel) to ``out`` (or, for Parquet, the directory ``output``); returns the
    frames of channels no DBC describes, counted per channel."""
    if (fmt == "parquet") != (output is not None):
        raise ConfigError("--format parquet writes its tables under --output DIR, and only it")
    undescribed: dict[str, int] = {}
    tables = None
    if output is not None:
        from bench.decode.parquet_out import ParquetTables  # pyarrow: only for Parquet

        tables = ParquetTables(output)
    rows_out = csv.writer(out) if fmt == "csv" else None
    if rows_out is not None:
        rows_out.writerow(CSV_HEADER)
    collecting = gc.isenabled()
    try:
        gc.disable()  # millions of short-lived lists and strings, no cycles: the collector's
        # passes over them cost more than the decoding (3x in a profile of a candump log)
        with BackgroundWriter(out) as text_out:
            for chunk in read_chunks(path):
                pieces = decode_chunk(dbc_map, chunk, only, fmt, undescribed, tables)
                if rows_out is not None:
                    for rows in pieces:
                        rows_out.writerows(rows)
                elif tables is None:
                    text_out.put(pieces)  # written while the next chunk is decoded
    finally:
        if tables is not None:
            tables.close()
        if collecting:
            gc.enable()
    return undescribed


def decode_chunk(dbc_map: Any, chunk: LogChunk, only: set[str] | None, fmt: str,
                 undescribed: dict[str, int], tables: ParquetTables | None) -> Any:
    """What to write for the frames of ``chunk`` that are written, in the log's order: the
    text (text, JSON lines), or each frame's CSV rows."""
    blocks: list[tuple[np.ndarray, columns.Rows]] = []  # (rows in the chunk, their text)
    csv_pieces = np.empty(len(chunk), dtype=object) if fmt == "csv" else None
    written = np.zeros(len(chunk), dtype=bool)
    undecoded: tuple[list[int], list[Any]] = ([], [])
    for channel in sorted(set(chunk.channels.tolist())):
        rows = np.flatnonzero(chunk.channels == channel)
        item = dbc_map.lookup(channel)
        if item is None:
            undescribed[channel] = undescribed.get(channel, 0) + len(rows)
            continue
        label = item.label(channel)
        decoded, rejected = decode_arrays(item.db, chunk.arrays.take(rows))
        for name, block in decoded.items():
            if only is not None and name not in only:
                continue
            spec = item.db.get_message_by_name(name)
            assert block.index is not None
            if tables is not None:
                tables.write(label, spec, block)
                continue
            for sub, names in columns.patterns(block, np.arange(len(block.timestamps))):
                target = rows[block.index[sub]]
                written[target] = True
                if csv_pieces is None:
                    blocks.append((target, ROWS[fmt](block, sub, names, label, spec)))
                    continue
                texts = columns.csv_rows(block, sub, names, label, spec)
                csv_pieces[target] = np.fromiter(texts, dtype=object, count=len(texts))
        if only is None and tables is None:
            for i in rows[rejected].tolist():
                data = bytes(chunk.arrays.payloads[i, :chunk.datalen[i]])
                can_id = int(chunk.can_ids[i])
                text = undecoded_line(fmt, float(chunk.arrays.stamps[i]), label, can_id, data,
                                      why(item.db, can_id, int(chunk.arrays.lengths[i]),
                                          len(data)))
                undecoded[0].append(i)
                undecoded[1].append([text] if fmt == "csv" else text)
                written[i] = True
    if csv_pieces is not None:
        for i, rows_of_frame in zip(*undecoded, strict=True):
            csv_pieces[i] = rows_of_frame
        return csv_pieces[written].tolist()
    if undecoded[0]:
        blocks.append((np.array(undecoded[0], dtype=np.int64), (["", ""], [undecoded[1]])))
    return chunk_text(blocks, written)


def chunk_text(blocks: list[tuple[np.ndarray, columns.Rows]], written: np.ndarray) -> str:
    """The rows of every block, each where its frame is in the log: at once in C (where
    built and all is ASCII), else a line at a time."""
    rank = np.cumsum(written) - 1  # each written frame's place among those written
    count = int(written.sum())
    text = rows_text(count, [(rank[target], parts, cells) for target, (parts, cells) in blocks])
    if text is not None:
        return text
    lines = np.empty(count, dtype=object)
    for target, rows in blocks:
        lines[rank[target]] = columns.lines(rows)
    return "".join(lines.tolist())


def why(db: Any, can_id: int, dlc: int, data_bytes: int) -> str:
    try:
        spec = db.get_message_by_frame_id(can_id)
    except KeyError:
        return "unknown ID"
    if dlc != spec.length:
        return f"undecodable {spec.name} (DLC {dlc}, the DBC says {spec.length})"
    if data_bytes < min(dlc, 8):
        return f"undecodable {spec.name} (DLC {dlc}, {data_bytes} data bytes)"
    return f"undecodable {spec.name}"
