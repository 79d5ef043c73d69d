"""The line coverage of a C board's firmware over a run (``hil-bench up --coverage DIR``):
a coverage build (gcc ``--coverage``, the firmware's sources only) writes its counts when the
board's process ends, into ``DIR/BOARD/`` (gcov's ``GCOV_PREFIX``), beside a copy of the
build's notes files; gcov then reads both and writes each source's annotated ``.gcov`` file
there, and this module sums the lines it reports."""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from firmware_emulators.boards.spec import BoardSpec
from firmware_emulators.c_firmware import CFirmware, FirmwareBuildError, build, object_name

_LINES = re.compile(r"File '([^']+)'\nLines executed:([0-9.]+)% of (\d+)")


@dataclass(frozen=True)
class SourceCoverage:
    source: Path
    lines: int  # lines with code
    executed: int
    annotated: Path  # gcov's copy of the source with each line's count

    @property
    def percent(self) -> float:
        return 100.0 * self.executed / self.lines if self.lines else 100.0


def coverage_env(firmware: CFirmware, spec: BoardSpec, board: str) -> dict[str, str]:
    """The environment that has the board's process write its counts under its folder."""
    assert firmware.coverage_dir is not None
    built = build(firmware, spec).parent
    target = firmware.coverage_dir.resolve() / board
    target.mkdir(parents=True, exist_ok=True)
    for notes in built.glob("user*.gcno"):
        shutil.copy2(notes, target / notes.name)
    for stale in target.glob("user*.gcda"):  # counts of an earlier run would add up
        stale.unlink()
    # the objects were compiled in a folder as deep as the build's: strip it whole
    return {"GCOV_PREFIX": str(target), "GCOV_PREFIX_STRIP": str(len(built.parts) - 1)}


def line_coverage(firmware: CFirmware, board: str) -> list[SourceCoverage]:
    """Each source's lines executed in the run, from gcov (its .gcov files stay beside)."""
    assert firmware.coverage_dir is not None
    gcov = shutil.which("gcov")
    if gcov is None:
        raise FirmwareBuildError("--coverage needs gcov (it comes with gcc) on PATH")
    target = firmware.coverage_dir.resolve() / board
    found = []
    for index, source in enumerate(firmware.sources):
        result = subprocess.run([gcov, "-o", str(target / object_name(index)), str(source)],
                                cwd=target, capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise FirmwareBuildError(f"gcov on {source}: {result.stderr.strip()}")
        for name, percent, lines in _LINES.findall(result.stdout):
            if Path(name).resolve() == source.resolve():
                total = int(lines)
                found.append(SourceCoverage(source, total, round(float(percent) * total / 100),
                                            target / f"{source.name}.gcov"))
    return found
