"""Recorder throughput: samples per second through the bench's columnar recorder (frames
buffered, decoded in bulk, one ``send_columns`` per signal per block) against logging the same
samples one ``rr.log`` call each, in one run, both to a file. Then a PALExo scenario with
recording on and off.

    python benchmarks/bench_record.py --frames 100000 --repeat 3
"""

from __future__ import annotations

import argparse
import random
import statistics
import tempfile
import time
from pathlib import Path

import can
import rerun as rr

from bench.decode.bulk import decode_message
from bench.record.recorder import BusRecorder
from bench.record.spec import RecordSpec
from bench.systems.palexo import scenarios as palexo
from bench.systems.request import RunRequest
from firmware_emulators.firmware.palexo.network import LINES, database

LINE = LINES["L"]


def frames(count: int) -> list[can.Message]:
    """``count`` frames of the left line's cyclic messages, 4 ms apart per message."""
    db = database(LINE)
    specs = [m for m in db.messages if m.cycle_time]
    rng = random.Random(1)
    out = []
    for i in range(count):
        spec = specs[i % len(specs)]
        out.append(can.Message(timestamp=(i // len(specs)) * 0.004, channel=LINE,
                               arbitration_id=spec.frame_id, is_extended_id=False,
                               data=bytes(rng.randrange(256) for _ in range(spec.length))))
    return out


def columnar(messages: list[can.Message], path: Path) -> tuple[float, int]:
    rec = rr.RecordingStream("bench-columnar")
    rec.save(str(path))
    recorder = BusRecorder(rec, {LINE: database(LINE)})
    started = time.perf_counter()
    for msg in messages:
        recorder.on_message_received(msg)
    recorder.flush(final=True)
    rec.flush()
    elapsed = time.perf_counter() - started
    rec.disconnect()
    return elapsed, recorder.samples_sent


def per_sample(messages: list[can.Message], path: Path) -> tuple[float, int]:
    """The same samples, each its own ``rr.log`` (decoding with the same bulk decoder, outside
    the clock, so only the logging differs)."""
    db = database(LINE)
    by_id = {m.frame_id: m for m in db.messages}
    import numpy as np

    decoded = []
    for frame_id, spec in by_id.items():
        rows = [m for m in messages if m.arbitration_id == frame_id]
        if not rows:
            continue
        data = np.frombuffer(b"".join(bytes(m.data).ljust(8, b"\0") for m in rows),
                             dtype=np.uint8).reshape(-1, 8)
        result = decode_message(spec, np.array([m.timestamp for m in rows]), data)
        for name, values in result.signals.items():
            decoded.append((f"/can/{LINE}/{spec.name}/{name}", result.timestamps,
                            values.astype(float)))
    rec = rr.RecordingStream("bench-per-sample")
    rec.save(str(path))
    samples = 0
    started = time.perf_counter()
    for entity, stamps, values in decoded:
        for t, v in zip(stamps.tolist(), values.tolist(), strict=True):
            rec.set_time("bus_time", duration=t)
            rec.log(entity, rr.Scalars(v))
            samples += 1
    rec.flush()
    elapsed = time.perf_counter() - started
    rec.disconnect()
    return elapsed, samples


def scenario(record: bool) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        spec = RecordSpec(Path(tmp) / "run.rrd") if record else None
        verdict = palexo.friction(RunRequest(Path(tmp), 6.0, record=spec), "identified")
        return verdict.bus_s / verdict.wall_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-scenario", action="store_true")
    args = parser.parse_args()
    messages = frames(args.frames)
    rates: dict[str, list[float]] = {"columnar": [], "per-sample rr.log": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            elapsed, samples = columnar(messages, Path(tmp) / f"c{k}.rrd")
            rates["columnar"].append(samples / elapsed)
            small = messages[: max(1, args.frames // 10)]  # per-sample is slow: a tenth
            elapsed, count = per_sample(small, Path(tmp) / f"p{k}.rrd")
            rates["per-sample rr.log"].append(count / elapsed)
    col, per = (statistics.median(v) for v in rates.values())
    print(f"columnar recorder (decode + send_columns): {col / 1e6:6.2f} M samples/s")
    print(f"per-sample rr.log                        : {per / 1e6:6.3f} M samples/s")
    print(f"ratio: {col / per:.0f}x (median of {args.repeat}, {args.frames} frames)")
    if not args.no_scenario:
        off = statistics.median(scenario(False) for _ in range(args.repeat))
        on = statistics.median(scenario(True) for _ in range(args.repeat))
        print(f"palexo-friction 6 s, whole run incl. start-up: {off:.3f}x real time without "
              f"recording, {on:.3f}x with: {100 * (off / on - 1):+.1f} % wall time")


if __name__ == "__main__":
    main()
