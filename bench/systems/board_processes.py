"""The processes that carry a run's boards, and what they report: each process reads its job
(one board or several, :mod:`bench.systems.placement`) from a file the runner writes once; a
board the run's faults crash or stop always alone, and its killed process expected."""

from __future__ import annotations

import json
import signal
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from bench.errors import BenchError, ConfigError
from bench.procs import Child
from bench.systems import external
from bench.systems.fault_plan import FaultPlan
from bench.systems.model import Board, System
from bench.systems.placement import board_groups
from firmware_emulators.c_firmware import CFirmware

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
    for board in boards:
        if isinstance(board.firmware, CFirmware):  # a process of its own, always
            yield c_board_process(board, socket, reports[board.name], plan, moved)
    boards = [b for b in boards if not isinstance(b.firmware, CFirmware)]
    alone = [[b] for b in boards if b.name in plan.isolated]
    rest = [b for b in boards if b.name not in plan.isolated]
    for index, group in enumerate(alone + board_groups(rest, placement, bool(moved))):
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


def c_board_process(board: Board, socket: Path, report: Path, plan: FaultPlan,
                    buses: Mapping[str, str]) -> Child:
    """A board running C firmware: its executable (built when the system was loaded; the
    cache has it), a process of its own, so that its crash and its globals are its own."""
    from firmware_emulators.boards.spec import board_spec
    from firmware_emulators.c_firmware import board_argv, build

    assert isinstance(board.firmware, CFirmware)
    if plan.board(board.name):
        raise ConfigError(f"board {board.name}: {plan.board(board.name)[0].text}: faults inside "
                          "a board are not emulated for C firmware yet (crash and stop are)")
    if board.sci:
        raise ConfigError(f"board {board.name}: SCI is not emulated for C firmware yet")
    if any(line in buses for line in board.can.values()):
        raise ConfigError(f"board {board.name}: C firmware runs on the simulated lines only "
                          "(--bus moves a line to a python-can bus)")
    spec = board_spec(board.model)
    executable = build(board.firmware, spec)
    env = {}
    if board.firmware.coverage_dir is not None:
        from firmware_emulators.c_coverage import coverage_env

        env = coverage_env(board.firmware, spec, board.name)
    child = Child(board.name, board_argv(executable, board.firmware, spec, board.name,
                                         str(socket), dict(board.can), str(report)), env)
    if board.firmware.debug:
        print(f"board {board.name} waits once set up, for a debugger: {gdb_command(child.pid)} "
              "then 'continue' (bus time waits for it)", file=sys.stderr, flush=True)
    return child


def ends(output: str, keep: int = 1500) -> str:
    """A long output's first and last lines (a sanitizer's report says what it found first,
    where last)."""
    if len(output) <= 2 * keep:
        return output
    head, tail = output[:keep].rpartition("\n")[0], output[-keep:].partition("\n")[2]
    return f"{head}\n[... {len(output) - len(head) - len(tail)} characters ...]\n{tail}"


def gdb_command(pid: int) -> str:
    """How to attach to a C board: the runtime preempts the background loop with SIGUSR1 at
    the end of each of its turns, which gdb would stop at."""
    return f"gdb -p {pid} -ex 'handle SIGUSR1 nostop noprint pass'"


def board_reports(children: list[Child], reports: dict[str, Path],
                  plan: FaultPlan) -> dict[str, dict[str, Any]]:
    """Every process ended well (a board crashed on purpose was killed: its report says
    so), and what each board reported."""
    failed = [(c.name, code, c.output) for c in children
              if (code := c.wait(timeout=30)) != 0
              and not (code == -signal.SIGKILL and c.name in plan.crashed)]
    if failed:
        name, code, output = failed[0]
        raise BenchError(f"{name} exited with code {code}:\n{ends(output)}")
    return {name: json.loads(path.read_text()) if path.is_file() else {"crashed": True}
            for name, path in reports.items()}
