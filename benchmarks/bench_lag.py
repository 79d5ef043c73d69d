"""Real-time delivery lag of each system's full network, with and without real-time scheduling.

    python benchmarks/bench_lag.py [--repeat 1] [--json out.json] [--systems palexo,knee,transp]

Each run is ``hil-bench run SCENARIO --clock realtime`` as a user types it, whole process, with
a python-can client attached to the run (``simcan`` with absolute timestamps) that measures,
for every frame of one line, how far behind the wall clock it arrived; the receivers' figure
(the lag where each timed participant reads its frames, the worst of them: what the verdict
judges) and the kernel's (where it hands them on) come from the run's verdict. Variants, in
turn within each repeat: the normal scheduler and the default placement (packed boards); one
process per board
(``--placement per-board``); ``--rt-priority 50``; ``--rt-priority 50 --mlock``. The peer
of every figure is the normal-scheduler run of the same system in the same repeat (the ratio
printed). Prints p50, p99 and max per source, the run's real-time factor and what
scheduling was granted.
Goal (the real-time issue): p99 <= 1 ms for every system on this machine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import can
import numpy as np
from moment import reference_loop_s

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SYSTEMS = {  # scenario and duration, the line the client listens to, the control cycle
    "palexo": (["palexo-squat", "--duration", "6"], "palexo.left", 4.0),
    "knee": (["knee-walk", "--duration", "6"], "knee", 1.0),
    "transp": (["transp-walk", "--duration", "8"], "transp", 2.0),
    # the same network at 100 Hz, a load this machine carries in real time
    "transp-100hz": (["transp-walk", "--duration", "8", "--rate", "100"], "transp", 10.0),
}
VARIANTS = {"normal": [], "per-board": ["--placement", "per-board"],
            "fifo": ["--rt-priority", "50"], "fifo+mlock": ["--rt-priority", "50", "--mlock"]}


def client(socket: Path, line: str, lags: list[float], done: threading.Event) -> None:
    """A python-can client of the run: per frame, its arrival here minus its bus time."""
    while not socket.exists() and not done.is_set():
        time.sleep(0.01)
    if done.is_set():
        return
    time.sleep(0.05)
    with can.Bus(interface="simcan", channel=line, socket=str(socket), timestamps="absolute",
                 quiet_end=True) as bus:
        while not done.is_set():
            msg = bus.recv(0.2)
            if msg is not None:
                lags.append(time.time() - msg.timestamp)
            elif bus.ended:  # type: ignore[attr-defined]
                return


def run(system: str, variant: str) -> dict[str, Any]:
    args, line, _ = SYSTEMS[system]
    with tempfile.TemporaryDirectory(prefix="bench-lag-") as tmp:
        os.chmod(tmp, 0o700)
        socket, report = Path(tmp) / "k.sock", Path(tmp) / "r.json"
        lags: list[float] = []
        done = threading.Event()
        listener = threading.Thread(target=client, args=(socket, line, lags, done))
        listener.start()
        started = time.monotonic()
        proc = subprocess.run([sys.executable, "-m", "bench", "run", *args, "--clock",
                               "realtime", "--socket", str(socket), "--report", str(report),
                               *VARIANTS[variant]], capture_output=True, text=True)
        wall = time.monotonic() - started
        done.set()
        listener.join(10)
        if not report.exists():
            raise SystemExit(f"{system} {variant}: no report\n{proc.stderr[-2000:]}")
        measured = {m["name"]: m for m in json.loads(report.read_text())["measurements"]}
    lag = next(m for name, m in measured.items() if name.startswith("delivery lag"))
    sched = next((m["note"] for name, m in measured.items()
                  if name.startswith("processes at real-time priority")), "normal scheduler")
    slowest = next((m["note"].split(": ", 1)[-1] for name, m in measured.items()
                    if name.startswith("slowest participants")), "")
    factor = next((m["value"] for name, m in measured.items()
                   if name.startswith("real-time factor")), float("nan"))
    client_ms = np.asarray(lags) * 1e3
    note = lag["note"]  # "worst receiver R on L: p50 X ms, max Y ms, N frames; ... p99 Z ms"
    p50 = float(note.split("p50 ")[1].split(" ms")[0])
    rmax = float(note.split("max ")[1].split(" ms")[0])
    handed = note.split("handed them on with p99 ")
    return {"system": system, "variant": variant, "wall_s": wall,
            "receivers_ms": {"p50": p50, "p99": lag["value"], "max": rmax},
            "kernel_p99_ms": float(handed[1].split(" ms")[0]) if len(handed) > 1 else math.nan,
            "client_ms": {"p50": float(np.percentile(client_ms, 50)),
                          "p99": float(np.percentile(client_ms, 99)),
                          "max": float(client_ms.max()), "frames": len(lags)},
            "factor": factor, "scheduling": sched, "passed": lag["outcome"] == "pass",
            "slowest_steps": slowest}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--systems", default=",".join(SYSTEMS))
    parser.add_argument("--json", type=Path)
    parser.add_argument("--variants", default=",".join(VARIANTS),
                        help="normal (the default placement, packed), per-board, fifo, "
                             "fifo+mlock; normal is always run (the peer)")
    args = parser.parse_args()
    variants = ["normal", *[v for v in args.variants.split(",") if v != "normal"]]
    results, loops = [], []
    for _ in range(args.repeat):
        loops.append(reference_loop_s())
        for system in args.systems.split(","):
            for variant in variants:
                result = run(system, variant)
                results.append(result)
                k, c = result["receivers_ms"], result["client_ms"]
                print(f"{system:7s} {variant:11s} receivers p50 {k['p50']:8.2f} p99 "
                      f"{k['p99']:8.2f} max {k['max']:8.2f} ms (kernel p99 "
                      f"{result['kernel_p99_ms']:.2f}) | client p50 {c['p50']:8.2f} p99 "
                      f"{c['p99']:8.2f}"
                      f" max {c['max']:8.2f} ms ({c['frames']} frames) | {result['scheduling']}"
                      f"\n        slowest steps (p99): {result['slowest_steps']}", flush=True)
    print(f"\nreference loop {statistics.median(loops):.3f} s (each: "
          f"{', '.join(f'{s:.3f}' for s in loops)}; about 0.22 s at a quiet moment)")
    print("medians over repeats (receivers' p99, client p99; ratio to the normal scheduler):")
    for system in args.systems.split(","):
        base = statistics.median(r["client_ms"]["p99"] for r in results
                                 if r["system"] == system and r["variant"] == "normal")
        for variant in variants:
            rows = [r for r in results if r["system"] == system and r["variant"] == variant]
            kp99 = statistics.median(r["receivers_ms"]["p99"] for r in rows)
            cp99 = statistics.median(r["client_ms"]["p99"] for r in rows)
            print(f"  {system:7s} {variant:11s} receivers p99 {kp99:8.2f} ms, client p99 "
                  f"{cp99:8.2f} ms ({cp99 / base:.2f} of normal); goal <= 1 ms: "
                  f"{'met' if cp99 <= 1 and kp99 <= 1 else 'missed'}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
