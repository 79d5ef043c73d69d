"""Run a fault campaign: each cell (:mod:`bench.faults.matrix`) is one run of its scenario
with its faults, judged by the system's reactions, in a process of its own; up to ``jobs`` run
at once (the runs are independent and deterministic, so the order they finish in changes
nothing). What comes back per cell is what the table and the JUnit file show.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from bench.errors import BenchError
from bench.faults.matrix import Cell
from bench.parent_death import die_with


@dataclass(frozen=True)
class Row:
    name: str
    value: float
    unit: str
    limits: str
    passed: bool | None
    note: str = ""


@dataclass
class CellResult:
    cell: Cell
    passed: bool
    rows: list[Row] = field(default_factory=list)  # the reactions: the checked rows
    wall_s: float = 0.0
    error: str | None = None  # the run could not be made (a BenchError's message)

    def reactions(self, fault_text: str) -> list[Row]:
        return [r for r in self.rows if r.name.startswith(f"{fault_text}: ")]

    def summary(self) -> dict[str, str]:
        """detected, latency, reaction, verdict: the table's columns for this cell."""
        if self.error is not None:
            return {"detected": "-", "latency": "-", "reaction": "run failed",
                    "verdict": "ERROR"}
        rows = [r for f in self.cell.faults for r in self.reactions(f.text)]
        timed = [r for r in rows if r.unit == "cycles"]  # reactions that must show, in time
        ridden = [r for r in rows if r.unit != "cycles"]  # reactions that must not show
        finite = [r.value for r in timed if not math.isnan(r.value)]
        detected = "-" if not timed else "yes" if len(finite) == len(timed) else "no"
        if any(r.passed is False for r in timed):
            reaction = "not met"
        elif any(r.passed is False for r in ridden):
            reaction = "tripped"
        else:
            reaction = "met" if timed else "ridden through"
        return {"detected": detected,
                "latency": f"{max(finite):.2f} cycles" if finite else "-",
                "reaction": reaction, "verdict": "pass" if self.passed else "FAIL"}


def run_cell(cell: Cell) -> CellResult:
    """One cell, in this process, in a temporary directory of its own."""
    from bench.scenarios.registry import scenario
    from bench.systems.request import RunRequest

    started = time.monotonic()
    chosen = scenario(cell.scenario)
    options = {o.name: o.default for o in chosen.options}
    duration = cell.duration_s or chosen.duration_s
    try:
        with tempfile.TemporaryDirectory(prefix="hil-campaign-") as tmp:
            verdict = chosen.run(RunRequest(Path(tmp), duration, cell.seed,
                                            faults=cell.faults), **options)
    except BenchError as exc:
        return CellResult(cell, False, wall_s=time.monotonic() - started, error=str(exc))
    rows = [Row(m.name, m.value, m.unit, m.limits, m.passed, m.note)
            for m in verdict.measurements if m.limited]
    return CellResult(cell, verdict.passed, rows, time.monotonic() - started)


def run_campaign(cells: Sequence[Cell], jobs: int = 1,
                 done: Callable[[CellResult], None] | None = None) -> list[CellResult]:
    """Every cell, ``jobs`` at a time, in the order given (``done`` hears each as it ends)."""
    if jobs <= 1:
        results = []
        for cell in cells:
            results.append(run_cell(cell))
            if done is not None:
                done(results[-1])
        return results
    context = multiprocessing.get_context("spawn")  # a clean interpreter per worker
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=die_with,
                             initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(run_cell, cell): k for k, cell in enumerate(cells)}
        finished: dict[int, CellResult] = {}
        for future in as_completed(futures):
            finished[futures[future]] = result = future.result()
            if done is not None:
                done(result)
    return [finished[k] for k in range(len(cells))]
