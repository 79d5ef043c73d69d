"""A run's bus log as a BLF file: the kernel's BLF objects (made in C as it delivers frames,
:class:`~bench.bus.server._core.BlfObjects`) written in zlib log containers under a file header.

The file is the one python-can's :class:`can.BLFWriter` writes for the same messages, byte for
byte (``hil_tests/bus/test_blf_log.py`` compares them): its format constants and structures are
python-can's own, and so are its choices, which this follows: containers of exactly
``BLFWriter.max_container_size`` bytes of objects (the last one shorter), compressed at zlib's
default level, and a header rewritten at the end with the file's sizes and object count. What
is the bench's is only that the objects are made in C: python-can's writer costs some 10 us of
the kernel's Python per frame, half of its budget per bus second (docs/performance.md).
"""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import BinaryIO

import can
from can.io import blf

from bench.bus.server._core import BlfObjects
from bench.units import NS_PER_S

CONTAINER = can.BLFWriter.max_container_size
COMPRESSION = -1  # zlib's default level, as BLFWriter's
_HEADER_VERSIONS = (0, 0, 0, 2, 6, 8, 1)  # BLFWriter's header fields after the application


class BlfFile:
    def __init__(self, path: Path) -> None:
        self.objects = BlfObjects()
        self._file: BinaryIO | None = path.open("wb")
        self.uncompressed_size = blf.FILE_HEADER_SIZE
        self._write_header(blf.FILE_HEADER_SIZE, None)

    def flush(self, final: bool = False) -> None:
        """Write whole containers of what is there (and, ``final``, the rest)."""
        objects, file = self.objects, self._file
        assert file is not None
        while objects.size >= CONTAINER or (final and objects.size):
            chunk = objects.take(CONTAINER)
            data = zlib.compress(chunk, COMPRESSION)
            size = blf.OBJ_HEADER_BASE_STRUCT.size + blf.LOG_CONTAINER_STRUCT.size + len(data)
            file.write(blf.OBJ_HEADER_BASE_STRUCT.pack(
                b"LOBJ", blf.OBJ_HEADER_BASE_STRUCT.size, 1, size, blf.LOG_CONTAINER))
            file.write(blf.LOG_CONTAINER_STRUCT.pack(blf.ZLIB_DEFLATE, len(chunk)))
            file.write(data)
            file.write(b"\x00" * (size % 4))
            self.uncompressed_size += (blf.OBJ_HEADER_BASE_STRUCT.size
                                       + blf.LOG_CONTAINER_STRUCT.size + len(chunk))

    def close(self) -> None:
        if self._file is None:
            return
        self.flush(final=True)
        size = self._file.tell()
        self._file.seek(0)
        last = self.objects.last_ns
        self._write_header(size, None if last < 0 else last / NS_PER_S)
        self._file.close()
        self._file = None

    def _write_header(self, file_size: int, stop_s: float | None) -> None:
        assert self._file is not None
        start_s = 0.0  # bus time: the file's times are bus time exactly
        header = blf.FILE_HEADER_STRUCT.pack(
            b"LOGG", blf.FILE_HEADER_SIZE, can.BLFWriter.application_id, *_HEADER_VERSIONS,
            file_size, self.uncompressed_size, self.objects.count, 0,
            *blf.timestamp_to_systemtime(start_s), *blf.timestamp_to_systemtime(stop_s))
        self._file.write(header + b"\x00" * (blf.FILE_HEADER_SIZE - len(header)))
