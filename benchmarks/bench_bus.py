"""Benchmark of the simulated CAN network, with its peer measured in the same run.

    python benchmarks/bench_bus.py [--repeat 3] [--json out.json]

Prints: frame_bits calls/s (against a bit-by-bit derivation); the kernel on a saturated
1 Mbit/s line in virtual time; the real-time factor of the 16-process 250 Hz network (per-frame
phases, per-node phases, one SYNC phase; on one CPU and free); real-time delivery lag; and
python-can's ``udp_multicast`` between two processes (rate and loss) next to ``simcan`` between
two processes. Medians over ``--repeat`` runs: this machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import can

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.bus.config import KernelConfig, LineSpec  # noqa: E402
from bench.bus.server.launcher import KernelProcess  # noqa: E402
from bench.bus.wire import frame_bits  # noqa: E402
from bench.demo import run_demo  # noqa: E402
from bench.procs import Child, one_cpu  # noqa: E402
from hil_tests.reference_wire import reference_frame_bits  # noqa: E402

NODE = "firmware_emulators.periodic_node"


def median_of(repeat: int, run: Callable[[], float]) -> tuple[float, list[float]]:
    values = [run() for _ in range(repeat)]
    return statistics.median(values), values


def bench_frame_bits() -> dict[str, float]:
    rng = random.Random(1)
    frames = [
        can.Message(arbitration_id=rng.randrange(0x800), is_extended_id=False,
                    data=rng.randbytes(rng.randrange(9)))
        for _ in range(2000)
    ]

    def rate(fn: Callable[[can.Message], int], rounds: int) -> float:
        start = time.perf_counter()
        for _ in range(rounds):
            for msg in frames:
                fn(msg)
        return rounds * len(frames) / (time.perf_counter() - start)

    fast, slow = rate(frame_bits, 50), rate(reference_frame_bits, 3)
    return {"frame_bits_per_s": fast, "bitwise_reference_per_s": slow, "ratio": fast / slow}


def bench_round_trip(pin: bool, count: int = 20000) -> float:
    """The floor under every wake: one SEQPACKET ping-pong between two processes, in us."""
    import os
    import socket

    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    saved = os.sched_getaffinity(0)
    if pin:
        os.sched_setaffinity(0, one_cpu())
    try:
        child = os.fork()
        if child == 0:
            for _ in range(count):
                b.send(b.recv(64))
            os._exit(0)
        start = time.perf_counter()
        for _ in range(count):
            a.send(bytes(24))
            a.recv(64)
        elapsed = time.perf_counter() - start
        os.waitpid(child, 0)
    finally:
        os.sched_setaffinity(0, saved)
        a.close()
        b.close()
    return elapsed / count * 1e6


def bench_saturated(pin: bool, bus_s: float = 2.0) -> dict[str, float]:
    """A timed node keeps its queue full; this process observes every frame."""
    cpus = one_cpu() if pin else None
    with tempfile.TemporaryDirectory() as tmp:
        config = KernelConfig([LineSpec("sat")], socket_path=Path(tmp) / "k.sock",
                              participants=1, until_ns=round(bus_s * 1e9),
                              stats_path=Path(tmp) / "s.json")
        kernel = KernelProcess(config, cpus)
        try:
            with can.Bus(interface="simcan", channel="sat", socket=str(config.socket_path)) as bus:
                node = Child.python("filler", ["-m", NODE, "--name", "filler", "--line", "sat",
                                               "--ids", "0x300", "--fill", "--period-us", "1000",
                                               "--socket", str(config.socket_path)], cpus=cpus)
                seen = 0
                while bus.recv(2.0) is not None:
                    seen += 1
                node.wait(30)
            kernel.wait(30)
        finally:
            kernel.stop()
        report = kernel.report()
    frames = report["lines"]["sat"]["frames"]
    assert seen == frames, (seen, frames)
    return {"frames": frames, "frames_per_wall_s": frames / report["wall_time_s"],
            "realtime_factor": report["realtime_factor"],
            "load": report["lines"]["sat"]["load"]}


def bench_network(variant: str, pin: bool) -> float:
    aligned = variant == "per-node phase"
    phase = 0 if variant == "one SYNC phase" else None
    result = run_demo(16, 2.0, seed=3, pin=pin, aligned=aligned, phase_us=phase)
    assert result.node_exit_codes == [0] * 16
    return float(result.report["realtime_factor"])


def bench_realtime_lag(bus_s: float = 3.0) -> dict[str, float]:
    """A 1 kHz timed sender; lag measured by an observer (client side) and by the kernel."""
    with tempfile.TemporaryDirectory() as tmp:
        config = KernelConfig([LineSpec("rt")], clock="realtime", socket_path=Path(tmp) / "k.sock",
                              until_ns=round(bus_s * 1e9), stats_path=Path(tmp) / "s.json")
        kernel = KernelProcess(config)
        lags: list[float] = []
        try:
            with can.Bus(interface="simcan", channel="rt", socket=str(config.socket_path),
                         timestamps="bus") as bus:  # lag = wall time since t0 - bus time
                node = Child.python("ticker", ["-m", NODE, "--name", "ticker", "--line", "rt",
                                               "--ids", "0x123", "--period-us", "1000",
                                               "--phase-us", "0", "--socket",
                                               str(config.socket_path)])
                origin = bus.bus_time_origin  # type: ignore[attr-defined]
                while (msg := bus.recv(2.0)) is not None:
                    lags.append((time.monotonic() - origin - msg.timestamp) * 1e6)
                node.wait(30)
            kernel.wait(30)
        finally:
            kernel.stop()
        kernel_lag = kernel.report()["delivery_lag_us"]
    lags.sort()
    return {"frames": len(lags), "client_p50_us": lags[len(lags) // 2],
            "client_p99_us": lags[int(len(lags) * 0.99)], "kernel_p50_us": kernel_lag["p50"],
            "kernel_p99_us": kernel_lag["p99"]}


def bench_simcan_pair(count: int = 20000) -> dict[str, float]:
    """simcan between two processes (virtual clock, untimed): rate and loss."""
    with tempfile.TemporaryDirectory() as tmp:
        config = KernelConfig([LineSpec("pair")], socket_path=Path(tmp) / "k.sock")
        kernel = KernelProcess(config)
        try:
            script, where = str(Path(__file__).with_name("pair_peer.py")), str(config.socket_path)
            peer = Child.python("receiver", [script, "simcan", "receive", str(count), where])
            peer.wait_for_line("ready", 30)
            sender = Child.python("sender", [script, "simcan", "send", str(count), where])
            sender.wait(120)
            peer.wait(120)
        finally:
            kernel.stop()
    return json.loads(peer.output.splitlines()[-1])


def bench_udp_multicast(count: int = 20000) -> dict[str, float] | str:
    """python-can udp_multicast between two processes, in a network namespace of its own with
    only loopback (multicast must never leave this machine)."""
    if shutil.which("unshare") is None:
        return "skipped: no unshare(1) to isolate multicast on loopback"
    script = Path(__file__).with_name("pair_peer.py")
    setup = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo"
    run = (f"{setup} && ({sys.executable} {script} udp_multicast receive {count} - & "
           f"sleep 1; {sys.executable} {script} udp_multicast send {count} -; wait)")
    done = subprocess.run(["unshare", "--net", "sh", "-c", run], capture_output=True, text=True,
                          timeout=300)
    if done.returncode != 0:
        return f"skipped: {done.stderr.strip().splitlines()[-1:]}"
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    return json.loads(lines[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    results: dict[str, Any] = {}

    results["frame_bits"] = fb = bench_frame_bits()
    print(f"frame_bits: {fb['frame_bits_per_s']:,.0f} calls/s, "
          f"{fb['ratio']:.0f}x the bit-by-bit derivation ({fb['bitwise_reference_per_s']:,.0f}/s)")

    for pin in (True, False):
        where = "one CPU" if pin else "free"
        med, _ = median_of(args.repeat, lambda p=pin: bench_round_trip(p))
        results[f"round_trip_us {where}"] = med
        print(f"process-to-process round trip (SEQPACKET ping-pong), {where}: {med:.1f} us")

    for pin in (True, False):
        runs = [bench_saturated(pin) for _ in range(args.repeat)]
        factor = statistics.median(r["realtime_factor"] for r in runs)
        rate = statistics.median(r["frames_per_wall_s"] for r in runs)
        where = "one CPU" if pin else "free"
        results[f"saturated_{where}"] = {"realtime_factor": factor, "frames_per_wall_s": rate,
                                         "load": runs[0]["load"]}
        print(f"saturated 1 Mbit/s line, virtual, {where}: {rate:,.0f} frames per wall s, "
              f"{factor:.2f}x real time (load {100 * runs[0]['load']:.1f} %)")

    for variant in ("per-frame phases", "per-node phase", "one SYNC phase"):
        for pin in (True, False):
            where = "one CPU" if pin else "free"
            med, values = median_of(args.repeat, lambda v=variant, p=pin: bench_network(v, p))
            results[f"network16 {variant} {where}"] = {"median": med, "runs": values}
            print(f"16-process 250 Hz network, {variant}, {where}: {med:.2f}x real time "
                  f"(runs {', '.join(f'{v:.2f}' for v in values)})")

    results["realtime_lag"] = lag = bench_realtime_lag()
    print(f"realtime delivery lag over {lag['frames']} frames: client p50 "
          f"{lag['client_p50_us']:.0f} us, p99 {lag['client_p99_us']:.0f} us; kernel p50 "
          f"{lag['kernel_p50_us']:.0f} us, p99 {lag['kernel_p99_us']:.0f} us")

    results["simcan_pair"] = sim = bench_simcan_pair()
    results["udp_multicast_pair"] = udp = bench_udp_multicast()
    print(f"simcan, 2 processes: {sim['rate']:,.0f} frames/s, loss {100 * sim['loss']:.2f} %")
    if isinstance(udp, str):
        print(f"udp_multicast, 2 processes: {udp}")
    else:
        print(f"udp_multicast, 2 processes: {udp['rate']:,.0f} frames/s, loss "
              f"{100 * udp['loss']:.2f} %; simcan/udp_multicast rate ratio "
              f"{sim['rate'] / udp['rate']:.2f}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
