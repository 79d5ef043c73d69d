"""C firmware for an emulated board: the user's sources, compiled for the host against the
bench's driverlib (``firmware_emulators/c_board``), into one shared object per board: the firmware
with the bench's runtime, every symbol hidden but its entry, so that several boards can share a
process (its host, :mod:`firmware_emulators.c_host`) and each keeps its own globals.

A build is cached by content: the digest covers the compiler and its version, every flag,
the user's sources, every header under their include directories, the bench's own runtime
and headers, and the board model (its clock is ``DEVICE_SYSCLK_FREQ``). The same inputs give
the same executable without compiling again; a changed header compiles again. A compile
error is the compiler's own output (file:line), whole, in one :class:`FirmwareBuildError`.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypeVar

from bench.errors import FirmwareBuildError
from firmware_emulators import c_dbc
from firmware_emulators.boards.spec import BoardSpec

C_BOARD = Path(__file__).resolve().parent / "c_board"
# the E2E checksum's one implementation, which the board model includes (e2e_crc.h)
CONTRACT = Path(__file__).resolve().parents[1] / "bench" / "contract"
# the CAN wire model's one implementation (a frame's bits: the internal loopback's timing)
WIRE_BITS = Path(__file__).resolve().parents[1] / "bench" / "bus" / "wire_bits.h"
RUNTIME = tuple(sorted((C_BOARD / "src").glob("*.c")))
FLAGS = ("-std=gnu11", "-O2", "-g", "-pthread", "-Wall", "-Wno-unknown-pragmas",
         "-ffp-contract=off")  # (the model's noise is Python's to the bit: model_random.c)
DEFAULT_BACKGROUND_BLOCKS = 10_000  # (docs/c-firmware.md: the background loop's turn)
# the firmware's own code calls the runtime at each of its basic blocks: the background
# loop's turn is counted in them (c_board/src/background.c)
COUNT_BLOCKS = ("-fsanitize-coverage=trace-pc",)
PIC = ("-fPIC",)  # (a shared object)
# a board exports its entry alone (c_board/src/board_entry.h): the rest is its own
EXPORTS = C_BOARD / "src" / "board.map"
# what a variant adds, to every source (compile, link) and to the firmware's own only
VARIANTS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "": ((), ()),
    # AddressSanitizer and UBSan; a finding stops the board (its report on stderr, exit 1)
    "sanitize": (("-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
                  "-fno-omit-frame-pointer", "-O1"), ()),
    # gcov's line counts of the firmware's sources (not the bench's runtime)
    "coverage": ((), ("--coverage", "-O0")),
}


@dataclass(frozen=True)
class CFirmware:
    """What a system file's ``firmware = { c = [...], ... }`` names (paths resolved)."""

    sources: tuple[Path, ...]
    include: tuple[Path, ...] = ()
    defines: tuple[tuple[str, str], ...] = ()
    isr_cycles: tuple[tuple[str, int], ...] = ()  # ISR (handler name) -> CPU cycles a run
    background_blocks: int = DEFAULT_BACKGROUND_BLOCKS  # the background loop's turn
    hang_s: float = 10.0  # wall time an ISR (or main() in DINT) may take before it is hung
    variant: str = ""  # "", "sanitize" or "coverage" (VARIANTS)
    coverage_dir: Path | None = None  # coverage: where a run's counts go (c_coverage.py)
    debug: bool = False  # the board stops once set up, for a debugger to attach
    dbc: tuple[Path, ...] = ()  # DBCs whose generated C it includes and links (c_dbc.py)
    lock_step: bool = False  # no running ahead of its wakes (docs/c-firmware.md)

    def __str__(self) -> str:
        return "C firmware " + ", ".join(source.name for source in self.sources)


def c_doubles(values: tuple[float, ...]) -> str:
    """A C initializer of doubles for a define, each the same double as Python's (repr
    round-trips; any float, a numpy one too)."""
    return "{" + ", ".join("INFINITY" if v == float("inf") else repr(float(v))
                           for v in values) + "}"


def conversions_cycles(count: int, window: int) -> int:
    """CPU cycles for ``count`` SOCs started together, each of sample window ``window``, to
    end (the board model's conversion: model_adc.c). A timer ISR that starts them and lasts
    exactly this long ends as they do: one instant for both, one wake of the board."""
    from firmware_emulators.hal._model import ADC_CONVERSION_CYCLES

    return count * (window + ADC_CONVERSION_CYCLES)


def compiler() -> str:
    """The host's C compiler: ``$CC``, else ``cc``; one error saying what to install."""
    name = os.environ.get("CC", "cc")
    found = shutil.which(name)
    if found is None:
        raise FirmwareBuildError(f"no C compiler {name!r} on PATH: C firmware needs one "
                                 "(install gcc, or set CC)")
    return found


@functools.cache
def _version(path: str) -> str:
    return subprocess.run([path, "--version"], capture_output=True, text=True,
                          check=False).stdout


def cache_root() -> Path:
    """``$HIL_BENCH_CACHE``, else ``$XDG_CACHE_HOME/hil-bench``, else ``~/.cache/hil-bench``."""
    if os.environ.get("HIL_BENCH_CACHE"):
        return Path(os.environ["HIL_BENCH_CACHE"]) / "c-firmware"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hil-bench" / "c-firmware"


def _headers(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*") if p.suffix in {".h", ".inc"} and p.is_file())


def _base_flags(firmware: CFirmware, spec: BoardSpec) -> list[str]:
    return [*FLAGS, *VARIANTS[firmware.variant][0], f"-DHIL_SYSCLK_HZ={spec.clock_hz}",
            f"-I{C_BOARD / 'include'}"]


def _flags(firmware: CFirmware, spec: BoardSpec) -> list[str]:
    """What the firmware's own sources are compiled with."""
    return [*_base_flags(firmware, spec), *(f"-I{path}" for path in firmware.include),
            *(f"-D{name}={value}" for name, value in firmware.defines)]


def _runtime_flags(firmware: CFirmware, spec: BoardSpec) -> list[str]:
    """What the bench's runtime is compiled with: not the firmware's own includes and defines,
    so one build of it serves every firmware of a board model and variant."""
    return [*_base_flags(firmware, spec), *PIC, "-fvisibility=hidden", f"-I{C_BOARD / 'src'}",
            f"-I{CONTRACT}", f"-I{WIRE_BITS.parent}"]


def content_digest(parts: list[str], inputs: list[Path]) -> str:
    """The compiler and its version, ``parts`` (flags), and every input's path and bytes."""
    cc = compiler()
    h = hashlib.sha256()
    for part in (cc, _version(cc), *parts):
        h.update(part.encode() + b"\0")
    for path in inputs:
        h.update(str(path).encode() + b"\0")
        try:
            h.update(path.read_bytes())
        except OSError as exc:
            raise FirmwareBuildError(f"cannot read {path}: {exc.strerror or exc}") from None
    return h.hexdigest()[:24]


def digest(firmware: CFirmware, spec: BoardSpec) -> str:
    inputs = [*firmware.sources, *firmware.dbc, *RUNTIME, *_headers(C_BOARD),
              CONTRACT / "e2e_crc.h", WIRE_BITS, EXPORTS]
    for directory in firmware.include:
        inputs += _headers(directory)
    generated = [c_dbc.dbc_digest(firmware.dbc)] if firmware.dbc else []
    return content_digest([spec.name, *_flags(firmware, spec), *VARIANTS[firmware.variant][1],
                    *COUNT_BLOCKS, *generated], inputs)


def cached(done: Path, outputs: list[Path], make: Callable[[Path], None]) -> list[Path]:
    """``outputs`` (paths under ``done``), made by ``make(folder)`` unless all are there: in
    a folder of its own, renamed whole into place (a racing build of the same digest in
    another process leaves one whole folder; in this one, a folder is made by one thread
    while the others wait for it)."""
    with _building(done):  # (boards built at once share the runtime's: it is made once)
        return _made(done, outputs, make)


_locks: dict[Path, threading.Lock] = {}
_locks_lock = threading.Lock()


def _building(done: Path) -> threading.Lock:
    with _locks_lock:
        return _locks.setdefault(done, threading.Lock())


def _made(done: Path, outputs: list[Path], make: Callable[[Path], None]) -> list[Path]:
    if all(path.is_file() for path in outputs):
        return outputs
    done.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(dir=done.parent, prefix=".building-"))
    try:
        make(work)
        try:
            os.rename(work, done)
        except OSError:
            if not all(path.is_file() for path in outputs):
                raise
    except OSError as exc:
        raise FirmwareBuildError(f"cannot store the build in {done}: {exc}") from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return outputs


def build(firmware: CFirmware, spec: BoardSpec) -> Path:
    """The shared object of ``firmware`` on ``spec``'s part, compiled unless cached. Its
    folder keeps the objects too (a coverage build's notes files are read after a run)."""
    for source in firmware.sources:
        if not source.is_file():
            raise FirmwareBuildError(f"C source {source} does not exist")
    done = cache_root() / digest(firmware, spec)
    return cached(done, [done / "board.so"], lambda work: _compile(firmware, spec, work))[0]


def build_all(boards: Sequence[tuple[CFirmware, BoardSpec]]) -> list[Path]:
    """Each board's :func:`build`, as many at once as this process may use CPUs (a compiler
    is a process of its own); the first failure in ``boards``' order is raised."""
    return at_once([lambda board=board: build(*board) for board in boards])


T = TypeVar("T")


def at_once(jobs: Sequence[Callable[[], T]]) -> list[T]:
    """Each job's result, run on as many threads as this process may use CPUs (each waits on
    a compiler, a process of its own); the first failure in ``jobs``' order is raised."""
    workers = max(1, min(len(jobs), len(os.sched_getaffinity(0))))
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda job: job(), jobs))


def in_parallel(commands: Sequence[list[str]], cwd: Path) -> None:
    """:func:`run_compiler` for each of ``commands``, at once."""
    at_once([lambda argv=argv: run_compiler(argv, cwd) for argv in commands])


def dbc_code(firmware: CFirmware) -> tuple[Path, list[Path]]:
    """The folder of ``firmware``'s DBCs' generated C and its sources (generated once per DBC
    content and cantools version, cached beside the builds)."""
    done = cache_root() / f"dbc-{c_dbc.dbc_digest(firmware.dbc)}"
    names = [c_dbc.c_name(dbc) for dbc in firmware.dbc]

    def make(work: Path) -> None:
        for dbc in firmware.dbc:
            c_dbc.generate(dbc, work)

    cached(done, [done / f"{name}{suffix}" for name in names for suffix in (".h", ".c")], make)
    return done, [done / f"{name}.c" for name in names]


def dbc_objects(firmware: CFirmware, spec: BoardSpec) -> tuple[Path, list[Path]]:
    """The DBCs' generated C compiled once for every firmware of a board model and variant
    (it uses nothing of the firmware's own defines and includes), as the runtime is: the
    folder of its headers, and the objects."""
    folder, sources = dbc_code(firmware)
    flags = [*_base_flags(firmware, spec), *VARIANTS[firmware.variant][1], *PIC, *COUNT_BLOCKS,
             f"-I{folder}"]
    done = cache_root() / f"dbc-objects-{content_digest(flags, [*sources, *_headers(folder)])}"

    def make(work: Path) -> None:
        in_parallel([[compiler(), *flags, "-c", str(source), "-o", str(work / f"{source.stem}.o")]
                     for source in sources], work)

    return folder, cached(done, [done / f"{source.stem}.o" for source in sources], make)


def run_compiler(argv: list[str], cwd: Path) -> None:
    result = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        output = (result.stderr + result.stdout).strip()
        missing = sorted(set(re.findall(r"undefined reference to `([A-Za-z_]\w*)'", output)))
        hint = "".join(f"\n{name}: not emulated by hil-bench, and not defined in the "
                       "firmware's sources" for name in missing)
        raise FirmwareBuildError(f"the C firmware does not build:\n{output}{hint}")


def object_name(index: int) -> str:
    """The object file of the firmware's ``index``-th source in a build's folder."""
    return f"user{index}.o"


def runtime_objects(firmware: CFirmware, spec: BoardSpec) -> list[Path]:
    """The runtime's objects for ``firmware``'s board model and variant, compiled once and
    cached like a firmware (by the compiler, the flags, and the runtime's own sources)."""
    cc, flags = compiler(), _runtime_flags(firmware, spec)
    inputs = [*RUNTIME, *_headers(C_BOARD), CONTRACT / "e2e_crc.h", WIRE_BITS]
    done = cache_root() / f"runtime-{content_digest(flags, inputs)}"

    def make(work: Path) -> None:
        in_parallel([[cc, *flags, "-c", str(source), "-o", str(work / f"hil_{source.stem}.o")]
                     for source in RUNTIME], work)

    return cached(done, [done / f"hil_{source.stem}.o" for source in RUNTIME], make)


def _compile(firmware: CFirmware, spec: BoardSpec, workdir: Path) -> None:
    objects: list[Path] = []
    if firmware.dbc:  # (its sources include the generated headers)
        headers, objects = dbc_objects(firmware, spec)
        firmware = replace(firmware, include=(*firmware.include, headers))
    cc, flags = compiler(), _flags(firmware, spec)
    own, link = VARIANTS[firmware.variant][1], VARIANTS[firmware.variant][0]
    for index, source in enumerate(firmware.sources):
        obj = workdir / object_name(index)
        run_compiler([cc, *flags, *own, *PIC, *COUNT_BLOCKS, "-Dmain=hil_firmware_main", "-c",
                      str(source), "-o", str(obj)], workdir)
        objects.insert(index, obj)  # (the firmware's own first, as before)
    objects += runtime_objects(firmware, spec)
    # (-z now: every symbol bound at start, not at its first call inside a timed turn)
    # (-z defs: a call nothing defines fails here, named, not when the host loads it)
    run_compiler([cc, "-shared", "-pthread", "-Wl,-z,now,-z,defs",
                  f"-Wl,--version-script={EXPORTS}",
                  *link, *own[:1], *map(str, objects), "-lm", "-o", str(workdir / "board.so")],
                 workdir)


def board_argv(shared_object: Path, firmware: CFirmware, spec: BoardSpec, name: str,
               can: dict[str, str], report: str | None, seed: int = 0) -> list[str]:
    """A C board's part of its host's command line (c_board/src/options.c): its shared
    object, then its options; its noise seeded from the run's ``seed`` as a Python board's
    (hal/noise.py)."""
    from firmware_emulators.hal.noise import seed_key

    argv = [str(shared_object), "--name", name, "--part", spec.part,
            "--seed-key", seed_key(f"{seed}:{name}").hex(),
            "--clock", str(spec.clock_hz), "--can-kind", spec.can_kind, "--gpio", str(spec.gpio),
            "--background-blocks", str(firmware.background_blocks),
            "--hang-s", repr(firmware.hang_s)]
    for module, line in sorted(can.items()):
        argv += ["--can", f"{spec.can(module)}={line}"]
    for isr, cycles in firmware.isr_cycles:
        argv += ["--isr", f"{isr}={cycles}"]
    if report is not None:
        argv += ["--report", report]
    if firmware.debug:
        argv += ["--wait-debugger"]
    if firmware.lock_step:
        argv += ["--lock-step"]
    return argv
