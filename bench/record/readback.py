"""Read a recording back without a viewer (tests, CI): rows per entity and the latest bus
time present, with the SDK's RRD reader. Works on a file without its footer (a killed run)."""

from __future__ import annotations

import warnings
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyarrow as pa
from rerun.chunk import RrdReader

from bench.record.layout import TIMELINE
from bench.units import NS_PER_S


def chunks(path: Path) -> Iterator[Any]:
    """Every chunk of the file's recording. A file without its footer (a killed run) is read
    by a whole-file scan; the SDK's warning about that is expected here and not repeated."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="RRD file has no footer")
        reader = RrdReader(path)
    yield from reader.stream().collect().stream()


def rows_per_entity(path: Path) -> Counter[str]:
    rows: Counter[str] = Counter()
    for chunk in chunks(path):
        rows[str(chunk.entity_path)] += chunk.num_rows
    return rows


def last_bus_time_s(path: Path, prefix: str = "/can/") -> float:
    """The latest ``bus_time`` of any row under ``prefix`` (0.0 if there is none)."""
    latest = 0
    for chunk in chunks(path):
        if not str(chunk.entity_path).startswith(prefix) or chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        if TIMELINE in batch.schema.names and batch.num_rows:
            values = batch.column(TIMELINE).cast(pa.int64()).to_pylist()
            latest = max([latest, *(v for v in values if v is not None)])
    return latest / NS_PER_S
