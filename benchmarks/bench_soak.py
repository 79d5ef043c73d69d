"""Soak: the PALExo network for a long stretch of bus time with both lines loaded to 60 % or
more, and what it costs the machine over time.

    python benchmarks/bench_soak.py --bus-seconds 600        # the soak, about 15 min here
    python benchmarks/bench_soak.py --bus-seconds 60 --json soak.json   # the suite's version

The squat scenario's network, plus one ``bus-load`` board per line (14 low-priority 8-byte
frames every 4 ms). While it runs, every process of the run (the kernel, the board
processes, the plant, the host) is sampled every ``--sample`` seconds of wall time: its
resident memory and its open file descriptors (sockets included). What it reports:

* the lines' load, and the frames: every frame a port handed the kernel was transmitted or is
  still queued at the end (none lost), no participant left before the end, no board dropped
  a received frame for want of a mailbox;
* per process, the resident memory after the first tenth of the run and at the end (the
  growth), and the file descriptors (constant once running).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import psutil

from bench.systems.model import Board, System
from bench.systems.palexo.system import Setup, palexo_system
from bench.systems.runner import SystemRun, run_system
from firmware_emulators.firmware.palexo.network import LINES


def loaded_system(bus_s: float, workdir: Path) -> System:
    system = palexo_system(Setup("squat", "squat", load=25.0, duration_s=bus_s), workdir)
    load = tuple(Board(f"Load{side}", "f28379d", "bus-load", {"A": line}, {}, 40 + k,
                       {"frames": "14", "base_id": "0x600"})
                 for k, (side, line) in enumerate(LINES.items()))
    return replace(system, boards=(*system.boards, *load))


def label(process: psutil.Process) -> str:
    """A run's process by what it carries: a board's name, kernel, a packed group, a module."""
    args = process.cmdline()
    if "--name" in args:
        return args[args.index("--name") + 1]
    if "bus" in args[:4]:
        return "kernel"
    if "firmware_emulators.processes.packed" in args:
        return "boards " + Path(args[-1]).stem
    module = next((a for a in args if "." in a and not a.startswith("/")), args[-1])
    return module.rsplit(".", 1)[-1]


def sample(stop: threading.Event, every_s: float, out: list[dict[str, Any]]) -> None:
    me = psutil.Process()
    started = time.monotonic()
    while not stop.wait(every_s):
        row: dict[str, Any] = {"t": time.monotonic() - started, "processes": {}}
        for child in me.children(recursive=True):
            try:
                with child.oneshot():
                    row["processes"][label(child)] = {"rss_mb": child.memory_info().rss / 2**20,
                                                      "fds": child.num_fds()}
            except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied,
                    IndexError):
                continue
        out.append(row)


def resources(samples: list[dict[str, Any]]) -> dict[str, Any]:
    """Per process: memory after the first tenth and at the end, and the fds' range."""
    running = [s for s in samples if s["processes"]]
    if len(running) < 3:
        return {}
    warm = running[max(1, len(running) // 10)]
    last = running[-2]  # (the very last may catch a process on its way out)
    out = {}
    for name, first in warm["processes"].items():
        if name not in last["processes"]:
            continue
        fds = [s["processes"][name]["fds"] for s in running[running.index(warm):-1]
               if name in s["processes"]]
        out[name] = {"rss_warm_mb": round(first["rss_mb"], 2),
                     "rss_end_mb": round(last["processes"][name]["rss_mb"], 2),
                     "rss_growth_mb": round(last["processes"][name]["rss_mb"] - first["rss_mb"],
                                            2),
                     "fds_min": min(fds), "fds_max": max(fds)}
    return out


def frames(run: SystemRun) -> dict[str, Any]:
    lines = run.kernel["lines"]
    boards = run.boards
    return {
        "load_percent": {name: round(100 * line["load"], 1) for name, line in lines.items()},
        "accounted": all(line["accepted"] == line["frames"] + line["queued_at_end"]
                         for line in lines.values()),
        "accepted": {name: line["accepted"] for name, line in lines.items()},
        "transmitted": {name: line["frames"] for name, line in lines.items()},
        "left_early": [d["name"] for d in run.kernel["departures"]
                       if d["bus_time_s"] < run.system.duration_s],
        "rx_dropped": sum(c.get("rx_dropped", 0) for b in boards.values()
                          for c in b.get("can", {}).values()),
        "load_requests_busy": {name: sum(c.get("busy", 0) for c in b["can"].values())
                               for name, b in boards.items() if name.startswith("Load")},
    }


def soak(bus_s: float, every_s: float) -> dict[str, Any]:
    samples: list[dict[str, Any]] = []
    stop = threading.Event()
    with tempfile.TemporaryDirectory(prefix="hil-soak-") as tmp:
        os.chmod(tmp, 0o700)
        watcher = threading.Thread(target=sample, args=(stop, every_s, samples), daemon=True)
        watcher.start()
        started = time.monotonic()
        try:
            run = run_system(loaded_system(bus_s, Path(tmp)), Path(tmp))
        finally:
            stop.set()
            watcher.join()
        wall = time.monotonic() - started
    return {"bus_s": bus_s, "wall_s": round(wall, 1), "samples": len(samples),
            "frames": frames(run), "processes": resources(samples)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bus-seconds", type=float, default=600.0)
    parser.add_argument("--sample", type=float, default=2.0, metavar="SECONDS")
    parser.add_argument("--json", type=Path, help="write the result here")
    args = parser.parse_args()
    result = soak(args.bus_seconds, args.sample)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    f = result["frames"]
    print(f"soak: {result['bus_s']:g} s of bus time in {result['wall_s']:g} s of wall time; "
          f"load {f['load_percent']}; frames accounted for: {f['accounted']}; left early: "
          f"{f['left_early'] or 'none'}; received frames dropped: {f['rx_dropped']}")
    print(f"{'process':<28} {'RSS warm MB':>12} {'RSS end MB':>11} {'growth':>8} {'fds':>9}")
    for name, p in sorted(result["processes"].items()):
        print(f"{name:<28} {p['rss_warm_mb']:>12.1f} {p['rss_end_mb']:>11.1f} "
              f"{p['rss_growth_mb']:>+8.2f} {p['fds_min']:>4}-{p['fds_max']:<4}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
