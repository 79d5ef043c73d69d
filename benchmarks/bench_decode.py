"""File decoding speed: the numpy bulk decoder against cantools' decode_message, same frames.

    python benchmarks/bench_decode.py [--frames 200000]

Prints frames per second for the decode step of both (LogReader parsing not included) and the
ratio, on a random log over the messages of dbc/palexo_left.dbc.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from pathlib import Path

import can
import cantools

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from bench.decode.bulk import decode_log, decode_message  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    db = cantools.database.load_file(ROOT / "dbc" / "palexo_left.dbc", strict=True)
    rng = random.Random(1)
    specs = db.messages
    frames = []
    for i in range(args.frames):
        spec = rng.choice(specs)
        frames.append(can.Message(timestamp=i * 1e-4, arbitration_id=spec.frame_id,
                                  is_extended_id=False, data=rng.randbytes(spec.length)))
    by_id: dict[int, list[can.Message]] = {}
    for msg in frames:
        by_id.setdefault(msg.arbitration_id, []).append(msg)
    arrays = {}
    for can_id, group in by_id.items():
        payloads = np.zeros((len(group), 8), dtype=np.uint8)
        for i, msg in enumerate(group):
            payloads[i, : msg.dlc] = np.frombuffer(bytes(msg.data), dtype=np.uint8)
        arrays[can_id] = (db.get_message_by_frame_id(can_id),
                          np.array([m.timestamp for m in group]), payloads)
    bulk, reference, step = [], [], []
    for _ in range(args.repeat):
        start = time.perf_counter()
        for spec, stamps, payloads in arrays.values():
            decode_message(spec, stamps, payloads)
        step.append(args.frames / (time.perf_counter() - start))
        start = time.perf_counter()
        decode_log(db, frames)
        bulk.append(args.frames / (time.perf_counter() - start))
        start = time.perf_counter()
        for msg in frames:
            db.decode_message(msg.arbitration_id, msg.data, decode_choices=False)
        reference.append(args.frames / (time.perf_counter() - start))
    b, r, s = statistics.median(bulk), statistics.median(reference), statistics.median(step)
    print(f"decode step on grouped arrays: {s:,.0f} frames/s ({s / r:.0f}x cantools)")
    print(f"grouping can.Message objects + decode: {b:,.0f} frames/s ({b / r:.1f}x cantools)")
    print(f"cantools decode_message: {r:,.0f} frames/s ({args.frames} frames, median of "
          f"{args.repeat})")
    commands(frames, args.repeat)
    return 0


def commands(frames: list[can.Message], repeat: int) -> None:
    """The two commands on the same candump log, each a whole process (start-up included):
    ``hil-bench decode --dbc DBC LOG`` (reads the file, decodes in bulk, prints text) against
    ``cantools decode DBC < LOG`` (reads stdin, decodes and prints frame by frame)."""
    import subprocess
    import tempfile

    dbc = ROOT / "dbc" / "palexo_left.dbc"
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "frames.log"
        writer = can.Logger(str(log))
        for msg in frames:
            writer(can.Message(timestamp=msg.timestamp, arbitration_id=msg.arbitration_id,
                               is_extended_id=False, data=msg.data, channel="can0"))
        writer.stop()
        ours, theirs = [], []
        for _ in range(repeat):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "bench", "decode", "--dbc", str(dbc),
                            str(log)], check=True, stdout=subprocess.DEVNULL)
            ours.append(len(frames) / (time.perf_counter() - start))
            start = time.perf_counter()
            with open(log) as stdin:
                subprocess.run([sys.executable, "-m", "cantools", "decode", "--single-line",
                                str(dbc)], check=True, stdin=stdin, stdout=subprocess.DEVNULL)
            theirs.append(len(frames) / (time.perf_counter() - start))
    o, t = statistics.median(ours), statistics.median(theirs)
    print(f"hil-bench decode (command, candump log, text out): {o:,.0f} frames/s "
          f"({o / t:.1f}x the cantools decode command)")
    print(f"cantools decode --single-line (command, same log): {t:,.0f} frames/s")


if __name__ == "__main__":
    raise SystemExit(main())
