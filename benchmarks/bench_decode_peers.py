"""``hil-bench decode`` against its peers, whole processes doing the same job end to end.

    python benchmarks/bench_decode_peers.py --sizes 100000,1000000 --repeat 3
    python benchmarks/bench_decode_peers.py --sizes 10000000 --repeat 1 --jobs "BLF -> JSON,candump"

The same random log of ``dbc/palexo_left.dbc`` messages, as BLF, candump text and ASC:

* BLF -> JSON lines: ``hil-bench decode --format jsonl`` against a 10-line script (python-can's
  ``LogReader``, cantools' ``decode_message``, ``json.dumps``), written to a file;
* candump -> text: ``hil-bench decode`` against ``cantools decode --single-line``;
* ASC -> JSON lines: the same JSON-lines peer, reading the ASC file with python-can;
* BLF -> Parquet (one table per message): ``hil-bench decode --format parquet``, against the
  JSON-lines peer (the job a user does to get the values into pandas).

Each job's wall time is a median of ``--repeat`` runs taken in turns with its peer; the ratio
is peer / bench (above 1: the bench is faster).
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import can
import cantools

ROOT = Path(__file__).resolve().parents[1]
DBC = ROOT / "dbc" / "palexo_left.dbc"
PEER_JSONL = """
import json, sys, can, cantools
db = cantools.database.load_file(sys.argv[1])
with open(sys.argv[3], "w") as out:
    for msg in can.LogReader(sys.argv[2]):
        spec = db.get_message_by_frame_id(msg.arbitration_id)
        values = spec.decode(msg.data, decode_choices=False)
        out.write(json.dumps({"timestamp": msg.timestamp, "message": spec.name,
                              "signals": values}) + "\\n")
"""


def write_logs(directory: Path, frames: int) -> dict[str, Path]:
    """The same random frames as BLF, candump text and ASC, by suffix."""
    specs = cantools.database.load_file(DBC).messages
    rng = random.Random(frames)
    logs = {suffix: directory / f"log{frames}.{suffix}" for suffix in ("blf", "log", "asc")}
    writers = [can.Logger(str(path)) for path in logs.values()]
    for i in range(frames):
        spec = rng.choice(specs)
        msg = can.Message(timestamp=1.0 + i * 1e-4, arbitration_id=spec.frame_id,
                          is_extended_id=False, data=rng.randbytes(spec.length), channel=0)
        for writer in writers:
            writer(msg)
    for writer in writers:
        writer.stop()
    return logs


PEAKS_MIB: list[float] = []  # each process's peak resident memory, in the order they ran


def wall(argv: list[str], stdout: Path | None = None) -> float:
    started = time.perf_counter()
    with (stdout.open("w") if stdout else open("/dev/null", "w")) as out:
        child = subprocess.Popen(argv, stdout=out, cwd=ROOT)
        _, status, usage = os.wait4(child.pid, 0)
        child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        raise subprocess.CalledProcessError(child.returncode, argv)
    PEAKS_MIB.append(usage.ru_maxrss / 1024)
    return time.perf_counter() - started


def job_pairs(bench: list[str], cantools_cli: str, logs: dict[str, Path],
              work: Path) -> dict[str, tuple[Callable[[], float], Callable[[], float]]]:
    """Each job: (the bench's command, its peer's), each returning its wall time."""
    out = work / "out.txt"
    blf, candump, asc = logs["blf"], logs["log"], logs["asc"]
    peer_jsonl = [sys.executable, "-c", PEER_JSONL, str(DBC), str(blf), str(out)]
    peer_asc = [sys.executable, "-c", PEER_JSONL, str(DBC), str(asc), str(out)]
    return {
        "BLF -> JSON lines": (lambda: wall([*bench, "--format", "jsonl", str(blf)], out),
                              lambda: wall(peer_jsonl)),
        "candump -> text": (lambda: wall([*bench, str(candump)], out),
                            lambda: _cantools(cantools_cli, candump, out)),
        "ASC -> JSON lines": (lambda: wall([*bench, "--format", "jsonl", str(asc)], out),
                              lambda: wall(peer_asc)),
        "BLF -> Parquet (peer: JSON lines)": (
            lambda: wall([*bench, "--format", "parquet", "--output", str(work / "tables"),
                          str(blf)]),
            lambda: wall(peer_jsonl)),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="100000")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--jobs", help="only the jobs whose names contain one of these words "
                        "(comma-separated, e.g. 'JSON,candump'); all by default")
    args = parser.parse_args()
    wanted = args.jobs.split(",") if args.jobs else [""]
    bench = [sys.executable, "-m", "bench", "decode", "--dbc", str(DBC)]
    cantools_cli = shutil.which("cantools") or "cantools"
    names = job_pairs(bench, cantools_cli, dict.fromkeys(("blf", "log", "asc"), ROOT), ROOT)
    unknown = [word for word in wanted if not any(word in name for name in names)]
    if unknown:  # before minutes of writing logs
        parser.error(f"--jobs: no job is named like {', '.join(unknown)} (the jobs: "
                     f"{'; '.join(names)})")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for size in (int(s) for s in args.sizes.split(",")):
            jobs = job_pairs(bench, cantools_cli, write_logs(work, size), work)
            for name, (ours, peer) in jobs.items():
                if not any(word in name for word in wanted):
                    continue
                a, b, peaks = [], [], []
                for _ in range(args.repeat):
                    a.append(ours())
                    peaks.append(PEAKS_MIB[-1])
                    b.append(peer())
                mine, theirs = statistics.median(a), statistics.median(b)
                print(f"{size:>9,} frames  {name:34s} bench {mine:7.2f} s  peer {theirs:7.2f} s"
                      f"  peer/bench {theirs / mine:5.2f}  ({size / mine / 1e3:,.0f}k frames/s,"
                      f" bench peak {max(peaks):,.0f} MiB)")
    return 0


def _cantools(cli: str, log: Path, out: Path) -> float:
    started = time.perf_counter()
    with log.open() as source, out.open("w") as target:
        subprocess.run([cli, "decode", "--single-line", str(DBC)], check=True, stdin=source,
                       stdout=target, cwd=ROOT)
    return time.perf_counter() - started


if __name__ == "__main__":
    raise SystemExit(main())
