"""A BLF file read into arrays, chunk by chunk, without a python-can ``Message`` per frame.

A BLF file is a header and a sequence of zlib-compressed log containers; inside them, objects
of a fixed layout per type. python-can's ``BLFReader`` unpacks each object into a ``Message``
(~3 us a frame here); this reader decompresses a container (zlib, in C), then reads every run
of classic CAN frames (``CAN_MESSAGE``, 48 bytes, the object python-can's writer and so the
bench's kernel writes) as one numpy structured view. Any other object (an error frame,
``CAN_MESSAGE2``, FD frames, markers) is unpacked one at a time with python-can's own layouts
and its rules, so the frames are python-can's, field for field: the tests read random files
with both and compare every frame.

Timestamps: python-can computes ``float(Decimal(t) * 1e-9) + start``, the correctly rounded
``t / 10**9``; IEEE division of the exact float of ``t`` by ``1e9`` is correctly rounded too,
so the two agree for every ``t`` below 2**53 ns (104 days of bus time).
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from can.io import blf

CAN_RECORD = np.dtype([
    ("signature", "S4"), ("header_size", "<u2"), ("header_version", "<u2"),
    ("obj_size", "<u4"), ("obj_type", "<u4"), ("flags", "<u4"), ("client", "<u2"),
    ("version", "<u2"), ("timestamp", "<u8"), ("channel", "<u2"), ("msg_flags", "u1"),
    ("dlc", "u1"), ("can_id", "<u4"), ("data", "u1", (8,))])
assert CAN_RECORD.itemsize == 48
CHUNK_FRAMES = 1 << 16  # frames per chunk handed on: memory stays bounded for any file size (120 MB
# for a million-frame BLF -> JSON lines; 1 << 18 took 290 MB and no less time)


class BlfObjectError(ValueError):
    """An object python-can's reader would not read either (its message)."""


@dataclass
class BlfFrames:
    """Frames as columns, in file order (what :class:`~bench.decode.bulk.FrameArrays` holds,
    plus the channel and the direction python-can gives each ``Message``)."""

    stamps: np.ndarray  # float64 s
    can_ids: np.ndarray  # int64, without the extended flag
    extended: np.ndarray  # bool
    remote: np.ndarray  # bool
    error: np.ndarray  # bool
    rx: np.ndarray  # bool
    dlc: np.ndarray  # int64
    channel: np.ndarray  # int64 (python-can's channel: the BLF channel - 1)
    payloads: np.ndarray  # (n, 8) uint8, zero beyond the frame's data
    names: np.ndarray | None = None  # object: str(channel) where a channel is a name (text logs)
    datalen: np.ndarray | None = None  # int64: bytes of data where not min(dlc, 8) (text logs)

    def __len__(self) -> int:
        return len(self.stamps)

    @classmethod
    def empty(cls) -> BlfFrames:
        return cls(np.zeros(0), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, bool),
                   np.zeros(0, bool), np.zeros(0, bool), np.zeros(0, np.int64),
                   np.zeros(0, np.int64), np.zeros((0, 8), np.uint8), np.zeros(0, object))

    @classmethod
    def join(cls, parts: list[BlfFrames]) -> BlfFrames:
        names = (np.concatenate([p.names for p in parts])
                 if all(p.names is not None for p in parts) else None)
        columns = {f: np.concatenate([getattr(p, f) for p in parts]) for f in FIELDS}
        datalen = (np.concatenate([p.kept() for p in parts])
                   if any(p.datalen is not None for p in parts) else None)
        return cls(**columns, names=names, datalen=datalen)

    def kept(self) -> np.ndarray:
        """The bytes of data python-can gives each frame: none for a remote frame, else the
        DLC's (at most 8), unless a text log's line had fewer."""
        if self.datalen is not None:
            return self.datalen
        return np.where(self.remote, 0, np.minimum(self.dlc, 8))


FIELDS = ("stamps", "can_ids", "extended", "remote", "error", "rx", "dlc", "channel",
          "payloads")


class BlfArrayReader:
    """``for chunk in BlfArrayReader(path)``: the file's frames, CHUNK_FRAMES at a time.
    ``file_size`` and ``object_count`` are the header's (for the truncation check)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file: BinaryIO = path.open("rb")
        head = self.file.read(blf.FILE_HEADER_STRUCT.size)
        if len(head) < blf.FILE_HEADER_STRUCT.size:
            raise BlfObjectError("the file is shorter than a BLF header")
        header = blf.FILE_HEADER_STRUCT.unpack(head)
        if header[0] != b"LOGG":
            raise blf.BLFParseError("Unexpected file format")
        self.file_size, self.object_count = header[10], header[12]
        self.start = blf.systemtime_to_timestamp(header[14:22])
        self.file.read(header[1] - blf.FILE_HEADER_STRUCT.size)
        self.frames = 0

    def close(self) -> None:
        self.file.close()

    def __enter__(self) -> BlfArrayReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> Iterator[BlfFrames]:
        tail, parts, held = b"", [], 0
        for container in self._containers():
            data = tail + container if tail else container
            part, used = self._parse(data)
            tail = data[used:]
            if len(part):
                parts.append(part)
                held += len(part)
            if held >= CHUNK_FRAMES:
                yield self._hand_on(parts)
                parts, held = [], 0
        if parts:
            yield self._hand_on(parts)

    def _hand_on(self, parts: list[BlfFrames]) -> BlfFrames:
        chunk = parts[0] if len(parts) == 1 else BlfFrames.join(parts)
        self.frames += len(chunk)
        return chunk

    def _containers(self) -> Iterator[bytes]:
        """The uncompressed bytes of each log container, as python-can reads them."""
        base = blf.OBJ_HEADER_BASE_STRUCT
        while True:
            head = self.file.read(base.size)
            if not head:
                return
            signature, _, _, obj_size, obj_type = base.unpack(head)
            if signature != b"LOBJ":
                raise blf.BLFParseError()
            body = self.file.read(obj_size - base.size)
            self.file.read(obj_size % 4)
            if obj_type != blf.LOG_CONTAINER:
                continue
            method, _ = blf.LOG_CONTAINER_STRUCT.unpack_from(body)
            data = body[blf.LOG_CONTAINER_STRUCT.size:]
            if method == blf.ZLIB_DEFLATE:
                yield zlib.decompressobj().decompress(data)
            elif method == blf.NO_COMPRESSION:
                yield data

    def _parse(self, data: bytes) -> tuple[BlfFrames, int]:
        """The frames of ``data`` and how many of its bytes they used (an object cut by the
        container's end waits for the next one)."""
        runs: list[BlfFrames] = []
        singles: list[tuple[object, ...]] = []
        pos, end = 0, len(data)
        while pos + 8 <= end:
            found = data.find(b"LOBJ", pos, pos + 8)  # objects are padded to 4 bytes
            if found < 0:
                raise blf.BLFParseError("Could not find next object")
            pos = found
            if pos + blf.OBJ_HEADER_BASE_STRUCT.size > end:
                break
            _, _, version, size, kind = blf.OBJ_HEADER_BASE_STRUCT.unpack_from(data, pos)
            if pos + size > end:
                break  # continues in the next container
            if kind == blf.CAN_MESSAGE and version == 1 and size == CAN_RECORD.itemsize:
                if singles:
                    runs.append(_singles(singles, self.start))
                    singles = []
                count = _run_length(data, pos, end)
                runs.append(_run(data, pos, count, self.start))
                pos += count * CAN_RECORD.itemsize
                continue
            single = _single(data, pos, version, size, kind, self.start)
            if single is not None:
                singles.append(single)
            pos += size
        if singles:
            runs.append(_singles(singles, self.start))
        if not runs:
            return BlfFrames.empty(), pos
        return (runs[0] if len(runs) == 1 else BlfFrames.join(runs)), pos


def _run_length(data: bytes, pos: int, end: int) -> int:
    """How many 48-byte CAN_MESSAGE objects follow each other from ``pos``."""
    records = np.frombuffer(data, CAN_RECORD, (end - pos) // CAN_RECORD.itemsize, pos)
    fits = ((records["signature"] == b"LOBJ") & (records["obj_type"] == blf.CAN_MESSAGE)
            & (records["obj_size"] == CAN_RECORD.itemsize) & (records["header_version"] == 1))
    return int(np.argmin(fits)) if not fits.all() else len(fits)


def _stamps(raw: np.ndarray, flags: np.ndarray, start: float) -> np.ndarray:
    divisor = np.where(flags == blf.TIME_TEN_MICS, 1e5, 1e9)
    return raw.astype(np.float64) / divisor + start


def _run(data: bytes, pos: int, count: int, start: float) -> BlfFrames:
    r = np.frombuffer(data, CAN_RECORD, count, pos)
    dlc = r["dlc"].astype(np.int64)
    remote = (r["msg_flags"] & blf.REMOTE_FLAG) != 0
    kept = np.where(remote, 0, dlc)  # python-can keeps data[:dlc], none for a remote frame
    payloads = r["data"] * (np.arange(8) < kept[:, None])
    can_id = r["can_id"]
    return BlfFrames(_stamps(r["timestamp"], r["flags"], start),
                     (can_id & 0x1FFFFFFF).astype(np.int64), (can_id & blf.CAN_MSG_EXT) != 0,
                     remote, np.zeros(count, dtype=bool),
                     (r["msg_flags"] & blf.DIR) == 0, dlc, r["channel"].astype(np.int64) - 1,
                     payloads.astype(np.uint8))


def _single(data: bytes, pos: int, version: int, size: int, kind: int,
            start: float) -> tuple[object, ...] | None:
    """One object the slow way: (raw time, time flags, id, ext, remote, error, rx, dlc,
    channel, data) as python-can reads it, or None for what it skips (markers, FD frames:
    the TI controllers are classic CAN; ``hil-bench decode`` reads those files with
    python-can's reader instead, see :func:`has_fd`)."""
    at = pos + blf.OBJ_HEADER_BASE_STRUCT.size
    if version == 1:
        flags, _, _, raw = blf.OBJ_HEADER_V1_STRUCT.unpack_from(data, at)
        at += blf.OBJ_HEADER_V1_STRUCT.size
    elif version == 2:
        flags, _, _, raw = blf.OBJ_HEADER_V2_STRUCT.unpack_from(data, at)
        at += blf.OBJ_HEADER_V2_STRUCT.size
    else:
        return None
    if kind in (blf.CAN_MESSAGE, blf.CAN_MESSAGE2):
        channel, msg_flags, dlc, can_id, payload = blf.CAN_MSG_STRUCT.unpack_from(data, at)
        remote = bool(msg_flags & blf.REMOTE_FLAG)
        return (raw, flags, can_id, remote, False, not msg_flags & blf.DIR, dlc, channel,
                b"" if remote else payload[:dlc])
    if kind == blf.CAN_ERROR_EXT:
        members = blf.CAN_ERROR_EXT_STRUCT.unpack_from(data, at)
        return (raw, flags, members[7], False, True, True, members[5], members[0],
                members[9][:members[5]])
    if kind in (blf.CAN_FD_MESSAGE, blf.CAN_FD_MESSAGE_64):
        raise FdFrames()
    return None


class FdFrames(Exception):
    """The file holds CAN FD frames: read it with python-can's reader."""


def _singles(items: list[tuple[object, ...]], start: float) -> BlfFrames:
    count = len(items)
    columns = list(zip(*items, strict=True))
    can_id = np.array(columns[2], dtype=np.uint64)
    payloads = np.zeros((count, 8), dtype=np.uint8)
    for i, payload in enumerate(columns[8]):
        data = bytes(payload)[:8]
        payloads[i, :len(data)] = np.frombuffer(data, dtype=np.uint8)
    return BlfFrames(_stamps(np.array(columns[0], dtype=np.uint64),
                             np.array(columns[1], dtype=np.uint32), start),
                     (can_id & 0x1FFFFFFF).astype(np.int64), (can_id & blf.CAN_MSG_EXT) != 0,
                     np.array(columns[3], dtype=bool), np.array(columns[4], dtype=bool),
                     np.array(columns[5], dtype=bool), np.array(columns[6], dtype=np.int64),
                     np.array(columns[7], dtype=np.int64) - 1, payloads)
