"""A log a user names, as chunks of arrays: BLF, candump and ASC through array readers
(:mod:`bench.decode.blf_arrays`, :mod:`~bench.decode.candump_arrays`,
:mod:`~bench.decode.asc_arrays`), every other format through python-can's reader, a chunk of
messages at a time. Either way memory stays bounded by the chunk, and the frames are
python-can's (tested against its readers).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import can
import numpy as np

from bench.decode.asc_arrays import asc_chunks
from bench.decode.blf_arrays import CHUNK_FRAMES, BlfArrayReader, BlfFrames, FdFrames
from bench.decode.bulk import FrameArrays, not_decodable
from bench.decode.candump_arrays import candump_chunks
from bench.decode.logs import READ_ERRORS, check_blf_counts, check_text_end
from bench.errors import ConfigError
from bench.user_files import input_file, log_format_available

TEXT_READERS = {".log": candump_chunks, ".asc": asc_chunks}  # text logs read into arrays


@dataclass
class LogChunk:
    arrays: FrameArrays
    channels: np.ndarray  # object: each frame's channel as the decoding commands name it
    can_ids: np.ndarray  # int64, without the extended flag
    datalen: np.ndarray  # int64: bytes of data python-can gives the frame
    error: np.ndarray  # bool
    remote: np.ndarray  # bool

    def __len__(self) -> int:
        return len(self.can_ids)


def read_chunks(path: Path, option: str = "") -> Iterator[LogChunk]:
    """Every frame of ``path`` in file order, a chunk at a time; an unreadable file is one
    :class:`~bench.errors.ConfigError`, and a truncated BLF is refused before any frame."""
    input_file(path, "log file", option)
    log_format_available(path, option)
    check_text_end(path)
    if path.suffix.lower() == ".blf":
        try:
            yield from _blf_chunks(path)
            return
        except FdFrames:
            pass  # CAN FD objects: python-can's reader has their rules
    elif path.suffix.lower() in TEXT_READERS:
        yield from _text_chunks(path, TEXT_READERS[path.suffix.lower()])
        return
    yield from _python_can_chunks(path)


def _text_chunks(path: Path, reader: Callable[[Path], Iterator[BlfFrames]]
                 ) -> Iterator[LogChunk]:
    try:
        for frames in reader(path):
            yield _of_frames(frames)
    except READ_ERRORS as exc:
        raise ConfigError(f"cannot read {path}: {exc or type(exc).__name__}") from None


def _blf_chunks(path: Path) -> Iterator[LogChunk]:
    try:
        reader = BlfArrayReader(path)
    except READ_ERRORS as exc:
        raise ConfigError(f"cannot read {path}: {exc or type(exc).__name__}") from None
    with reader:
        if reader.file_size == 0 or path.stat().st_size < reader.file_size:
            readable = sum(len(chunk) for chunk in _frames(path, reader))
            check_blf_counts(path, reader.file_size, reader.object_count, readable)
        for frames in _frames(path, reader):
            yield _of_frames(frames)


def _of_frames(frames: BlfFrames) -> LogChunk:
    if frames.names is None:
        numbers, where = np.unique(frames.channel, return_inverse=True)
        frames.names = np.array([str(n) for n in numbers.tolist()], dtype=object)[where]
    kept = frames.kept()
    arrays = FrameArrays((frames.can_ids << 1) | frames.extended, frames.dlc,
                         not_decodable(frames.error, frames.remote, frames.dlc, kept),
                         frames.stamps, frames.payloads)
    return LogChunk(arrays, frames.names, frames.can_ids, kept, frames.error, frames.remote)


def _frames(path: Path, reader: BlfArrayReader) -> Iterator[BlfFrames]:
    """The reader's chunks, each error it meets one ConfigError."""
    chunks = iter(reader)
    while True:
        try:
            yield next(chunks)
        except StopIteration:
            return
        except READ_ERRORS as exc:
            raise ConfigError(f"cannot read {path}: {exc or type(exc).__name__}") from None


def _python_can_chunks(path: Path) -> Iterator[LogChunk]:
    try:
        with can.LogReader(str(path)) as reader:
            if isinstance(reader, can.BLFReader) and (
                    reader.file_size == 0 or path.stat().st_size < reader.file_size):
                check_blf_counts(path, reader.file_size, reader.object_count, len(list(reader)))
            batch: list[can.Message] = []
            for msg in reader:
                batch.append(msg)
                if len(batch) >= CHUNK_FRAMES:
                    yield _of_messages(batch)
                    batch = []
            if batch:
                yield _of_messages(batch)
    except READ_ERRORS as exc:
        raise ConfigError(f"cannot read {path}: {exc or type(exc).__name__}") from None


def _of_messages(frames: list[can.Message]) -> LogChunk:
    return LogChunk(FrameArrays.of(frames),
                    np.array(["" if m.channel is None else str(m.channel) for m in frames],
                             dtype=object),
                    np.array([m.arbitration_id for m in frames], dtype=np.int64),
                    np.array([len(m.data) for m in frames], dtype=np.int64),
                    np.array([m.is_error_frame for m in frames], dtype=bool),
                    np.array([m.is_remote_frame for m in frames], dtype=bool))
