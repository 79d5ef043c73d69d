"""End-to-end protection and the frame-content checker, with hand-made bad frames."""

from __future__ import annotations

import can
import pytest
from cantools.database import Database, Message, Signal

from bench.contract.e2e import crc8_sae_j1850, frame_checksum, protect, valid_checksum
from bench.host.checker import FrameChecker


def status_db() -> Database:
    return Database(messages=[Message(
        frame_id=0x120, name="MotorStatus", length=4, cycle_time=10, senders=["motor"],
        signals=[
            Signal("Speed", start=0, length=8, minimum=0, maximum=100, unit="rpm"),
            Signal("AliveCounter", start=8, length=4),
            Signal("Spare", start=12, length=12),
            Signal("Checksum", start=24, length=8),
        ],
    )])


def test_crc8_sae_j1850_check_value() -> None:
    assert crc8_sae_j1850(b"123456789") == 0x4B  # the catalogue's check value
    assert crc8_sae_j1850(b"") == 0x00


def test_protected_frames_verify_and_fail_on_another_id() -> None:
    spec = status_db().messages[0]
    payload = protect(spec, {"Speed": 42, "Spare": 0}, counter=17)
    assert payload[1] & 0x0F == 1 and valid_checksum(spec, payload)
    assert payload[3] != frame_checksum(0x121, payload, 3)  # replayed on 0x121: fails


def frame(t_ms: float, data: bytes, can_id: int = 0x120) -> can.Message:
    return can.Message(timestamp=t_ms / 1000, arbitration_id=can_id, is_extended_id=False,
                       data=data)


def test_each_kind_of_bad_frame_is_reported_once() -> None:
    db = status_db()
    spec = db.messages[0]
    good = [frame(10 * k, protect(spec, {"Speed": 10, "Spare": 0}, k)) for k in range(4)]
    out_of_range = bytearray(protect(spec, {"Speed": 10, "Spare": 0}, 4))
    out_of_range[0] = 150
    out_of_range[3] = frame_checksum(0x120, bytes(out_of_range), 3)
    wrong_crc = bytearray(protect(spec, {"Speed": 10, "Spare": 0}, 5))
    wrong_crc[3] ^= 0xFF
    frames = [
        *good,                                                            # t = 0..30 ms, clean
        frame(40, bytes(out_of_range)),                                   # range
        frame(50, bytes(wrong_crc)),                                      # crc
        frame(55, b"\x01\x02\x03\x04", can_id=0x555),                     # unknown
        frame(60, protect(spec, {"Speed": 10, "Spare": 0}, 7)),           # counter 5 -> 7
        frame(70, protect(spec, {"Speed": 10, "Spare": 0}, 8)[:3]),       # dlc (short)
        frame(85, protect(spec, {"Speed": 10, "Spare": 0}, 8)),           # period (15 ms)
    ]
    checker = FrameChecker(db)
    for msg in frames:
        checker.on_message_received(msg)
    report = checker.report
    assert report.frames == len(frames)
    assert dict(report.counts["MotorStatus"]) == {
        "range": 1, "crc": 1, "counter": 1, "dlc": 1, "period": 1}
    assert dict(report.counts["0x555"]) == {"unknown": 1}
    assert not report.passed
    kinds = [(v.kind, round(v.timestamp * 1000)) for v in report.examples]
    assert kinds == [("range", 40), ("crc", 50), ("unknown", 55), ("counter", 60), ("dlc", 70),
                     ("period", 85)]
    assert report.examples[0].data == bytes(out_of_range)


def test_a_clean_stream_passes() -> None:
    db = status_db()
    spec = db.messages[0]
    checker = FrameChecker(db)
    for k in range(40):
        checker.on_message_received(frame(10 * k + (0.5 if k % 2 else 0),
                                          protect(spec, {"Speed": k, "Spare": 0}, k)))
    assert checker.report.passed and checker.report.frames == 40


@pytest.mark.parametrize("bad", [b"\x00" * 3, b"\x00" * 5])
def test_wrong_length_does_not_stop_checking(bad: bytes) -> None:
    db = status_db()
    spec = db.messages[0]
    checker = FrameChecker(db)
    checker.on_message_received(frame(0, bad))
    checker.on_message_received(frame(10, protect(spec, {"Speed": 1, "Spare": 0}, 0)))
    assert checker.report.total("dlc") == 1 and checker.report.frames == 2


def test_a_frozen_alive_counter_and_an_early_frame_are_each_a_violation() -> None:
    """A counter that repeats (a node that stopped computing but still sends) and a frame that
    comes too early (the period check looks at both sides) are reported, the on-time ones not."""
    db = status_db()
    spec = db.messages[0]
    frames = [frame(0, protect(spec, {"Speed": 1, "Spare": 0}, 0)),
              frame(10, protect(spec, {"Speed": 1, "Spare": 0}, 1)),
              frame(20, protect(spec, {"Speed": 1, "Spare": 0}, 1)),   # frozen: 1 -> 1
              frame(23, protect(spec, {"Speed": 1, "Spare": 0}, 2)),   # early: 3 ms of 10
              frame(33, protect(spec, {"Speed": 1, "Spare": 0}, 3))]
    checker = FrameChecker(db)
    for msg in frames:
        checker.on_message_received(msg)
    assert dict(checker.report.counts["MotorStatus"]) == {"counter": 1, "period": 1}
    assert [(v.kind, round(v.timestamp * 1000)) for v in checker.report.examples] == [
        ("counter", 20), ("period", 23)]


def test_examples_are_kept_for_the_first_three_of_a_kind_and_every_one_is_counted() -> None:
    db = status_db()
    spec = db.messages[0]
    checker = FrameChecker(db)
    for k in range(6):
        bad = bytearray(protect(spec, {"Speed": 10, "Spare": 0}, k))
        bad[3] ^= 0xFF  # a wrong checksum, six times
        checker.on_message_received(frame(10 * k, bytes(bad)))
    assert checker.report.counts["MotorStatus"]["crc"] == 6
    assert [round(v.timestamp * 1000) for v in checker.report.examples] == [0, 10, 20]


def test_error_and_remote_frames_are_not_held_to_the_dbc() -> None:
    checker = FrameChecker(status_db())
    checker.on_message_received(can.Message(timestamp=0.0, is_error_frame=True))
    checker.on_message_received(can.Message(timestamp=0.01, arbitration_id=0x120,
                                            is_extended_id=False, is_remote_frame=True, dlc=4))
    assert checker.report.frames == 0 and checker.report.passed


def test_a_range_is_the_physical_one_and_its_limits_are_inside_it() -> None:
    """A scaled signal is held to its physical minimum and maximum (raw 100 at 0.5 is 50.0, its
    maximum: in range; raw 101, 50.5, is not)."""
    from cantools.database.conversion import BaseConversion

    db = Database(messages=[Message(
        frame_id=0x130, name="Scaled", length=2, cycle_time=10, senders=["s"],
        signals=[Signal("Half", start=0, length=8, minimum=0, maximum=50,
                        conversion=BaseConversion.factory(scale=0.5, offset=0)),
                 Signal("Spare", start=8, length=8)])])
    checker = FrameChecker(db)
    checker.on_message_received(frame(0, bytes([100, 0]), can_id=0x130))
    checker.on_message_received(frame(10, bytes([0, 0]), can_id=0x130))  # its minimum
    assert checker.report.passed
    checker.on_message_received(frame(20, bytes([101, 0]), can_id=0x130))
    assert dict(checker.report.counts["Scaled"]) == {"range": 1}
    assert checker.report.examples[0].detail == "Half = 50.5 outside 0..50"


def test_a_gap_exactly_at_the_tolerance_is_not_a_period_violation() -> None:
    """Off by more than the tolerance is a violation; exactly at it is not (values exact in
    binary: a 250 ms cycle, a tolerance of half of it, gaps of 375 and 376 ms)."""
    db = Database(messages=[Message(frame_id=0x140, name="Slow", length=1, cycle_time=250,
                                    senders=["s"], signals=[Signal("V", start=0, length=8)])])
    checker = FrameChecker(db, period_tolerance=0.5)
    for t_ms in (0, 375, 751):
        checker.on_message_received(frame(t_ms, b"\x00", can_id=0x140))
    assert dict(checker.report.counts["Slow"]) == {"period": 1}
    assert round(checker.report.examples[0].timestamp * 1000) == 751
