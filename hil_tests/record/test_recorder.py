"""The recorder without processes: frames in, rows and bus statistics out, exactly."""

from __future__ import annotations

from pathlib import Path

import can
import rerun as rr

from bench.record.readback import chunks, rows_per_entity
from bench.record.recorder import BusRecorder
from firmware_emulators.firmware.palexo.network import LINES, database
from hil_tests.reference_wire import INTERMISSION as INTERMISSION_BITS
from hil_tests.reference_wire import reference_frame_bits as frame_bits

LINE = LINES["L"]


def values(path: Path, entity: str) -> list[float]:
    out: list[float] = []
    for chunk in chunks(path):
        if str(chunk.entity_path) == entity:
            out += chunk.to_record_batch().column("Scalars:scalars").flatten().to_pylist()
    return out


def test_rows_stats_and_bad_frames(tmp_path: Path) -> None:
    db = database(LINE)
    angle = db.get_message_by_name("Angle_AngleL1")
    path = tmp_path / "r.rrd"
    rec = rr.RecordingStream("test-recorder")
    rec.save(str(path))
    recorder = BusRecorder(rec, {LINE: db})
    sent = []
    for k in range(50):  # 50 frames, 4 ms apart: buckets 0 (25 frames) and 1 (25 frames)
        data = angle.encode({"Angle": k * 0.5, "Status": 0, "AliveCounter": k % 16,
                             "Checksum": 0})
        msg = can.Message(timestamp=0.002 + 0.004 * k, arbitration_id=angle.frame_id,
                          is_extended_id=False, data=data, channel=LINE)
        sent.append(msg)
        recorder.on_message_received(msg)
        if k == 30:
            recorder.flush()  # a block boundary inside bucket 1
    recorder.on_message_received(can.Message(timestamp=0.15, is_error_frame=True,
                                             channel=LINE))
    recorder.on_message_received(can.Message(timestamp=0.16, arbitration_id=0x7AB,
                                             is_extended_id=False, data=b"\x01", channel=LINE))
    recorder.on_message_received(can.Message(timestamp=0.17, arbitration_id=angle.frame_id,
                                             is_extended_id=False, data=b"\x01", channel=LINE))
    recorder.flush(final=True)
    rec.disconnect()
    rows = rows_per_entity(path)
    assert rows[f"/can/{LINE}/Angle_AngleL1/Angle"] == 50
    assert values(path, f"/can/{LINE}/Angle_AngleL1/Angle") == [k * 0.5 for k in range(50)]
    assert recorder.unknown == 1 and recorder.malformed == 1
    assert rows[f"/can/{LINE}/stats/load_percent"] == 2
    first = sum(frame_bits(m) + INTERMISSION_BITS for m in sent[:25])
    load = values(path, f"/can/{LINE}/stats/load_percent")
    assert abs(load[0] - 100 * first / 1e6 / 0.1) < 1e-9
    assert values(path, f"/can/{LINE}/stats/error_frames") == [0.0, 1.0]
    assert values(path, f"/can/{LINE}/stats/frames_per_s") == [250.0, 270.0]


def test_a_failing_flush_is_reported_not_lost(tmp_path: Path) -> None:
    """The session's flushing thread fails (a flush that raises stands in for a full disk):
    detaching raises one error saying so instead of the thread dying unseen."""
    import threading

    import pytest

    from bench.errors import BenchError
    from bench.record.session import RecordingSession

    session = RecordingSession(tmp_path / "r.rrd", {LINE: database(LINE)}, {})

    def broken(final: bool = False) -> None:
        raise RuntimeError("disk full")

    session.recorder.flush = broken  # type: ignore[method-assign]
    thread = threading.Thread(target=session._flush_often)  # as attach starts it
    thread.start()
    thread.join(timeout=5)  # the first flush, after FLUSH_S, raises and ends the loop
    assert not thread.is_alive() and isinstance(session.error, RuntimeError)
    with pytest.raises(BenchError, match="the recorder stopped: disk full"):
        session.detach()
    session.rec.disconnect()
