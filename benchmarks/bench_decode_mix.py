"""Whole-process ``hil-bench decode`` on logs where half the frames are unknown to the DBC:
time per frame at growing sizes, against logs of the same size whose frames are all known.

    python benchmarks/bench_decode_mix.py [--sizes 20000,40000,80000] [--repeat 3]

Linear decoding gives the same microseconds per frame at every size, whatever the mix; before
the fix, frames the DBC did not know were found with ``list.index`` (quadratic).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import can
import cantools

ROOT = Path(__file__).resolve().parents[1]
DBC = ROOT / "dbc" / "palexo_left.dbc"


def write_log(path: Path, frames: int, unknown_share: float) -> None:
    specs = cantools.database.load_file(DBC).messages
    with can.Logger(str(path)) as log:
        for i in range(frames):
            unknown = (i % 100) < unknown_share * 100
            spec = specs[i % len(specs)]
            log(can.Message(timestamp=i * 1e-4, arbitration_id=0x7F0 if unknown else
                            spec.frame_id, is_extended_id=False,
                            data=bytes(8 if unknown else spec.length), channel=0))


def seconds(log: Path, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "bench", "decode", "--dbc", f"0={DBC}",
                        str(log)], check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="20000,40000,80000")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"{'frames':>8} {'half unknown s':>15} {'us/frame':>9} {'all known s':>12} "
          f"{'us/frame':>9} {'ratio':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for size in (int(s) for s in args.sizes.split(",")):
            mixed, known = Path(tmp) / f"mixed{size}.blf", Path(tmp) / f"known{size}.blf"
            write_log(mixed, size, 0.5)
            write_log(known, size, 0.0)
            a, b = seconds(mixed, args.repeat), seconds(known, args.repeat)
            print(f"{size:>8} {a:>15.2f} {1e6 * a / size:>9.1f} {b:>12.2f} "
                  f"{1e6 * b / size:>9.1f} {a / b:>6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
