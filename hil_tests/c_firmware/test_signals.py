"""A C board's plant I/O (hil/signals.h): it reads the kernel's I/O signals a Python board
publishes, with sample-and-hold in bus time, and its outputs reach a Python board from the
end of the ISR that wrote them; a value written twice is sent once; misuse stops the board
with one line."""

from __future__ import annotations

import struct
from pathlib import Path

from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import frames, up
from hil_tests.c_firmware.firmware_snippets import timer_board

PLANT = '''
def plant(board):
    """Publishes level = k at k + 0.5 ms; echoes the C board's output on 0x300 at 0.7 ms
    into each ms, and at 0.1 ms on 0x301."""
    board.outputs.bind("level", "Plant.level")
    board.inputs.bind("twice", "Echo.twice")
    can = board.can_module("A")
    can.configure_tx(0, 0x300)
    can.configure_tx(1, 0x301)
    k = [0]

    def publish():
        board.outputs.write(board.node.now, "level", float(k[0]))
        k[0] += 1

    def echo(mailbox=0):
        try:
            value = board.inputs.get("twice")
        except ConfigError:  # (no value published yet)
            value = -1.0
        can.transmit(mailbox, struct.pack("<d", value))

    board.timer("publish", 1_000_000, publish, 100, first_ns=500_000)
    board.timer("echo", 1_000_000, echo, 100, first_ns=1_700_000)
    board.timer("early", 1_000_000, lambda: echo(1), 100, first_ns=1_100_000)
'''

C_GLOBALS = '#include "hil/signals.h"\nstatic uint16_t level, twice;\n'
C_SETUP = '    level = HIL_openInput("Plant.level");\n    twice = HIL_openOutput("twice");\n'
# at each ms: the level published half a ms before, sent, and twice it written
C_ISR = ("    double v = HIL_readInput(level);\n"
         "    int16_t raw = (int16_t)v;\n"
         "    uint16_t data[2] = {(uint16_t)(raw & 0xFF), (uint16_t)(raw >> 8)};\n"
         "    CAN_sendMessage(CANA_BASE, 1, 2, data);\n"
         "    HIL_writeOutput(twice, 2.0 * v);\n")


def system(directory: Path, isr: str = C_ISR, setup: str = C_SETUP) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "plant_fw.py").write_text(
        "import struct\n\nfrom bench.errors import ConfigError\n" + PLANT)
    (directory / "Echo.c").write_text(timer_board(isr, globals_=C_GLOBALS, setup=setup))
    path = directory / "system.toml"
    path.write_text(
        'name = "signals"\nduration = 0.01\npythonpath = ["."]\n\n'
        '[[line]]\nname = "bus"\nbitrate = 500000\n\n'
        '[[board]]\nname = "Plant"\nmodel = "f28335"\nfirmware = "plant_fw:plant"\n'
        'can = { A = "bus" }\n\n'
        '[[board]]\nname = "Echo"\nmodel = "f28379d"\ncan = { A = "bus" }\n'
        'firmware = { c = ["Echo.c"], isr_cycles = { tickISR = 30000 } }\n')
    return path


def test_a_c_board_reads_the_plants_signals_and_its_outputs_reach_the_plant(
        tmp_path: Path) -> None:
    done = run_system(load_system(system(tmp_path)), tmp_path)
    log = frames(done.log_path)
    # the C board's ISR at k ms (k = 1..9) sees the level published at k - 0.5 ms: k - 1
    sent = [int.from_bytes(data[:2], "little", signed=True) for _, i, data, _ in log
            if i == 0x100]
    assert sent == list(range(9))
    # its output holds from its ISR's end (k ms + 200 us: 30,000 cycles at 150 MHz) on: the
    # plant's echo at k + 0.7 ms reads 2 (k - 1)
    echoed = [struct.unpack("<d", data)[0] for _, i, data, _ in log if i == 0x300]
    assert echoed == [2.0 * k for k in range(9)]
    # ...and not before: at k + 0.1 ms the plant reads the previous ISR's value
    early = [struct.unpack("<d", data)[0] for _, i, data, _ in log if i == 0x301]
    assert early == [-1.0] + [2.0 * k for k in range(8)]


def test_a_value_written_twice_is_published_once(tmp_path: Path) -> None:
    isr = ("    HIL_writeOutput(twice, 1.0);\n    HIL_writeOutput(twice, 1.0);\n"
           "    uint16_t data[1] = {n++};\n    CAN_sendMessage(CANA_BASE, 1, 1, data);\n")
    done = run_system(load_system(system(tmp_path, isr=isr)), tmp_path)
    echoed = [struct.unpack("<d", data)[0] for _, i, data, _ in frames(done.log_path)
              if i == 0x300]
    assert echoed == [1.0] * 9
    silent = "    uint16_t data[1] = {n++};\n    CAN_sendMessage(CANA_BASE, 1, 1, data);\n"
    quiet = run_system(load_system(system(tmp_path / "quiet", isr=silent)), tmp_path / "quiet")
    # nine ISRs wrote it twice each: one update more than a run that never writes it
    assert done.kernel["signals"]["updates"] == quiet.kernel["signals"]["updates"] + 1


def test_reading_an_input_before_it_has_a_value_stops_the_board_at_its_line(
        tmp_path: Path) -> None:
    # the plant has not published anything at set-up
    setup = C_SETUP + "    (void)HIL_readInput(level);\n"
    result = up(system(tmp_path, setup=setup))
    assert result.returncode != 0
    assert "Echo.c:" in result.stderr
    assert "HIL_readInput: input 0 (signal Plant.level) has no value yet" in result.stderr
    assert "Traceback" not in result.stderr


def test_opening_a_signal_after_eint_stops_the_board(tmp_path: Path) -> None:
    isr = '    (void)HIL_openInput("late");\n'
    result = up(system(tmp_path, isr=isr))
    assert result.returncode != 0
    assert ("HIL_openInput: signal 'late': open inputs and outputs at set-up, before the "
            "first EINT") in result.stderr
