"""Run a fault campaign: each cell (:mod:`bench.faults.matrix`) is one run of its scenario
with its faults, judged by the system's reactions (or a user's system, judged by its
``[[limit]]`` tables), in a process of its own; up to ``jobs`` run at once (the runs are
independent and deterministic, so the order they finish in changes nothing). What comes back
per cell is what the table and the JUnit file show, the digest of its bus logs (the same
wherever the cell ran, in virtual time) and, when asked, its main log's bytes.
"""

from __future__ import annotations

import hashlib
import math
import multiprocessing
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
    req: str = ""


@dataclass
class CellResult:
    cell: Cell
    passed: bool
    rows: list[Row] = field(default_factory=list)  # the reactions: the checked rows
    wall_s: float = 0.0
    error: str | None = None  # the run could not be made (a BenchError's message)
    log_sha256: str = ""  # of every bus log the cell's runs wrote (its reference runs too)
    log: bytes | None = field(default=None, repr=False)  # the main run's, when asked
    page: str | None = field(default=None, repr=False)  # its HTML page, when asked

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
        elif self.cell.system_file and not rows:
            reaction = "(its limits)"  # a user's system declares no reactions
        else:
            reaction = "met" if timed else "ridden through"
        return {"detected": detected,
                "latency": f"{max(finite):.2f} cycles" if finite else "-",
                "reaction": reaction, "verdict": "pass" if self.passed else "FAIL"}


def run_cell(cell: Cell, keep_log: bool = False, page: bool = False) -> CellResult:
    """One cell, in this process, in a temporary directory of its own; ``page``: its HTML
    page too, made while its log exists."""
    started = time.monotonic()
    try:
        with tempfile.TemporaryDirectory(prefix="hil-campaign-") as tmp:
            workdir = Path(tmp)
            verdict = _run_system(cell, workdir) if cell.system_file else _run_scenario(
                cell, workdir)
            digest = logs_digest(workdir)
            main = workdir / "run.blf"
            log = main.read_bytes() if keep_log and main.is_file() else None
            html = cell_page(cell, verdict, main) if page else None
    except BenchError as exc:
        return CellResult(cell, False, wall_s=time.monotonic() - started, error=str(exc))
    rows = [Row(m.name, m.value, m.unit, m.limits, m.passed, m.note, m.req)
            for m in verdict.measurements if m.limited]
    return CellResult(cell, verdict.passed, rows, time.monotonic() - started, None, digest,
                      log, html)


def reproduce(cell: Cell) -> str:
    """The command that runs the cell alone."""
    import shlex

    words = (["hil-bench", "up", cell.system_file] if cell.system_file else
             ["hil-bench", "run", cell.scenario])
    words += ["--seed", str(cell.seed), *(w for f in cell.faults for w in ("--fault", f.text))]
    if cell.duration_s:
        words += ["--duration", f"{cell.duration_s:g}"]
    return shlex.join(words)


def reproduce_line(cell: Cell, commit: str = "") -> str:
    """What a FAIL line ends with: the cell's command and the commit it ran at."""
    from bench.provenance import at_commit

    return f"reproduce: {reproduce(cell)}{at_commit(commit)}"


def cell_page(cell: Cell, verdict: Any, log: Path) -> str:
    from bench.html.run_page import RunInputs, render_run
    from bench.provenance import provenance, system_files

    files = [Path(cell.system_file)] if cell.system_file else []
    return render_run(RunInputs(verdict, "system" if cell.system_file else "scenario",
                                "virtual", cell.seed, log, reproduce(cell),
                                provenance([*files, *system_files(verdict.system)]),
                                tuple(f.text for f in cell.faults)))


def _run_scenario(cell: Cell, workdir: Path) -> Any:
    from bench.scenarios.registry import scenario
    from bench.systems.request import RunRequest

    chosen = scenario(cell.scenario)
    options = {o.name: o.default for o in chosen.options}
    duration = cell.duration_s or chosen.duration_s
    return chosen.run(RunRequest(workdir, duration, cell.seed, faults=cell.faults), **options)


def _run_system(cell: Cell, workdir: Path) -> Any:
    """A user's system with the cell's faults, judged by its limits (as ``hil-bench up``)."""
    from dataclasses import replace

    from bench.systems.report import system_report, system_verdict
    from bench.systems.runner import run_system
    from bench.systems.toml_file import load_system

    assert cell.system_file is not None
    system = load_system(Path(cell.system_file))
    system = replace(system, seed=cell.seed, duration_s=cell.duration_s or system.duration_s,
                     faults=(*system.faults, *cell.faults))
    done = run_system(system, workdir, "virtual")
    return system_verdict(system, system_report(done))


def logs_digest(workdir: Path) -> str:
    """SHA-256 over every bus log under ``workdir`` (name and bytes, in name order)."""
    digest = hashlib.sha256()
    for log in sorted(workdir.rglob("*.blf")):
        digest.update(str(log.relative_to(workdir)).encode() + b"\0")
        digest.update(log.read_bytes())
    return digest.hexdigest()


def start_worker(parent: int, started: Any) -> None:
    """A pool worker: it dies with the campaign, and has a CPU of its own (the next in turn),
    which its cells' processes share: a virtual-time run goes on one CPU (MachineOptions.cpus),
    and runs side by side must not all pick the same one."""
    die_with(parent)
    with started.get_lock():
        k = started.value
        started.value += 1
    cpus = sorted(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpus[k % len(cpus)]})


def run_campaign(cells: Sequence[Cell], jobs: int = 1,
                 done: Callable[[CellResult], None] | None = None,
                 keep_logs: bool = False, pages: bool = False) -> list[CellResult]:
    """Every cell, ``jobs`` at a time, in the order given (``done`` hears each as it ends)."""
    if jobs <= 1:
        results = []
        for cell in cells:
            results.append(run_cell(cell, keep_logs, pages))
            if done is not None:
                done(results[-1])
        return results
    context = multiprocessing.get_context("spawn")  # a clean interpreter per worker
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=start_worker,
                             initargs=(os.getpid(), context.Value("i", 0))) as pool:
        futures = {pool.submit(run_cell, cell, keep_logs, pages): k
                   for k, cell in enumerate(cells)}
        finished: dict[int, CellResult] = {}
        for future in as_completed(futures):
            finished[futures[future]] = result = future.result()
            if done is not None:
                done(result)
    return [finished[k] for k in range(len(cells))]
