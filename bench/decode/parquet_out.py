"""``hil-bench decode --format parquet --output DIR``: one Parquet table per message.

``DIR/<line>/<message>.parquet``, where ``<line>`` is the label the other formats print (the
name given with ``--dbc CHANNEL:NAME=FILE``, else the channel): a ``timestamp`` column (s,
float64) and one column per signal, exact integers as int64/uint64 (beyond: decimals of scale 0,
or their text past 76 digits) and the rest as float64,
null in the frames whose multiplexer does not select the signal. Each signal's unit is in its
field's metadata (``unit``), a choice table as JSON (``choices``), the message's ID and
senders in the schema's. Frames are appended a chunk of the log at a time (one row group each),
so memory stays bounded; pandas and polars read the tables as they are.
"""

from __future__ import annotations

import decimal
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from bench.decode.bulk import DecodedFrames, integer_range
from bench.errors import ConfigError


def schema(spec: Any, block: DecodedFrames) -> pa.Schema:
    fields = [pa.field("timestamp", pa.float64(), nullable=False, metadata={"unit": "s"})]
    for signal in spec.signals:
        values = block.signals[signal.name]
        kind = {"i": pa.int64(), "u": pa.uint64(), "O": wide_integers(signal)}.get(
            values.dtype.kind, pa.float64())
        metadata = {"unit": signal.unit or ""}
        if signal.choices:
            metadata["choices"] = json.dumps({int(k): str(v) for k, v in signal.choices.items()})
        fields.append(pa.field(signal.name, kind, metadata=metadata))
    return pa.schema(fields, metadata={"message": spec.name, "frame_id": str(spec.frame_id),
                                       "senders": ",".join(spec.senders or [])})


def wide_integers(signal: Any) -> pa.DataType:
    """Exact integers beyond 64 bits (a 64-bit counter with an offset): a decimal of scale 0
    while 76 digits hold every value the signal can take, else their decimal text."""
    digits = max(len(str(abs(end))) for end in integer_range(signal))
    if digits <= 38:
        return pa.decimal128(38, 0)
    return pa.decimal256(76, 0) if digits <= 76 else pa.string()


def column(values: np.ndarray, kind: pa.DataType, mask: np.ndarray | None) -> pa.Array:
    if values.dtype.kind != "O":
        return pa.array(values, kind, mask=mask)
    convert = str if kind == pa.string() else decimal.Decimal
    return pa.array([convert(v) for v in values.tolist()], kind, mask=mask)


def file_name(text: str) -> str:
    """``text`` as one path component: a channel name comes from the log being read, and a
    log must not choose where the tables go (``../x`` becomes ``.._x``)."""
    name = re.sub(r"[^A-Za-z0-9._-]", "_", text)
    return "_" if name in ("", ".", "..") else name


class ParquetTables:
    def __init__(self, directory: Path) -> None:
        if directory.exists() and not directory.is_dir():
            raise ConfigError(f"--output {directory}: a directory for the Parquet tables, "
                              "not a file")
        self.directory = directory
        self.writers: dict[tuple[str, str], pq.ParquetWriter] = {}

    def write(self, line: str, spec: Any, block: DecodedFrames) -> None:
        key = (line, spec.name)
        writer = self.writers.get(key)
        if writer is None:
            target = self.directory / file_name(line or "log") / f"{file_name(spec.name)}.parquet"
            target.parent.mkdir(parents=True, exist_ok=True)
            writer = self.writers[key] = pq.ParquetWriter(target, schema(spec, block))
        columns = [pa.array(block.timestamps, pa.float64())]
        for field in list(writer.schema)[1:]:
            values, present = block.signals[field.name], block.present[field.name]
            columns.append(column(values, field.type, None if present.all() else ~present))
        writer.write_table(pa.Table.from_arrays(columns, schema=writer.schema))

    def close(self) -> None:
        for writer in self.writers.values():
            writer.close()
        self.writers.clear()
