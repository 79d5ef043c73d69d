"""Boards per process: whole ``hil-bench run`` processes, one per placement, in turns.

    python benchmarks/bench_placement.py --repeat 3

For each system's scenario, every placement runs the same job end to end (start-up, bus time,
the report, the log written); the medians of the wall times are compared with one process per
board, the peer run in the same script. Each run's bus log is hashed: the placements must give
the same bytes, and the script says whether they did.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENARIOS = {"palexo-squat": ["--load", "66"], "knee-walk": [], "transp-step": []}
PLACEMENTS = ["per-board", "1", "2", "3"]


def run_once(scenario: str, args: list[str], placement: str, tmp: Path) -> tuple[float, str,
                                                                                  float | None]:
    """(wall s of the whole process, the bus log's hash, the running real-time factor)."""
    log, report = tmp / f"{placement}.blf", tmp / f"{placement}.json"
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "bench", "run", scenario, *args,
                           "--placement", placement, "--log", str(log), "--report",
                           str(report)], stdout=subprocess.DEVNULL)
    if done.returncode not in (0, 1):  # (1: the verdict failed; the run is still a run)
        raise SystemExit(f"{scenario} --placement {placement}: exit {done.returncode}")
    wall = time.perf_counter() - started
    factor = next((m["value"] for m in json.loads(report.read_text())["measurements"]
                   if m["name"].startswith("real-time factor")), None)
    return wall, hashlib.md5(log.read_bytes()).hexdigest(), factor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--scenario", action="append", choices=sorted(SCENARIOS),
                        help="only these (default: one per system)")
    args = parser.parse_args()
    for scenario in args.scenario or SCENARIOS:
        walls: dict[str, list[float]] = {placement: [] for placement in PLACEMENTS}
        factors: dict[str, list[float]] = {placement: [] for placement in PLACEMENTS}
        hashes = set()
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(args.repeat):  # in turns, so the machine's noise hits them alike
                for placement in PLACEMENTS:
                    wall, digest, factor = run_once(scenario, SCENARIOS[scenario], placement,
                                                    Path(tmp))
                    walls[placement].append(wall)
                    hashes.add(digest)
                    if factor is not None:
                        factors[placement].append(factor)
        peer = statistics.median(walls["per-board"])
        same = "yes" if len(hashes) == 1 else "NO"
        print(f"{scenario}: same bus log for every placement: {same}")
        for placement in PLACEMENTS:
            wall = statistics.median(walls[placement])
            running = (f", {statistics.median(factors[placement]):.2f}x real time while running"
                       if factors[placement] else "")
            print(f"  {placement:>9s}: {wall:6.2f} s whole process (median of {args.repeat}), "
                  f"per-board / this {peer / wall:4.2f}{running}")


if __name__ == "__main__":
    main()
