"""A C node against a Python node doing the same job: N boards on one 1 Mbit/s line, each a
250 Hz timer ISR that sends one 8-byte frame (a PALExo sensor node's shape), as Python firmware
and as C firmware, both packed (the default placement: a process per CPU, C boards in their
hosts, firmware_emulators/c_host.py), through whole ``hil-bench up`` runs. Per bus second: the
boards' CPU and wakes, the kernel's, the total; and the ratio C / Python, measured in turns in
the same script.

    python benchmarks/bench_c_boards.py --boards 16 --repeat 3

The figures are the long run's minus the short one's (``--short``, ``--long`` bus seconds), so
start-up (the C build is cached before) and ending cancel; the reference loop's time is printed
beside them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_cost import sample_tree
from moment import reference_loop_s

ROOT = Path(__file__).resolve().parent.parent

PYTHON = '''
def sender(board):
    node = board.param("node_id", 1)
    can = board.can_module("A")
    can.configure_tx(0, 0x100 + node)
    count = [0]

    def isr():
        count[0] += 1
        can.transmit(0, count[0].to_bytes(8, "little"))

    board.timer("tick", 4_000_000, isr, 5000, first_ns=4_000_000)
'''

C = r'''
#include "driverlib.h"
#include "device.h"

static uint32_t count;

__interrupt void tickISR(void)
{
    count++;
    uint16_t data[8];
    for (int i = 0; i < 8; i++) data[i] = i < 4 ? (count >> (8 * i)) & 0xFF : 0;
    CAN_sendMessage(CANA_BASE, 1, 8, data);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

void main(void)
{
    CAN_initModule(CANA_BASE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x100 + NODE_ID, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_TX, 0, CAN_MSG_OBJ_NO_FLAGS, 8);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_TIMER0, &tickISR);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 250U - 1U);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    for (;;) {
    }
}
'''


def system_file(directory: Path, boards: int, kind: str) -> Path:
    (directory / "sender.py").write_text(PYTHON)
    (directory / "sender.c").write_text(C)
    text = ['name = "senders"\npythonpath = ["."]\n\n[[line]]\nname = "bus"\n'
            "bitrate = 1000000\n"]
    for k in range(1, boards + 1):
        firmware = ('"sender:sender"' if kind == "python" else
                    f'{{ c = ["sender.c"], defines = {{ NODE_ID = "{k}" }}, '
                    "isr_cycles = { tickISR = 5000 } }")
        text.append(f'[[board]]\nname = "N{k}"\nmodel = "f28335"\ncan = {{ A = "bus" }}\n'
                    f"node_id = {k}\nfirmware = {firmware}\n")
    path = directory / f"{kind}.toml"
    path.write_text("\n".join(text))
    return path


def kind_of(cmdline: list[str], parent: int, pid: int) -> str:
    text = " ".join(cmdline)
    if pid == parent:
        return "parent"
    if "bench bus" in text:
        return "kernel"
    if "processes.packed" in text or "/c-firmware/" in text:
        return "boards"
    return "other"


def run_once(system: Path, duration_s: float) -> dict[str, float]:
    proc = subprocess.Popen([sys.executable, "-m", "bench", "up", str(system), "--duration",
                             f"{duration_s:g}"], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, env={**os.environ})
    seen = sample_tree(proc, kind_of, "other")
    _, err = proc.communicate()
    if proc.returncode != 0:
        raise SystemExit(f"{system}: exit {proc.returncode}: {err.decode()[-2000:]}")
    out = {}
    for kind in ("boards", "kernel", "parent", "other"):
        out[f"{kind} cpu"] = sum(c[1] for c in seen.values() if c[0] == kind)
        out[f"{kind} wakes"] = sum(c[2] for c in seen.values() if c[0] == kind)
    return out


def per_bus_second(system: Path, short_s: float, long_s: float) -> dict[str, float]:
    short, long = run_once(system, short_s), run_once(system, long_s)
    out = {key: (long[key] - short[key]) / (long_s - short_s) for key in long}
    out["total cpu"] = sum(out[f"{k} cpu"] for k in ("boards", "kernel", "parent", "other"))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--boards", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--short", type=float, default=2.0)
    parser.add_argument("--long", type=float, default=6.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        systems = {kind: system_file(Path(tmp), args.boards, kind) for kind in ("python", "c")}
        subprocess.run([sys.executable, "-m", "bench", "build", str(systems["c"])], check=True,
                       capture_output=True)  # (compiled once, before anything is timed)
        figures: dict[str, dict[str, list[float]]] = {k: {} for k in systems}
        loops = []
        for _ in range(args.repeat):
            loops.append(reference_loop_s())
            for kind, system in systems.items():
                for key, value in per_bus_second(system, args.short, args.long).items():
                    figures[kind].setdefault(key, []).append(value)
    print(f"{args.boards} senders at 250 Hz on 1 Mbit/s: median of {args.repeat}; reference "
          f"loop {statistics.median(loops):.3f} s (each: {', '.join(f'{x:.3f}' for x in loops)})")
    print(f"  {'per bus second':20s}{'Python':>12s}{'C':>12s}    C / Python")
    for key in ("boards cpu", "kernel cpu", "total cpu", "boards wakes", "kernel wakes"):
        python, c = (statistics.median(figures[k][key]) for k in ("python", "c"))
        cells = (f"{python:10.3f} s{c:10.3f} s" if "cpu" in key else f"{python:12.0f}{c:12.0f}")
        print(f"  {key:20s}{cells}    {c / python if python else float('nan'):6.2f}")


if __name__ == "__main__":
    main()
