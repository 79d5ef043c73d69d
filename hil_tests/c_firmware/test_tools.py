"""What a firmware engineer expects of a host build: ``hil-bench build`` (cached by content),
``--sanitize`` (a finding is the board's failure, with the source line), ``--coverage`` (the
firmware's line counts of the run), ``--debug BOARD`` (gdb attaches, bus time waits)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from hil_tests.c_firmware.c_systems import HEAD, ROOT, c_system, up
from hil_tests.c_firmware.firmware_snippets import LISTENER, timer_board

EXAMPLE = ROOT / "examples" / "c_board" / "system.toml"


def hil_bench(*args: str | Path, env: dict[str, str] | None = None,
              ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", *map(str, args)], capture_output=True,
                          text=True, timeout=120, env={**os.environ, **(env or {})})


def test_build_compiles_once_and_names_the_shared_object_and_its_host(tmp_path: Path) -> None:
    cache = {"HIL_BENCH_CACHE": str(tmp_path / "cache")}
    first = hil_bench("build", EXAMPLE, env=cache)
    assert first.returncode == 0, first.stderr
    line, host = first.stdout.strip().splitlines()
    assert line.startswith("Controller (f28379d): ") and str(tmp_path / "cache") in line
    assert host.startswith("host: ") and host.endswith("/hil-c-host")
    assert Path(host.split(": ", 1)[1]).stat().st_mode & 0o100  # (an executable)
    executable = Path(line.split(": ", 1)[1])
    assert executable.suffix == ".so"
    built_at = executable.stat().st_mtime_ns
    again = hil_bench("build", EXAMPLE, env=cache)
    assert again.stdout == first.stdout and executable.stat().st_mtime_ns == built_at
    (tmp_path / "c_board").mkdir()
    for name in ("controller.c", "system.toml"):
        shutil.copy(EXAMPLE.parent / name, tmp_path / "c_board" / name)
    copy = tmp_path / "c_board" / "system.toml"
    copy.write_text(copy.read_text().replace('"../two_boards', f'"{ROOT}/examples/two_boards'))
    source = tmp_path / "c_board" / "controller.c"
    source.write_text(source.read_text() + "\n/* a change */\n")
    changed = hil_bench("build", copy, env=cache)
    assert changed.returncode == 0
    assert Path(changed.stdout.splitlines()[0].split(": ", 1)[1]) != executable


@pytest.mark.parametrize(("args", "message"), [
    (("--board", "Nobody"), "--board Nobody: "),
    (("--board", "Sensor"), "no board Sensor runs C firmware"),
])
def test_build_says_what_it_cannot_build(args: tuple[str, ...], message: str) -> None:
    done = hil_bench("build", EXAMPLE, *args)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


def test_a_sanitizer_finding_is_the_boards_failure_with_its_source_line(tmp_path: Path) -> None:
    ubsan = timer_board("    static int buf[4];\n    volatile int i = 4 + n;\n    buf[i] = 1;\n")
    asan = timer_board("    char *p = malloc(4);\n    free(p);\n    n += p[n & 1];\n",
                       globals_="#include <stdlib.h>\n")
    for name, source, finding in (("ubsan", ubsan, r"Node\.c:\d+:\d+: runtime error: index 4 "
                                                   r"out of bounds for type 'int \[4\]'"),
                                  ("asan", asan, r"ERROR: AddressSanitizer: heap-use-after-free")):
        system = c_system(tmp_path / name, {"Node": ("f28379d", source),
                                            "Listener": ("f28379d", LISTENER)})
        plain = up(system)
        assert plain.returncode == 0, plain.stderr  # unsanitized, the bug goes unseen
        found = up(system, "--sanitize")
        assert found.returncode != 0
        assert "Node exited with code 1" in found.stderr
        assert re.search(finding, found.stderr), found.stderr


def test_coverage_counts_the_firmwares_lines_over_the_run(tmp_path: Path) -> None:
    done = up(EXAMPLE, "--duration", "0.5", "--coverage", tmp_path)
    assert done.returncode == 0, done.stderr
    [line] = [x for x in done.stdout.splitlines() if x.startswith("coverage ")]
    assert re.fullmatch(rf"coverage Controller controller\.c: \d+ of \d+ lines \(\d+\.\d %\), "
                        rf"{tmp_path}/Controller/controller\.c\.gcov", line), line
    annotated = (tmp_path / "Controller" / "controller.c.gcov").read_text()
    # its ISR ran 49 times in 0.5 s (15 ms, then every 10 ms), its one-shot phase ISR once
    assert re.search(r"^\s+49:\s+\d+:__interrupt void controlISR", annotated, re.M)
    assert re.search(r"^\s+1:\s+\d+:__interrupt void phaseISR", annotated, re.M)


@pytest.mark.skipif(shutil.which("gdb") is None, reason="needs gdb (not installed here)")
def test_a_board_under_the_debugger_stops_at_a_breakpoint_in_bus_time(tmp_path: Path) -> None:
    run = subprocess.Popen([sys.executable, "-m", "bench", "up", str(EXAMPLE), "--duration",
                            "0.1", "--debug", "Controller"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        assert run.stderr is not None
        hint = run.stderr.readline()
        found = re.search(r"board Controller waits once set up, for a debugger: (gdb -p (\d+) "
                          r"-ex 'handle SIGUSR1 nostop noprint pass')", hint)
        assert found, hint
        gdb = subprocess.run(["gdb", "-p", found[2], "-batch", "-ex",
                              "handle SIGUSR1 nostop noprint pass", "-ex", "break controlISR",
                              "-ex", "continue", "-ex", "print HIL_getBusTimeNs()", "-ex",
                              "detach"], capture_output=True, text=True, timeout=60)
        assert "hit Breakpoint 1, controlISR ()" in gdb.stdout, gdb.stdout + gdb.stderr
        assert "$1 = 15000000" in gdb.stdout  # the first control ISR: 15 ms of bus time
        out, _ = run.communicate(timeout=60)
        assert run.returncode == 0 and "c-board: PASS" in out
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()


def test_debug_names_a_c_board() -> None:
    done = hil_bench("up", EXAMPLE, "--debug", "Sensor")
    assert done.returncode == 2
    assert "--debug Sensor: c-board has no C board of that name (its C boards: Controller)" in (
        done.stderr)


def test_a_compile_error_from_build_is_the_compilers(tmp_path: Path) -> None:
    system = c_system(tmp_path, {"Node": ("f28379d", HEAD + "void main(void) { oops }\n")})
    done = hil_bench("build", system)
    assert done.returncode == 2 and "Node.c:3:" in done.stderr and "oops" in done.stderr


def test_emulate_runs_one_c_board_on_a_kernel_of_ones_own(tmp_path: Path) -> None:
    """``hil-bench emulate --firmware-c``: the board alone, against a kernel started by hand."""
    from bench.procs import ChildGroup

    (tmp_path / "run").mkdir(mode=0o700)
    socket, log = tmp_path / "run" / "k.sock", tmp_path / "run.blf"
    (tmp_path / "node.c").write_text(timer_board(
        "    uint16_t d[2] = {n & 0xFF, 0};\n    CAN_sendMessage(CANA_BASE, 1, 2, d);\n    n++;\n"))
    (tmp_path / "listener.c").write_text(LISTENER)
    with ChildGroup() as group:
        from bench.procs import Child

        kernel = group.add(Child.python("kernel", ["-m", "bench", "bus", "--line", "bus:500000",
                                                   "--socket", str(socket), "--participants",
                                                   "2", "--until", "0.01", "--log", str(log)]))
        kernel.wait_for_line("hil-bench bus: listening", 30)
        boards = [group.add(Child.python(name, [
            "-m", "bench", "emulate", "--board", "f28379d", "--firmware-c",
            str(tmp_path / f"{name}.c"), "--can", "A=bus", "--socket", str(socket),
            "--name", name, *extra])) for name, extra in (
                ("node", ["--isr-cycles", "tickISR=2000"]), ("listener", []))]
        assert kernel.wait(60) == 0, kernel.output
        for board in boards:
            assert board.wait(30) == 0, board.output
    import can

    from hil_tests.reference_wire import reference_frame_bits

    # 1 .. 9 ms (the one at 10 ms is the end's), each leaving 2,000 cycles (10 us at 200 MHz)
    # after its interrupt: the declared cost is the board's
    starts = [round(m.timestamp * 1e6) - reference_frame_bits(m) * 2
              for m in can.LogReader(str(log))]
    assert starts == [k * 1000 + 10 for k in range(1, 10)]


def test_emulate_takes_c_firmwares_options_for_c_firmware_only(tmp_path: Path) -> None:
    done = hil_bench("emulate", "--board", "f28335", "--firmware", "sampler", "--dbc",
                     str(tmp_path / "x.dbc"), "--can", "A=bus")
    assert done.returncode == 2 and "--dbc is for C firmware (--firmware-c)" in done.stderr
    (tmp_path / "node.c").write_text(timer_board(""))
    done = hil_bench("emulate", "--board", "f28335", "--firmware-c", str(tmp_path / "node.c"),
                     "--dbc", str(tmp_path / "missing.dbc"), "--can", "A=bus")
    assert done.returncode == 2 and "--dbc" in done.stderr and "no such file" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.realtime
def test_emulate_runs_a_c_board_on_a_python_can_bus_with_held_inputs(tmp_path: Path) -> None:
    """``hil-bench emulate --firmware-c ... --can A=udp_multicast:GROUP``: the board on a
    private kernel's line bridged to the bus; ``--param signal.NAME=VALUE`` holds its input
    (its ISR sends the input in tenths) from bus time 0; the bus hears its frames."""
    import itertools
    import random

    import can

    from hil_tests.helpers import heard_on

    (tmp_path / "node.c").write_text('#include "hil/signals.h"\n' + timer_board(
        "    uint16_t d[2] = {(uint16_t)(HIL_readInput(level) * 10 + 0.5), n++ & 0xFF};\n"
        "    CAN_sendMessage(CANA_BASE, 1, 2, d);\n",
        globals_="static uint16_t level;\n", setup='    level = HIL_openInput("level");\n'))
    group = f"239.78.{os.getpid() % 250 + 1}.{random.randint(1, 250)}"
    with can.Bus(interface="udp_multicast", channel=group) as outside, \
            heard_on(outside) as heard:
        done = hil_bench(  # (the firmware's 500 kbit/s: its line's, as python-can's)
            "emulate", "--board", "f28379d", "--firmware-c", tmp_path / "node.c", "--name",
            "Node", "--can", f"A=udp_multicast:{group}", "--param", "signal.Node.level=1.25",
            "--duration", "1", "--isr-cycles", "tickISR=2000", env={"CAN_BITRATE": "500000"})
    assert done.returncode == 0, done.stdout + done.stderr
    assert "runs in real time on udp_multicast" in done.stdout
    frames = [m for m in heard if m.arbitration_id == 0x100]
    assert 900 <= len(frames) <= 1001 and all(m.data[0] == 13 for m in frames)  # 1.25 V
    counters = [m.data[1] for m in frames]
    assert sum((b - a) % 256 == 1 for a, b in itertools.pairwise(counters)) >= 0.99 * len(frames)


@pytest.mark.parametrize(("extra", "env", "says"), [
    (["--can", "A=udp_multicast:239.78.0.1", "--socket", "/nonexistent.sock"], {},
     "--socket with C firmware on a python-can bus"),
    (["--can", "A=udp_multicast:239.78.0.1", "--param", "gain=2"], {},
     "--param gain: C firmware takes its parameters as --define"),
    (["--can", "A=bus", "--param", "signal.Node.level=1"], {},
     "--param signal.NAME=VALUE is for a C board on a python-can bus"),
    (["--can", "A=bus", "--can", "B=udp_multicast:239.78.0.1"], {},
     "give every module a real bus (INTERFACE:CHANNEL) or none"),
    (["--can", "A=udp_multicast:239.78.0.1"], {"CAN_BITRATE": "fast"},
     "CAN_BITRATE='fast': give bits a second"),
])
def test_emulate_of_c_firmware_on_a_bus_says_what_does_not_fit(
        tmp_path: Path, extra: list[str], env: dict[str, str], says: str) -> None:
    (tmp_path / "node.c").write_text(timer_board(""))
    done = hil_bench("emulate", "--board", "f28379d", "--firmware-c", str(tmp_path / "node.c"),
                     "--name", "Node", *extra, env=env)
    assert done.returncode == 2 and says in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
