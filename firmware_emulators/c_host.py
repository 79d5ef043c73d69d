"""The process that hosts C boards (``firmware_emulators/c_board/host/host.c``): one executable
per variant, built once and cached like a firmware, that loads one board's shared object or
several, and carries them on one connection to the kernel (docs/c-firmware.md, "Several C
boards in one process")."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from firmware_emulators.c_firmware import (
    C_BOARD,
    FLAGS,
    VARIANTS,
    cache_root,
    cached,
    compiler,
    content_digest,
    run_compiler,
)

HOST_SOURCE = C_BOARD / "host" / "host.c"
ENTRY_HEADER = C_BOARD / "src" / "board_entry.h"


def host_executable(variant: str = "") -> Path:
    """The host of ``variant``'s boards: a sanitized board's host carries the sanitizers'
    runtime (it must be loaded first); a coverage board's is the plain one."""
    sanitizers = VARIANTS[variant][0] if variant == "sanitize" else ()
    flags = [*FLAGS, *sanitizers, f"-I{C_BOARD / 'src'}"]
    done = cache_root() / f"host-{content_digest(flags, [HOST_SOURCE, ENTRY_HEADER])}"

    def make(work: Path) -> None:
        run_compiler([compiler(), *flags, str(HOST_SOURCE), "-ldl", "-o",
                      str(work / "hil-c-host")], work)

    return cached(done, [done / "hil-c-host"], make)[0]


def host_argv(variant: str, socket: str, boards: Sequence[list[str]]) -> list[str]:
    """The command line of a process hosting ``boards`` (each its shared object and options,
    ``c_firmware.board_argv`` and its wiring), all of one variant."""
    argv = [str(host_executable(variant)), "--socket", socket]
    for board in boards:
        argv += ["--board", *board]
    return argv
