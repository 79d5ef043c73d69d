"""Decoding a file in bulk gives what decoding it frame by frame gives, character for
character, and the array reader of BLF files gives python-can's frames, field for field."""

from __future__ import annotations

import io
import json
import math
import random
import struct
import subprocess
import sys
from pathlib import Path

import can
import hypothesis.strategies as st
import numpy as np
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings

from bench.cli.dbc_args import ANY, ChannelDbc, DbcMap
from bench.decode.blf_arrays import BlfArrayReader, BlfFrames
from bench.decode.bulk import FrameArrays, decode_arrays
from bench.decode.chunks import read_chunks
from bench.decode.file_decode import decode_file, why
from bench.decode.output import FrameWriter
from bench.errors import ConfigError
from hil_tests.decode.test_bulk import every_kind, random_frames


def frame_by_frame(db: object, frames: list[can.Message], fmt: str) -> str:
    """The reference: every frame through FrameWriter, one call each (live decoding's)."""
    out = io.StringIO()
    writer = FrameWriter(fmt, out)
    decoded, rejected = decode_arrays(db, FrameArrays.of(frames))
    rows: dict[int, tuple[object, ...]] = {}
    for name, block in decoded.items():
        assert block.index is not None
        for k, i in enumerate(block.index.tolist()):
            rows[i] = (db.get_message_by_name(name), block, k)  # type: ignore[attr-defined]
    for i, msg in enumerate(frames):
        if i in rows:
            spec, block, k = rows[i]
            writer.decoded(float(block.timestamps[k]), "0", spec.frame_id, spec,  # type: ignore
                           block.frame(k))  # type: ignore[attr-defined]
        else:
            assert rejected[i]
            writer.undecoded(msg.timestamp, "0", msg.arbitration_id, bytes(msg.data),
                             why(db, msg.arbitration_id, msg.dlc, len(msg.data)))
    return out.getvalue()


def with_oddities(frames: list[can.Message]) -> list[can.Message]:
    """Unknown IDs, a wrong DLC, an error frame and a remote frame among the good ones."""
    odd = [can.Message(timestamp=0.00005, arbitration_id=0x7F0, is_extended_id=False,
                       data=b"\x01\x02", channel=0),
           can.Message(timestamp=0.00015, arbitration_id=0x100, is_extended_id=False,
                       data=b"\x01", channel=0),
           can.Message(timestamp=0.00025, is_error_frame=True, channel=0),
           can.Message(timestamp=0.00035, arbitration_id=0x200, is_remote_frame=True, dlc=8,
                       channel=0)]
    for msg in frames:
        msg.channel = 0
    return odd[:2] + frames[:50] + odd[2:] + frames[50:]


@pytest.mark.parametrize("fmt", ["text", "jsonl", "csv"])
def test_bulk_file_output_equals_frame_by_frame(tmp_path: Path, fmt: str) -> None:
    db = every_kind()
    frames = with_oddities(random_frames(db, 3000, seed=7))
    log = tmp_path / "frames.blf"
    with can.Logger(str(log)) as writer:
        for msg in frames:
            writer(msg)
    frames = list(can.LogReader(str(log)))  # as python-can reads them back
    out = io.StringIO()
    dbc_map = DbcMap([ChannelDbc(ANY, None, Path("every_kind.dbc"), db)])
    assert decode_file(dbc_map, log, None, fmt, out) == {}
    assert out.getvalue() == frame_by_frame(db, frames, fmt)


def test_parquet_has_a_table_per_message_with_units_and_nulls(tmp_path: Path) -> None:
    db = every_kind()
    frames = random_frames(db, 2000, seed=3)
    log = tmp_path / "frames.blf"
    with can.Logger(str(log)) as writer:
        for msg in frames:
            writer(can.Message(timestamp=msg.timestamp, arbitration_id=msg.arbitration_id,
                               is_extended_id=msg.is_extended_id, data=msg.data, channel=0))
    dbc_map = DbcMap([ChannelDbc(ANY, "left", Path("every_kind.dbc"), db)])
    decode_file(dbc_map, log, None, "parquet", io.StringIO(), tmp_path / "tables")
    decoded, _ = decode_arrays(db, FrameArrays.of(list(can.LogReader(str(log)))))
    assert sorted(p.name for p in (tmp_path / "tables" / "left").iterdir()) == sorted(
        f"{name}.parquet" for name in decoded)
    muxed = pq.read_table(tmp_path / "tables" / "left" / "Muxed.parquet")
    block = decoded["Muxed"]
    assert muxed.column("timestamp").to_numpy().tolist() == block.timestamps.tolist()
    only_zero = muxed.column("OnlyZero").to_pylist()
    assert [v is not None for v in only_zero] == block.present["OnlyZero"].tolist()
    assert [v for v in only_zero if v is not None] == \
        block.signals["OnlyZero"][block.present["OnlyZero"]].tolist()
    fields = {f.name: f for f in muxed.schema}
    assert json.loads(fields["Flag"].metadata[b"choices"]) == {"0": "no", "1": "yes"}
    intel = pq.read_table(tmp_path / "tables" / "left" / "Intel.parquet")
    assert intel.schema.field("Scaled").metadata[b"unit"] == b""
    assert intel.column("S13").to_numpy().tolist() == decoded["Intel"].signals["S13"].tolist()


def messages() -> st.SearchStrategy[can.Message]:
    def build(kind: int, can_id: int, ext: bool, data: bytes, rx: bool, channel: int,
              step: int) -> can.Message:
        if kind == 0:
            return can.Message(timestamp=step, is_error_frame=True, channel=channel, dlc=0)
        if kind == 1:
            return can.Message(timestamp=step, arbitration_id=can_id & (0x1FFFFFFF if ext
                               else 0x7FF), is_extended_id=ext, is_remote_frame=True,
                               dlc=len(data), channel=channel, is_rx=rx)
        return can.Message(timestamp=step, arbitration_id=can_id & (0x1FFFFFFF if ext
                           else 0x7FF), is_extended_id=ext, data=data, channel=channel,
                           is_rx=rx)
    return st.builds(build, st.sampled_from([0, 1, 2, 2, 2, 2]),
                     st.integers(0, 0x1FFFFFFF), st.booleans(), st.binary(max_size=8),
                     st.booleans(), st.integers(0, 3), st.integers(0, 10**6))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(messages(), max_size=400), st.integers(0, 2**40))
def test_the_blf_array_reader_gives_python_cans_frames(tmp_path_factory: pytest.TempPathFactory,
                                                       frames: list[can.Message],
                                                       origin_ns: int) -> None:
    log = tmp_path_factory.mktemp("blf") / "random.blf"
    with can.BLFWriter(str(log)) as writer:
        writer.max_container_size = 1024  # objects cut by containers' ends, often
        for msg in frames:
            msg.timestamp = 1.7e9 + (origin_ns + msg.timestamp * 997) / 1e9
            writer.on_message_received(msg)
    expected = list(can.BLFReader(str(log)))
    with BlfArrayReader(log) as reader:
        chunks = list(reader)
    got = BlfFrames.join(chunks) if chunks else None
    assert len(expected) == (len(got) if got is not None else 0)
    for i, msg in enumerate(expected):
        assert got is not None
        assert (got.stamps[i], got.can_ids[i], got.extended[i], got.remote[i], got.error[i],
                got.rx[i], got.dlc[i], got.channel[i]) == (
            msg.timestamp, msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame,
            msg.is_error_frame, msg.is_rx, msg.dlc, msg.channel)
        assert bytes(got.payloads[i, :len(msg.data)]) == bytes(msg.data)
        assert not got.payloads[i, len(msg.data):].any()


@pytest.mark.parametrize("suffix", [".asc", ".log", ".csv", ".trc"])
def test_other_formats_come_through_python_cans_readers(tmp_path: Path, suffix: str) -> None:
    rng = random.Random(5)
    log = tmp_path / f"frames{suffix}"
    with can.Logger(str(log)) as writer:
        for i in range(500):
            writer(can.Message(timestamp=1.0 + i * 1e-3, arbitration_id=rng.randrange(0x800),
                               is_extended_id=False, data=rng.randbytes(rng.randrange(9)),
                               channel=1))
    expected = list(can.LogReader(str(log)))
    chunk = next(iter(read_chunks(log)))
    assert chunk.arrays.stamps.tolist() == [m.timestamp for m in expected]
    assert chunk.can_ids.tolist() == [m.arbitration_id for m in expected]
    assert chunk.channels.tolist() == ["" if m.channel is None else str(m.channel)
                                       for m in expected]


def test_a_float_that_is_not_finite_prints_as_frame_by_frame(tmp_path: Path) -> None:
    db = every_kind()
    spec = db.get_message_by_name("Extended")
    frames = [can.Message(timestamp=0.001 * i, arbitration_id=spec.frame_id,
                          is_extended_id=True, channel=0,
                          data=struct.pack("<f", value) + bytes(4))
              for i, value in enumerate([math.inf, -math.inf, math.nan, 1.5e-7, -0.0])]
    log = tmp_path / "floats.blf"
    with can.Logger(str(log)) as writer:
        for msg in frames:
            writer(msg)
    frames = list(can.LogReader(str(log)))
    dbc_map = DbcMap([ChannelDbc(ANY, None, Path("every_kind.dbc"), db)])
    for fmt in ("text", "jsonl", "csv"):
        out = io.StringIO()
        decode_file(dbc_map, log, None, fmt, out)
        assert out.getvalue() == frame_by_frame(db, frames, fmt), fmt
    assert np.isnan(decode_arrays(db, FrameArrays.of(frames))[0]["Extended"].signals["F32"][2])


def candump_lines() -> st.SearchStrategy[str]:
    """Lines python-can's writer gives, and the other forms candump and people write."""
    hexes = st.text("0123456789abcdefABCDEF", min_size=0, max_size=16).filter(
        lambda s: len(s) % 2 == 0)
    ident = st.one_of(st.text("0123456789ABCDEF", min_size=3, max_size=3),
                      st.text("0123456789ABCDEF", min_size=8, max_size=8).filter(
                          lambda s: int(s, 16) < 0x20000000))
    regular = st.builds(lambda t, ch, i, d, rx: f"({t:.6f}) {ch} {i}#{d}{rx}",
                        st.floats(0, 2e9), st.sampled_from(["0", "1", "can0", "vcan1", "01"]),
                        ident, hexes, st.sampled_from(["", " R", " T", " r"]))
    other = st.sampled_from([
        "(1.000000) can0 123#R", "(1.000000) can0 123#R4", "(2.500000) 0 20000080#0000000000000000",
        "(3.000000) can0 1F334455#1122 R", "(3.000000) can0 123#11 T", "", "   ",
        "(4.000000) can0 123##1AABB"])
    return st.one_of(regular, regular, regular, other)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(candump_lines(), max_size=200))
def test_the_candump_array_reader_gives_python_cans_frames(
        tmp_path_factory: pytest.TempPathFactory, lines: list[str]) -> None:
    log = tmp_path_factory.mktemp("candump") / "random.log"
    log.write_text("\n".join(lines) + "\n")
    expected = list(can.LogReader(str(log)))
    chunks = list(read_chunks(log))
    got = {name: np.concatenate([getattr(c, name) for c in chunks]) if chunks else np.zeros(0)
           for name in ("channels", "can_ids", "datalen")}
    stamps = np.concatenate([c.arrays.stamps for c in chunks]) if chunks else np.zeros(0)
    payloads = np.concatenate([c.arrays.payloads for c in chunks]) if chunks else None
    dlcs = np.concatenate([c.arrays.lengths for c in chunks]) if chunks else np.zeros(0)
    special = np.concatenate([c.arrays.special for c in chunks]) if chunks else np.zeros(0)
    assert len(stamps) == len(expected)
    for i, msg in enumerate(expected):
        assert (stamps[i], dlcs[i], special[i]) == (
            msg.timestamp, msg.dlc, msg.is_error_frame or msg.is_remote_frame)
        assert got["channels"][i] == ("" if msg.channel is None else str(msg.channel))
        assert got["can_ids"][i] == msg.arbitration_id
        assert got["datalen"][i] == len(msg.data or b"")
        assert payloads is not None
        assert bytes(payloads[i, :len(msg.data or b"")]) == bytes(msg.data or b"")


ASC_HEADERS = ["", "date Tue Dec 15 17:36:25.941 2026\nbase hex  timestamps absolute\n"
               "internal events logged\n", "base dec\n", "   1.000000 1  123  Rx   d 0\n"]


def asc_lines() -> st.SearchStrategy[str]:
    """Lines python-can's and CANoe's writers give, and what else an ASC file holds."""
    byte = st.integers(0, 255).map("{:02X}".format)
    ident = st.one_of(st.integers(0, 0x7FF).map("{:X}".format),
                      st.integers(0, 0x1FFFFFFF).map("{:X}x".format))
    regular = st.builds(
        lambda t, ch, i, rx, data, tail: f"{t:11.6f} {ch}  {i:<15} {rx:<4} d {len(data)} "
        f"{' '.join(data)}{tail}",
        st.floats(0, 2e6), st.sampled_from(["1", "2", "0", "10"]), ident,
        st.sampled_from(["Rx", "Tx"]), st.lists(byte, max_size=8),
        st.sampled_from(["", "  Length = 232000 BitCount = 119 ID = 258", " "]))
    other = st.sampled_from([
        "   0.000000 Start of measurement", "End TriggerBlock", "// a comment",
        "Begin Triggerblock Tue Dec 15 17:36:25.941 2026", "   1.000000 1  ErrorFrame",
        "   1.000000 1  123  Rx   r", "   1.000000 1  123  Rx   r 4", "", "  ",
        "   1.000000 1  123  rx   d 2 01 02", "   1.000000 1  123  Rx   d 3 01 02",
        "   1.000000 1  123  Rx   d 2 1 02", "   1.000000 1  123  Rx   d 9 01 02 03 04 05 06 07 08",
        "   1.000000 CANFD   1 Rx 123  1 0 8 8 01 02 03 04 05 06 07 08 0 0 0 0 0",
        "   2.000000 Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%", "1.5 1 0x1F Rx d 0",
        "   1.000000 1  123\x1cRx   d 1 01", ".5 1 123 Rx d 0", "1. 1 123 Rx d 0"])
    return st.one_of(regular, regular, regular, other)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(ASC_HEADERS), st.lists(asc_lines(), max_size=200))
def test_the_asc_array_reader_gives_python_cans_frames(
        tmp_path_factory: pytest.TempPathFactory, header: str, lines: list[str]) -> None:
    log = tmp_path_factory.mktemp("asc") / "random.asc"
    # closed as its writer closes it (an unclosed one is a truncated log: test_log_formats)
    log.write_text(header + "\n".join([*lines, "End TriggerBlock"]) + "\n")
    try:
        expected = list(can.LogReader(str(log)))
    except ValueError as exc:  # a hex ID in a decimal log: python-can's error, and ours
        with pytest.raises(ConfigError, match="cannot read") as raised:
            list(read_chunks(log))
        assert str(exc) in str(raised.value)
        return
    chunks = list(read_chunks(log))
    assert sum(len(c) for c in chunks) == len(expected)
    frames = [(float(c.arrays.stamps[i]), int(c.can_ids[i]), int(c.arrays.lengths[i]),
               bool(c.arrays.special[i]), c.channels[i],
               bytes(c.arrays.payloads[i, :c.datalen[i]]))
              for c in chunks for i in range(len(c))]
    assert frames == [(m.timestamp, m.arbitration_id, m.dlc,
                       m.is_error_frame or m.is_remote_frame or len(m.data) < min(m.dlc, 8),
                       "" if m.channel is None else str(m.channel), bytes(m.data or b""))
                      for m in expected]


def test_a_long_asc_log_is_read_in_bulk_as_python_can_reads_it(tmp_path: Path) -> None:
    rng = random.Random(7)
    log = tmp_path / "long.asc"
    with can.Logger(str(log)) as writer:
        for i in range(3000):
            ext = rng.random() < 0.3
            writer(can.Message(timestamp=1.0 + i * 1e-4, is_extended_id=ext,
                               arbitration_id=rng.randrange(0x20000000 if ext else 0x800),
                               data=rng.randbytes(rng.randrange(9)), channel=rng.randrange(2),
                               is_rx=rng.random() < 0.5))
    expected = list(can.LogReader(str(log)))
    (chunk,) = read_chunks(log)
    assert chunk.arrays.stamps.tolist() == [m.timestamp for m in expected]
    assert chunk.can_ids.tolist() == [m.arbitration_id for m in expected]
    assert chunk.channels.tolist() == [str(m.channel) for m in expected]
    assert [bytes(chunk.arrays.payloads[i, :n]) for i, n in enumerate(chunk.datalen)] == [
        bytes(m.data) for m in expected]


def test_a_text_line_with_fewer_bytes_than_its_dlc_is_not_decoded(tmp_path: Path) -> None:
    """python-can gives such a frame its DLC and the bytes the line has; cantools refuses to
    decode short data, and so does the bulk decoder (no zero bytes made up)."""
    db = every_kind()
    spec = db.get_message_by_name("Intel")
    log = tmp_path / "short.asc"
    log.write_text("base hex  timestamps absolute\ninternal events logged\n"
                   f"   1.000000 1  {spec.frame_id:X}  Rx   d 8 01 02 03 04 05 06 07 08\n"
                   f"   1.000100 1  {spec.frame_id:X}  Rx   d 8 01 02 03\n")
    frames = list(can.LogReader(str(log)))
    assert [len(m.data) for m in frames] == [8, 3] and [m.dlc for m in frames] == [8, 8]
    dbc_map = DbcMap([ChannelDbc(ANY, None, Path("every_kind.dbc"), db)])
    for fmt in ("text", "jsonl", "csv"):
        out = io.StringIO()
        decode_file(dbc_map, log, None, fmt, out)
        assert out.getvalue() == frame_by_frame(db, frames, fmt), fmt
        assert "undecodable Intel (DLC 8, 3 data bytes)" in out.getvalue(), fmt


def test_a_channel_name_cannot_put_tables_outside_the_directory(tmp_path: Path) -> None:
    db = every_kind()
    log = tmp_path / "frames.log"
    log.write_text("(1.000000) .. 100#0102030405060708\n"
                   "(1.000100) a/../../b 100#0102030405060708\n")
    dbc_map = DbcMap([ChannelDbc(ANY, None, Path("every_kind.dbc"), db)])
    decode_file(dbc_map, log, None, "parquet", io.StringIO(), tmp_path / "tables")
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.parquet"))
    assert written == ["tables/_/Intel.parquet", "tables/a_.._.._b/Intel.parquet"]


@pytest.mark.parametrize(("args", "needle"), [
    (["--format", "parquet"], "give --output DIR"),
    (["--output", "tables"], "--output is for --format parquet"),
    (["--format", "parquet", "--output", "frames.blf"], "a directory for the Parquet tables"),
])
def test_parquet_mistakes_are_one_line(tmp_path: Path, args: list[str], needle: str) -> None:
    log = tmp_path / "frames.blf"
    with can.Logger(str(log)) as writer:
        writer(can.Message(timestamp=1.0, arbitration_id=0x100, data=bytes(8), channel=0))
    dbc = Path(__file__).resolve().parents[2] / "dbc" / "demo.dbc"
    done = subprocess.run([sys.executable, "-m", "bench", "decode", "--dbc", str(dbc), *args,
                           str(log)], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and needle in done.stderr, done.stderr


def test_a_candump_log_with_a_run_of_blank_lines_keeps_its_channels(tmp_path: Path) -> None:
    """Halving around unusual lines leaves blocks of nothing but blank lines: they add no
    frame, and every other frame keeps its channel (python-can's reader is the reference)."""
    regular = [f"({i / 1000:.6f}) can{i % 2} {0x100 + i:03X}#0102 R" for i in range(150)]
    log = tmp_path / "blanks.log"
    log.write_text("\n".join(regular[:100] + [""] * 70 + ["(9.000000) can0 123#R"]
                             + regular[100:]) + "\n")
    expected = list(can.LogReader(str(log)))
    (chunk,) = read_chunks(log)
    assert chunk.channels.tolist() == [str(m.channel) for m in expected]
    assert chunk.arrays.stamps.tolist() == [m.timestamp for m in expected]
    assert len(expected) == 151


@pytest.mark.parametrize("fmt", ["text", "jsonl"])
def test_a_unit_beyond_ascii_prints_as_frame_by_frame(tmp_path: Path, fmt: str) -> None:
    # the chunk's text is put together at once for ASCII; "°C" takes the line-at-a-time path
    # in text (JSON writes it as an ASCII escape)
    db = every_kind()
    db.messages[0].signals[2].unit = "°C"
    frames = random_frames(db, 500, seed=3)
    log = tmp_path / "frames.blf"
    with can.Logger(str(log)) as writer:
        for msg in frames:
            writer(msg)
    frames = list(can.LogReader(str(log)))
    out = io.StringIO()
    dbc_map = DbcMap([ChannelDbc(ANY, None, Path("every_kind.dbc"), db)])
    assert decode_file(dbc_map, log, None, fmt, out) == {}
    assert ("°C" if fmt == "text" else "\\u00b0C") in out.getvalue()
    assert out.getvalue() == frame_by_frame(db, frames, fmt)
