"""Where each bus second of a full network goes: CPU seconds per process kind (kernel, boards,
plant, host, the parent's measuring) per bus second, and their wakes (context switches), of
whole `hil-bench run` processes, with a reference CPU loop measured in the same script.

    python benchmarks/bench_cost.py palexo-friction knee-walk --repeat 3
    python benchmarks/bench_cost.py transp-walk --short 8 --long 12 --against HEAD~1

Each scenario runs twice per repeat, for a short and a long bus time (``--short``, ``--long``:
4 and 8 s); the figures per bus second are the long run's minus the short one's over the bus
time between, so start-up and ending cancel, and the fixed cost of a run is the short run's
minus its bus seconds at that rate.
The process tree is sampled every 20 ms (psutil): a process's last 20 ms before it exits are
not seen, in both runs alike. ``--against REV`` runs the same in a git worktree of REV, in
turns with this tree, and prints the ratios (this / REV): a slow moment of the machine hits
both alike. The reference loop's time is printed per repeat: a figure from a slow moment is
read as such.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import psutil
from moment import reference_loop_s

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("kernel", "boards", "plant", "host", "parent", "fork server")


def kind_of(cmdline: list[str], parent: int, pid: int) -> str:
    """Which part of the network a process is, from its command line."""
    if pid == parent:
        return "parent"
    text = " ".join(cmdline)
    if "bench.forkserver" in text:
        return "fork server"
    if "bench bus" in text:
        return "kernel"
    if "processes.packed" in text or "processes.runner" in text or "--can-kind" in text:
        return "boards"  # (C boards: their host, firmware_emulators/c_host.py)
    if ".plant" in text or "plant." in text:
        return "plant"
    return "host"


Classify = Callable[[list[str], int, int], str]


def sample_tree(proc: subprocess.Popen[bytes], classify: Classify,
                unknown: str) -> dict[int, tuple[str, float, int]]:
    """Until ``proc`` exits, every 20 ms: each process of its tree's kind (``classify(cmdline,
    root pid, pid)``), CPU seconds and context switches so far, by pid."""
    cpu: dict[int, tuple[str, float, int]] = {}
    root = psutil.Process(proc.pid)
    while proc.poll() is None:
        try:
            family = [root, *root.children(recursive=True)]
        except psutil.NoSuchProcess:
            break
        for member in family:
            try:
                with member.oneshot():
                    times, switches = member.cpu_times(), member.num_ctx_switches()
                    # each time: a child seen before its exec (or before a forked one takes
                    # its title) still shows its parent's command line; one that is exiting
                    # shows none (it keeps the kind it had)
                    cmdline = member.cmdline()
            except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied):
                continue
            kind = classify(cmdline, proc.pid, member.pid) if cmdline else cpu.get(
                member.pid, (unknown,))[0]
            cpu[member.pid] = (kind, times.user + times.system,
                               switches.voluntary + switches.involuntary)
        time.sleep(0.02)
    return cpu


def run_once(tree: Path, scenario: list[str], duration_s: float) -> dict[str, list[float]]:
    """One run: CPU seconds and wakes per kind, and the wall time from the command to its
    verdict."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "PYTHONPATH": str(tree)}
        started = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "bench", "run", *scenario, "--duration",
                                 f"{duration_s:g}", "--report", f"{tmp}/report.json"],
                                cwd=tree, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
        cpu = sample_tree(proc, kind_of, "host")
        wall = time.perf_counter() - started
        _, err = proc.communicate()
        if proc.returncode not in (0, 1):
            raise SystemExit(f"{' '.join(scenario)}: exit {proc.returncode}: {err.decode()}")
    out: dict[str, list[float]] = {"wall": [wall]}
    for kind in KINDS:
        members = [c for c in cpu.values() if c[0] == kind]
        out[f"{kind} cpu"] = [sum(c[1] for c in members)]
        out[f"{kind} wakes"] = [sum(c[2] for c in members)]
    return out


def per_bus_second(tree: Path, scenario: list[str], short_s: float,
                   long_s: float) -> dict[str, float]:
    short, long = run_once(tree, scenario, short_s), run_once(tree, scenario, long_s)
    span = long_s - short_s
    out = {key: (long[key][0] - short[key][0]) / span for key in long if key != "wall"}
    total = sum(out[f"{kind} cpu"] for kind in KINDS)
    out["total cpu"] = total
    out["fixed cpu"] = sum(short[f"{kind} cpu"][0] for kind in KINDS) - short_s * total
    # the part of it measured directly, not as a difference of two noisy runs: the processes
    # whose CPU hardly grows with bus time (parent: imports, set-up, measuring; fork server)
    out["parent and server"] = short["parent cpu"][0] + short["fork server cpu"][0]
    out["wall, long run"] = long["wall"][0]
    return out


def worktree(rev: str, into: Path) -> Path:
    """A checkout of ``rev`` that runs from where it is: its C extensions built in place."""
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(into), rev],
                   check=True, capture_output=True)
    subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], cwd=into,
                   check=True, capture_output=True)
    return into


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="+", help="scenario names (their default options)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--against", metavar="REV", help="a git revision to compare with")
    parser.add_argument("--short", type=float, default=4.0, help="bus seconds of the short run")
    parser.add_argument("--long", type=float, default=8.0, help="bus seconds of the long run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"this tree": ROOT}
        if args.against:
            trees[args.against] = worktree(args.against, Path(tmp) / "against")
        try:
            for name in args.scenario:
                report(name, trees, args.repeat, args.short, args.long)
        finally:
            if args.against:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(trees[args.against])], check=False)


def report(name: str, trees: dict[str, Path], repeat: int, short_s: float,
           long_s: float) -> None:
    figures: dict[str, dict[str, list[float]]] = {t: defaultdict(list) for t in trees}
    loops = []
    for _ in range(repeat):  # the trees in turns, so the machine's moment hits them alike
        loops.append(reference_loop_s())
        for tree_name, tree in trees.items():
            for key, value in per_bus_second(tree, [name], short_s, long_s).items():
                figures[tree_name][key].append(value)
    print(f"{name}: median of {repeat}; reference loop {statistics.median(loops):.3f} s "
          f"(each: {', '.join(f'{x:.3f}' for x in loops)})")
    keys = [f"{k} cpu" for k in KINDS] + ["total cpu", "fixed cpu", "parent and server"] + [
        f"{k} wakes" for k in KINDS] + ["wall, long run"]
    head = "".join(f"{t:>14s}" for t in trees) + ("    ratio" if len(trees) > 1 else "")
    print(f"  {'per bus second':22s}{head}")
    for key in keys:
        values = [statistics.median(figures[t][key]) for t in trees]
        unit = "" if "wakes" in key else " s"
        cells = "".join(f"{v:12.3f}{unit:2s}" if unit else f"{v:14.0f}" for v in values)
        ratio = (f"   {values[0] / values[1]:6.2f}" if len(values) > 1 and values[1] else "")
        label = {"fixed cpu": "fixed cpu (per run)", "wall, long run": f"wall, {long_s:g} s run",
                 "parent and server": "parent+server (per run)"}.get(key, key)
        print(f"  {label:22s}{cells}{ratio}")


if __name__ == "__main__":
    main()
