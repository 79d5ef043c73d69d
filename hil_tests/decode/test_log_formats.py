"""What each python-can log format keeps of a frame, pinned (docs/logs.md): the bench's logs
are BLF unless a user asks otherwise, and its tools read any of these."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

FRAMES = [
    can.Message(timestamp=0.000123456, arbitration_id=0x123, is_extended_id=False,
                data=b"\x01\x02\x03", channel=1),
    can.Message(timestamp=0.5, arbitration_id=0x1ABCDEF0, is_extended_id=True, data=bytes(8),
                channel=0, is_rx=False),
    can.Message(timestamp=1.0, is_error_frame=True, channel=0),
    can.Message(timestamp=1.25, arbitration_id=0x10, is_extended_id=False,
                is_remote_frame=True, dlc=4, channel=0),
]


def round_trip(tmp_path: Path, suffix: str) -> list[can.Message]:
    path = tmp_path / f"log{suffix}"
    writer = can.Logger(str(path))
    for msg in FRAMES:
        writer(msg)
    writer.stop()
    with can.LogReader(str(path)) as reader:
        return list(reader)


def test_blf_keeps_every_field(tmp_path: Path) -> None:
    back = round_trip(tmp_path, ".blf")
    for a, b in zip(FRAMES, back, strict=True):
        assert b.timestamp == pytest.approx(a.timestamp, abs=1e-9)  # nanoseconds
        assert (b.arbitration_id, b.is_extended_id, bytes(b.data), b.channel, b.dlc,
                b.is_error_frame, b.is_remote_frame, b.is_rx) == (
            a.arbitration_id, a.is_extended_id, bytes(a.data), a.channel, a.dlc,
            a.is_error_frame, a.is_remote_frame, a.is_rx)


def test_asc_counts_time_from_its_first_frame_in_microseconds(tmp_path: Path) -> None:
    back = round_trip(tmp_path, ".asc")
    assert [m.channel for m in back] == [1, 0, 0, 0]
    assert back[0].timestamp == 0.0
    assert back[1].timestamp == pytest.approx(0.5 - 0.000123, abs=1e-6)


def test_candump_names_channels_and_drops_remote_dlc(tmp_path: Path) -> None:
    back = round_trip(tmp_path, ".log")
    assert back[0].timestamp == pytest.approx(0.000123, abs=1e-9)  # microseconds
    assert back[0].channel == "can1" and back[2].channel is None
    assert back[3].is_remote_frame and back[3].dlc == 0


def test_csv_has_no_channel_and_no_direction(tmp_path: Path) -> None:
    back = round_trip(tmp_path, ".csv")
    assert {m.channel for m in back} == {None}
    assert back[1].is_rx  # it was a transmitted frame


def test_trc_drops_error_and_remote_frames(tmp_path: Path) -> None:
    back = round_trip(tmp_path, ".trc")
    assert len(back) == 2 and [m.channel for m in back] == [2, 1]


def test_blf_keeps_its_start_only_to_the_millisecond(tmp_path: Path) -> None:
    """python-can stores a BLF's start time to the millisecond: a log whose first frame is
    at 4.17 ms reads back 4 ms early; intervals stay exact (the kernel's own logs start
    within the first millisecond of bus time, so they read back exactly)."""
    path = tmp_path / "late.blf"
    writer = can.Logger(str(path))
    for t in (0.0041703, 0.5041703):
        writer(can.Message(timestamp=t, arbitration_id=1, is_extended_id=False, channel=0))
    writer.stop()
    with can.LogReader(str(path)) as reader:
        back = [m.timestamp for m in reader]
    assert back == pytest.approx([0.0001703, 0.5001703], abs=1e-9)


def logged(tmp_path: Path, suffix: str, count: int = 200) -> Path:
    path = tmp_path / f"full{suffix}"
    with can.Logger(str(path)) as writer:
        for i in range(count):
            writer(can.Message(timestamp=i / 100, arbitration_id=0x100, is_extended_id=False,
                               data=bytes([i % 256] * 8), channel=0))
    return path


@pytest.mark.parametrize("suffix", [".log", ".asc", ".csv", ".trc"])
@pytest.mark.parametrize("reader", ["read_frames", "read_chunks"])
def test_a_text_log_cut_mid_line_is_one_error_saying_how_much_is_readable(
        tmp_path: Path, suffix: str, reader: str) -> None:
    """Before, an ASC log cut mid-record decoded its first half with exit 0 and no word, and
    a candump log cut mid-line decoded nothing: now each says it is truncated, as a BLF."""
    from bench.decode.chunks import read_chunks
    from bench.decode.logs import read_frames
    from bench.errors import ConfigError

    full = logged(tmp_path, suffix)
    text = full.read_bytes()
    end = text.index(b"\n", len(text) // 2) + 1  # the end of a line half-way
    cut = tmp_path / f"cut{suffix}"
    cut.write_bytes(text[:end + 4])  # 4 bytes into the next line
    whole_lines = text[:end].count(b"\n")
    before = tmp_path / f"before{suffix}"
    before.write_bytes(text[:end])
    with can.LogReader(str(before)) as frames:
        readable = len(list(frames))
    read = {"read_frames": read_frames,
            "read_chunks": lambda p: list(read_chunks(p))}[reader]
    assert read(full)  # the whole log reads
    with pytest.raises(ConfigError) as raised:
        read(cut)
    assert str(raised.value) == (
        f"{cut} is truncated: its last line (line {whole_lines + 1}) is cut short; "
        f"{whole_lines} whole lines, {readable} frames readable")
    assert 0 < readable < 200


def test_an_asc_log_whose_trigger_block_never_ends_is_truncated(tmp_path: Path) -> None:
    from bench.decode.chunks import read_chunks
    from bench.errors import ConfigError

    full = logged(tmp_path, ".asc")
    lines = full.read_text().splitlines(keepends=True)
    assert lines[-1].strip() == "End TriggerBlock"
    cut = tmp_path / "cut.asc"
    cut.write_text("".join(lines[:-50]))  # at a line's end: the last 49 frames and the End
    with pytest.raises(ConfigError, match=r"does not end with 'End TriggerBlock'.* 151 frames "
                                          r"readable"):
        list(read_chunks(cut))
