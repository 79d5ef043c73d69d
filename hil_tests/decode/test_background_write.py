"""The decoded text is written in a thread of its own while the next chunk is decoded: all of
it, in order; an error in the write is raised in the caller's thread, never lost; a reader
that goes away (``| head``) ends ``hil-bench decode`` quietly."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.decode.background_write import BackgroundWriter

ROOT = Path(__file__).resolve().parents[2]


def test_every_chunk_is_written_in_order() -> None:
    out = io.StringIO()
    with BackgroundWriter(out, depth=1) as writer:
        for k in range(200):
            writer.put(f"{k}\n")
    assert out.getvalue() == "".join(f"{k}\n" for k in range(200))


class FullDisk(io.StringIO):
    def __init__(self, room: int) -> None:
        super().__init__()
        self.room = room

    def write(self, text: str) -> int:
        if self.room == 0:
            raise OSError(28, "No space left on device")
        self.room -= 1
        return super().write(text)


def test_a_failed_write_is_raised_in_the_callers_thread() -> None:
    # at a later put, or at the end
    with pytest.raises(OSError, match="No space left"), \
            BackgroundWriter(FullDisk(room=3), depth=1) as writer:
        for k in range(1000):
            writer.put(f"{k}\n")
    # the last chunk fails: at the end
    with pytest.raises(OSError, match="No space left"), \
            BackgroundWriter(FullDisk(room=0)) as writer:
        writer.put("only\n")


def test_a_reader_that_goes_away_ends_decoding_quietly(tmp_path: Path) -> None:
    log = tmp_path / "long.log"
    with can.Logger(str(log)) as writer:
        for k in range(200_000):
            writer(can.Message(timestamp=k * 1e-4, arbitration_id=0x120, is_extended_id=False,
                               data=bytes(8), channel=0))
    decode = subprocess.Popen([sys.executable, "-m", "bench", "decode", "--dbc",
                               str(ROOT / "dbc" / "palexo_left.dbc"), str(log)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert decode.stdout is not None and decode.stderr is not None
    first = decode.stdout.readline()
    decode.stdout.close()  # as `| head -1` does
    error = decode.stderr.read().decode()
    assert decode.wait(timeout=60) == 141, error  # the closed-pipe code (bench.cli.main)
    assert b"Angle_AngleL1" in first and "Traceback" not in error
