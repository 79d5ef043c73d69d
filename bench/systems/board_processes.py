"""The processes that carry a run's boards, and what they report: each Python process reads
its job (one board or several, :mod:`bench.systems.placement`) from a file the runner writes
once, each C board host (:mod:`bench.systems.c_board_process`) its command line; a board the
run's faults crash or stop always alone, and its killed process expected."""

from __future__ import annotations

import json
import signal
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

from bench.errors import BoardFailed
from bench.procs import Child
from bench.systems import external
from bench.systems.bridged import is_stand_in
from bench.systems.c_board_process import alone, c_boards_process
from bench.systems.fault_plan import FaultPlan
from bench.systems.model import Board, System
from bench.systems.placement import board_groups
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.c_firmware import CFirmware, build_all

NO_FAULTS = FaultPlan(())


def board_processes(system: System, boards: list[Board], placement: str, socket: Path,
                    reports: dict[str, Path], workdir: Path, env: dict[str, str],
                    plan: FaultPlan = NO_FAULTS, buses: Mapping[str, str] | None = None,
                    ) -> Iterator[Child]:
    """The processes that carry ``boards`` (:mod:`bench.systems.placement`), each started
    as it is yielded (so that the caller's group holds it before the next one starts), each
    with its job written once, to a file it reads (``firmware_emulators.processes.packed``,
    for one board as for several). A board the plan crashes or stops runs alone. ``buses``:
    the lines moved to python-can buses (``--bus``), for boards that run on the real-time
    board runner."""
    from firmware_emulators.processes.board_jobs import BoardJob, write_jobs

    moved = buses or {}
    c_boards = [b for b in boards if isinstance(b.firmware, CFirmware)]
    build_all([(b.firmware, board_spec(b.model)) for b in c_boards  # (cached: at once, once)
               if isinstance(b.firmware, CFirmware)])
    for bridged in (False, True):  # C boards: their hosts; those of a bridged line packed by it
        chosen = [b for b in c_boards
                  if any(is_stand_in(line) for line in b.can.values()) == bridged]
        for group in groups(chosen, placement, plan, alone, bridged):
            yield c_boards_process(group, system, socket, reports, plan)
    python_boards = [b for b in boards if not isinstance(b.firmware, CFirmware)]
    for index, group in enumerate(groups(python_boards, placement, plan, lambda b: False,
                                         bool(moved))):
        extra = {k: v for b in group for k, v in external.board_env(b, system, moved).items()}
        jobs = [BoardJob(b.model, str(b.firmware), b.name, b.node_id, system.seed,
                         external.board_can(b, moved), dict(b.sci), dict(b.params),
                         str(reports[b.name]), [f.text for f in plan.board(b.name)])
                for b in group]
        path = workdir / f"boards-{index + 1}{'-on-buses' if moved else ''}.json"
        write_jobs(path, socket, jobs)
        name = group[0].name if len(group) == 1 else f"boards {', '.join(b.name for b in group)}"
        yield Child.python(name, ["-m", "firmware_emulators.processes.packed", str(path)],
                           {**env, **extra})


def groups(boards: list[Board], placement: str, plan: FaultPlan,
           needs_alone: Callable[[Board], bool], on_buses: bool = False) -> list[list[Board]]:
    """The processes' boards: those the plan crashes or stops, and those ``needs_alone``
    says, one per process; the rest as the placement groups them."""
    single = [b for b in boards if b.name in plan.isolated or needs_alone(b)]
    rest = [b for b in boards if b not in single]
    return [[b] for b in single] + board_groups(rest, placement, on_buses)


def ends(output: str, keep: int = 1500) -> str:
    """A long output's first and last lines (a sanitizer's report says what it found first,
    where last)."""
    if len(output) <= 2 * keep:
        return output
    head, tail = output[:keep].rpartition("\n")[0], output[-keep:].partition("\n")[2]
    return f"{head}\n[... {len(output) - len(head) - len(tail)} characters ...]\n{tail}"


def board_reports(children: list[Child], reports: dict[str, Path], plan: FaultPlan,
                  log_path: Path | None = None,
                  lines: tuple[str, ...] = ()) -> dict[str, dict[str, Any]]:
    """Every process ended well (a board crashed on purpose was killed: its report says
    so), and what each board reported; else the first that did not, with the run's log
    (``log_path``, its ``lines``), which went on to its end."""
    failed = [(c.name, code, c.output) for c in children
              if (code := c.wait(timeout=30)) != 0
              and not (code == -signal.SIGKILL and c.name in plan.crashed)]
    if failed:
        name, code, output = failed[0]
        kept = log_path if log_path is not None and log_path.is_file() else None
        raise BoardFailed(f"{name} exited with code {code}:\n{ends(output)}", kept, lines)
    return {name: json.loads(path.read_text()) if path.is_file() else {"crashed": True}
            for name, path in reports.items()}
