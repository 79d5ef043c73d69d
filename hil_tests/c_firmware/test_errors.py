"""What a C firmware's mistakes give: one clear report each, before anything runs for what the
compiler finds, and naming the board, the call, its argument and the source line for what the
board finds while it runs; a crash names its signal and its ISR; an ISR that never returns is
the board hung, not the run."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from hil_tests.c_firmware.c_systems import HEAD, c_system, up
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board


def run(tmp_path: Path, source: str, **kwargs: object) -> tuple[int, str]:
    system = c_system(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)},
                      **kwargs)  # type: ignore[arg-type]
    done = up(system)
    return done.returncode, done.stdout + done.stderr


def test_a_compile_error_is_the_compilers_output_and_nothing_runs(tmp_path: Path) -> None:
    code, output = run(tmp_path, HEAD + "void main(void)\n{\n    int x = ;\n}\n")
    assert code == 2
    assert "Node.c:5:" in output and "error" in output, output  # file:line as gcc prints it
    assert "bus time" not in output  # nothing started


@pytest.mark.parametrize("call", ["CAN_transferMessage(CANA_BASE, 1, 1, true)",
                                  "EPWM_setTimeBasePeriod(0, 100)"])
def test_a_call_the_bench_does_not_emulate_fails_to_build_with_its_name(
        tmp_path: Path, call: str) -> None:
    code, output = run(tmp_path, HEAD + f"void main(void)\n{{\n    {call};\n}}\n")
    name = call.partition("(")[0]
    assert code == 2
    assert f"{name} is not emulated by hil-bench" in output, output


def test_a_function_nobody_defines_is_named(tmp_path: Path) -> None:
    code, output = run(tmp_path, HEAD + "void helper(void);\nvoid main(void)\n{\n"
                                        "    helper();\n}\n")
    assert code == 2
    assert "helper: not emulated by hil-bench, and not defined in the firmware's sources" in output


@pytest.mark.parametrize(("body", "expected"), [
    ("    uint16_t d[2] = {0};\n    CAN_sendMessage(CANA_BASE, 33, 2, d);\n",
     "CAN_sendMessage: message object 33: driverlib numbers them 1..32"),
    ("    uint16_t d[2] = {0};\n    CAN_sendMessage(CANA_BASE, 0, 2, d);\n",
     "CAN_sendMessage: message object 0: driverlib numbers them 1..32"),
    ("    uint16_t d[8];\n    CAN_readMessage(CANA_BASE, 5, d);\n    CAN_sendMessage(CANA_BASE, 5"
     ", 2, d);\n", "CAN_sendMessage: message object 5 is not set up"),
    ("    GPIO_writePin(200, 1);\n", "GPIO_writePin: GPIO 200: the TMS320F28379D has GPIO 0..168"),
    ("    CPUTimer_startTimer(0x1234);\n", "CPUTimer_startTimer: base 0x1234 is not a CPU timer"),
    ("    ESTOP0;\n", "ESTOP0: the firmware executed ESTOP0"),
    # C28x inline assembly as TI's examples write it
    ('    asm("");\n    asm("     ESTOP0");\n', "asm: the firmware executed ESTOP0"),
    ('    asm(" RPT #3 || NOP");\n', 'asm: " RPT #3 || NOP": C28x assembly does not run on the'),
])
def test_a_bad_argument_stops_the_board_with_the_call_and_its_source_line(
        tmp_path: Path, body: str, expected: str) -> None:
    code, output = run(tmp_path, timer_board(body))
    assert code != 0
    line = next(x for x in output.splitlines() if "firmware stopped at" in x)
    # the ISR's first line is line 5 of the source; the timer's first interrupt is at 1 ms
    assert line.startswith(f"board Node (TMS320F28379D): firmware stopped at {tmp_path}/Node.c:")
    assert "bus time 0.001000 s" in line and expected in line, line


def test_a_bit_rate_other_than_the_lines_stops_the_board_at_set_up(tmp_path: Path) -> None:
    source = timer_board(SEND_N).replace("DEVICE_SYSCLK_FREQ, 500000, 20",
                                         "DEVICE_SYSCLK_FREQ, 1000000, 20")
    code, output = run(tmp_path, source)
    assert code != 0
    assert "CAN_setBitRate: 1000000 bit/s, but line bus runs at 500000 bit/s" in output, output
    assert "bus time 0.000000 s" in output


def test_a_crash_in_an_isr_names_the_signal_and_the_isr(tmp_path: Path) -> None:
    code, output = run(tmp_path, timer_board("    *(volatile int *)NULL = n;\n"))
    assert code != 0
    assert ("board Node (TMS320F28379D): firmware crashed with SEGV in ISR tickISR at bus time "
            "0.001000 s") in output, output


def test_a_crashed_boards_run_keeps_its_log(tmp_path: Path) -> None:
    """The run goes on to its end when a board crashes: --log keeps what led to it."""
    crash = timer_board(SEND_N + "    if (n == 3) *(volatile int *)NULL = n;\n")
    system = c_system(tmp_path, {"Node": ("f28379d", crash), "Listener": ("f28379d", LISTENER)})
    log = tmp_path / "kept.blf"
    done = up(system, "--log", log)
    assert done.returncode != 0
    assert "firmware crashed with SEGV in ISR tickISR at bus time 0.003000 s" in done.stderr
    assert f"its log is kept in {log}" in done.stderr
    # the frames of the first two ISRs; the third's would have left at its end, which it
    # never reached
    assert [m.arbitration_id for m in can.LogReader(str(log))] == [0x100] * 2


def test_a_crash_in_main_is_named_so(tmp_path: Path) -> None:
    code, output = run(tmp_path, HEAD + "#include <stdlib.h>\nvoid main(void)\n{\n"
                                        "    abort();\n}\n")
    assert code != 0
    assert "firmware crashed with ABRT in main() at bus time 0.000000 s" in output, output


def test_an_isr_that_never_returns_is_the_board_hung(tmp_path: Path) -> None:
    source = timer_board("    for (;;) {\n    }\n")
    system = c_system(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)},
                      firmware={"hang_s": "0.5"})
    done = up(system)
    assert done.returncode != 0
    assert "board Node (TMS320F28379D): firmware hung in ISR tickISR: it ran for more than " \
           "0.5 s of wall time" in done.stdout + done.stderr


@pytest.mark.parametrize(("key", "value", "error"), [
    ("isr_cycles", "{ tickIsr = 10 }", "isr_cycles names tickIsr, which the firmware did not "
     "register with Interrupt_register (registered: tickISR)"),
    ("lock_step", '"yes"', "firmware.lock_step: must be bool, not 'yes'"),
    ("lock_step", "1", "firmware.lock_step: must be bool, not 1"),
    ("hang_s", "true", "firmware.hang_s: must be int or float, not True"),  # (a bool is no number)
], ids=["isr-not-registered", "lock-step-text", "lock-step-number", "hang-s-bool"])
def test_a_wrong_firmware_key_is_one_line(tmp_path: Path, key: str, value: str,
                                          error: str) -> None:
    system = c_system(tmp_path, {"Node": ("f28379d", timer_board(SEND_N)),
                                 "Listener": ("f28379d", LISTENER)}, firmware={key: value})
    done = up(system)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].endswith(error), done.stderr
