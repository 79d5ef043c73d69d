"""Every benchmark against its peer in one run: tables in a Markdown report, PNG plots.

    pip install -e '.[test,bench]'
    python benchmarks/report.py                      # docs/benchmark-report.md, docs/figures/
    python benchmarks/report.py --quick --out /tmp/r # small sizes, one repeat (CI's smoke test)

Figures (each names this command and the machine):

* real-time factor against the number of boards (2..64 ``sampler`` boards at 250 Hz, 16 a line
  at 1 Mbit/s), one process per board (the peer) and packed;
* a saturated line's throughput against its bitrate (peer: the wire itself in real time);
* wall time per bus second against bus load (peer: real time, 1 s);
* decoding throughput against log size, per format, with its peer (whole processes);
* the recorder's throughput, columnar against one ``rr.log`` per sample;
* real-time delivery lag percentiles (a 1 kHz sender; in full mode the three networks too).

Numbers are medians of ``--repeat`` runs; the report says what each ratio compares.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from datetime import date
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]

import bench_bus  # noqa: E402
import bench_decode_peers  # noqa: E402
import bench_record  # noqa: E402
import can  # noqa: E402

from bench.bus.config import KernelConfig, LineSpec  # noqa: E402
from bench.bus.server.launcher import KernelProcess  # noqa: E402
from bench.procs import Child  # noqa: E402
from bench.systems.machine import MachineOptions  # noqa: E402
from bench.systems.model import Board, CanLine, System  # noqa: E402
from bench.systems.runner import run_system  # noqa: E402

COMMAND = "python benchmarks/report.py"


def machine() -> str:
    return (f"{len(os.sched_getaffinity(0))} CPUs, {platform.machine()}, Python "
            f"{platform.python_version()}, {date.today().isoformat()}")


def median(repeat: int, run: Callable[[], float]) -> float:
    return statistics.median(run() for _ in range(repeat))


def boards(counts: list[int], duration: float, repeat: int) -> list[dict[str, Any]]:
    """Real-time factor while running, per board count and placement."""
    rows = []
    for count in counts:
        lines = tuple(CanLine(f"l{k}", 1_000_000) for k in range((count + 15) // 16))
        system = System(f"samplers-{count}", lines, tuple(
            Board(f"S{i}", "f28335", "sampler", {"A": lines[i // 16].name}, node_id=i % 16 + 1)
            for i in range(count)), duration_s=duration)
        for placement in ("per-board", "packed"):
            def once(placement: str = placement, system: System = system) -> float:
                with tempfile.TemporaryDirectory() as tmp:
                    return run_system(system, Path(tmp), machine=MachineOptions(
                        placement=placement)).realtime_factor
            rows.append({"boards": count, "placement": placement,
                         "realtime_factor": median(repeat, once)})
    return rows


def saturated(bitrates: list[int], duration: float, repeat: int) -> list[dict[str, Any]]:
    rows = []
    for bitrate in bitrates:
        results = [filled_line(bitrate, duration, fill=True) for _ in range(repeat)]
        rows.append({"bitrate": bitrate, **{key: statistics.median(r[key] for r in results)
                                            for key in results[0]}})
    return rows


def filled_line(bitrate: int, duration: float, fill: bool, ids: int = 1,
                aligned: bool = False) -> dict[str, float]:
    """A timed node on one line (its queue kept full, or ``ids`` frames every 1 ms, each at a
    phase of its own or, ``aligned``, all at one)."""
    with tempfile.TemporaryDirectory() as tmp:
        config = KernelConfig([LineSpec("l", bitrate)], socket_path=Path(tmp) / "k.sock",
                              participants=1, until_ns=round(duration * 1e9),
                              stats_path=Path(tmp) / "s.json")
        kernel = KernelProcess(config)
        try:  # a receiver on the line, as on a real bus: without one, every frame is an
            # ACK error (and the kernel says so)
            with can.Bus(interface="simcan", channel="l", socket=str(config.socket_path),
                         quiet_end=True) as bus:
                frame_ids = ",".join(hex(0x300 + k) for k in range(ids))
                node = Child.python("node", [
                    "-m", bench_bus.NODE, "--name", "node", "--line", "l", "--ids", frame_ids,
                    "--period-us", "1000", *(["--fill"] if fill else []),
                    *(["--aligned"] if aligned else []), "--socket",
                    str(config.socket_path)])
                while bus.recv(2.0) is not None:
                    pass
                node.wait(120)
            kernel.wait(120)
        finally:
            kernel.stop()
        report = kernel.report()
    wall = report["wall_time_s"]
    return {"frames_per_wall_s": report["lines"]["l"]["frames"] / wall,
            "realtime_factor": report["realtime_factor"],
            "load_percent": 100 * report["lines"]["l"]["load"],
            "wall_per_bus_s": wall / report["bus_time_s"]}


def bus_load(id_counts: list[int], duration: float, repeat: int) -> list[dict[str, Any]]:
    """Wall time per bus second against load, with a wake per frame (a phase per ID) and with
    one wake per millisecond for all of them: the second isolates the load's own cost."""
    rows = []
    for aligned in (False, True):
        for ids in id_counts:
            fill = ids == 0
            if fill and aligned:
                continue  # a full queue is topped up once per 1 ms: measured once
            results = [filled_line(1_000_000, duration, fill, max(ids, 1), aligned)
                       for _ in range(repeat)]
            rows.append({"wakes": "one per 1 ms" if aligned or fill else "one per frame",
                         **{key: statistics.median(r[key] for r in results)
                            for key in results[0]}})
    return rows


def decode(sizes: list[int], repeat: int) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        bench = [sys.executable, "-m", "bench", "decode", "--dbc", str(bench_decode_peers.DBC)]
        for size in sizes:
            logs = bench_decode_peers.write_logs(work, size)
            jobs = bench_decode_peers.job_pairs(bench, "cantools", logs, work)
            for job, (ours, peer) in jobs.items():
                mine, theirs = [], []
                for _ in range(repeat):
                    mine.append(ours())
                    theirs.append(peer())
                rows.append({"frames": size, "job": job, "bench_s": statistics.median(mine),
                             "peer_s": statistics.median(theirs)})
    return rows


def recorder(sizes: list[int], repeat: int) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            messages = bench_record.frames(size)
            col = [bench_record.columnar(messages, Path(tmp) / "a.rrd") for _ in range(repeat)]
            per = [bench_record.per_sample(messages, Path(tmp) / "b.rrd")
                   for _ in range(repeat)]
            rows.append({"frames": size, "samples": col[0][1],
                         "columnar_samples_per_s": col[0][1] / statistics.median(
                             t for t, _ in col),
                         "per_sample_samples_per_s": per[0][1] / statistics.median(
                             t for t, _ in per)})
    return rows


def lag(duration: float, repeat: int, systems: list[str]) -> list[dict[str, Any]]:
    """Delivery lag behind the wall clock (ms), at a python-can client and in the kernel."""
    results = [bench_bus.bench_realtime_lag(duration) for _ in range(repeat)]
    rows = [{"source": "1 kHz sender", **{
        key.replace("_us", "_ms"): statistics.median(r[key] / 1000 for r in results)
        for key in ("client_p50_us", "client_p99_us", "kernel_p50_us", "kernel_p99_us")}}]
    if systems:
        import bench_lag

        for system in systems:
            result = bench_lag.run(system, "normal")  # (the kernel's p50 is not reported)
            rows.append({"source": system, "client_p50_ms": result["client_ms"]["p50"],
                         "client_p99_ms": result["client_ms"]["p99"],
                         "kernel_p50_ms": math.nan, "kernel_p99_ms": result["kernel_p99_ms"]})
    return rows


SIZES: dict[str, tuple[list[Any], list[Any]]] = {  # (quick, full)
    "boards": ([2, 4], [2, 4, 8, 16, 32, 64]), "bitrates": ([1_000_000], [125_000, 250_000,
                                                                       500_000, 1_000_000]),
    "ids": ([1, 0], [1, 2, 4, 6, 0]),  # IDs every 1 ms at 1 Mbit/s (0: the queue kept full)
    "decode": ([10_000], [10_000, 100_000, 1_000_000]), "recorder": ([5_000], [10_000, 100_000]),
    "lag": ([], ["transp-100hz", "transp", "knee", "palexo"]),
}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, one repeat")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path, help="where the report and figures go "
                        "(default: docs/benchmark-report.md and docs/figures/)")
    parser.add_argument("--only", metavar="SECTION[,...]", help="measure these sections again "
                        "and keep the others from the last report's JSON")
    args = parser.parse_args()
    pick = 0 if args.quick else 1
    repeat = 1 if args.quick else args.repeat
    short = 0.3 if args.quick else 2.0
    started = time.monotonic()
    sections: dict[str, Callable[[], list[dict[str, Any]]]] = {
        "boards": lambda: boards(SIZES["boards"][pick], short, repeat),
        "saturated": lambda: saturated(SIZES["bitrates"][pick], short, repeat),
        "load": lambda: bus_load(SIZES["ids"][pick], short, repeat),
        "decode": lambda: decode(SIZES["decode"][pick], repeat),
        "recorder": lambda: recorder(SIZES["recorder"][pick], repeat),
        "lag": lambda: lag(1.0 if args.quick else 3.0, repeat, SIZES["lag"][pick]),
    }
    docs = args.out or ROOT / "docs"
    only = set(args.only.split(",")) if args.only else set(sections)
    if not only <= set(sections):
        parser.error(f"--only: sections are {', '.join(sections)}")
    kept = docs / "benchmark-report.json"
    results = json.loads(kept.read_text()) if args.only and kept.is_file() else {}
    for name, measure in sections.items():
        if name in only or name not in results:
            results[name] = measure()
    from report_output import write_report

    report = write_report(results, docs, args.out is None, f"{COMMAND}"
                          f"{' --quick' if args.quick else ''}", machine())
    (docs / "benchmark-report.json").write_text(json.dumps(results, indent=1))
    print(f"{report} written in {time.monotonic() - started:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
