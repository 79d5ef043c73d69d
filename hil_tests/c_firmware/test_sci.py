"""The SCI of a C board, as TI's echo-back examples use it: a talker writes a message longer
than its transmit FIFO from main() (each write waits in bus time for room), a listener's
main() waits for each byte and reports it on CAN: every byte arrives at its stop bit's end,
back to back at the link's baud; a wrong baud rate is a framing error per byte; a blocking
write that cannot be met in an ISR stops the board with its source line."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import can
import pytest

from bench.errors import BenchError
from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import HEAD, firmware_table, frames
from hil_tests.c_firmware.firmware_snippets import LISTENER, TX_SETUP, timer_board
from hil_tests.reference_wire import reference_frame_bits

BAUD = 115_200
BYTE_NS = (10 * 10**9 + BAUD // 2) // BAUD  # 8N1: 10 bits (86,806 ns)
MESSAGE = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789.!"  # 4 FIFOs

SETUP = """    SCI_performSoftwareReset(SCIA_BASE);
    SCI_setConfig(SCIA_BASE, DEVICE_LSPCLK_FREQ, {baud}, (SCI_CONFIG_WLEN_8 |
                  SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE));
    SCI_resetChannels(SCIA_BASE);
    SCI_resetRxFIFO(SCIA_BASE);
    SCI_resetTxFIFO(SCIA_BASE);
    SCI_clearInterruptStatus(SCIA_BASE, SCI_INT_TXFF | SCI_INT_RXFF);
    SCI_enableFIFO(SCIA_BASE);
    SCI_enableModule(SCIA_BASE);
    SCI_performSoftwareReset(SCIA_BASE);
"""

TALKER = HEAD + f"""
static const char message[128] = "{MESSAGE.decode()}"; /* (128: 64 words of it) */

void main(void)
{{
    Device_init();
{SETUP.format(baud=BAUD)}    EINT;
    ERTM;
    uint16_t words[64];
    for (int i = 0; i < 64; i++) words[i] = (uint16_t)message[i];
    SCI_writeCharArray(SCIA_BASE, words, 64);
    for (;;) {{
    }}
}}
"""


def echo(baud: int = BAUD) -> str:
    """A listener that reports each byte it reads on CAN (0x200: its count and the byte), and
    stops if the SCI says a byte was garbled."""
    return HEAD + f"""
void main(void)
{{
    Device_init();
{TX_SETUP.format(tx_id=0x200, length=2)}    CAN_startModule(CANA_BASE);
{SETUP.format(baud=baud)}    EINT;
    ERTM;
    for (uint16_t n = 0;; n++) {{
        while (SCI_getRxFIFOStatus(SCIA_BASE) == SCI_FIFO_RX0) {{
        }}
        uint16_t byte = SCI_readCharBlockingFIFO(SCIA_BASE);
        uint16_t data[2] = {{n, byte}};
        CAN_sendMessage(CANA_BASE, 1, 2, data);
    }}
}}
"""


# a C28x-style string: a char array cast to uint16_t * (a C28x char is 16 bits)
WORDS = """    uint16_t words[64];
    for (int i = 0; i < 64; i++) words[i] = (uint16_t)message[i];
    SCI_writeCharArray(SCIA_BASE, words, 64);"""
CHAR_TALKER = TALKER.replace(WORDS, "    SCI_writeCharArray(SCIA_BASE, (uint16_t *)message, 64);")


def run(directory: Path, talker: str, listener: str, duration: float = 0.01,
        talker_keys: dict[str, str] | None = None) -> Any:
    directory.mkdir(parents=True, exist_ok=True)
    text = [f'name = "sci-test"\nduration = {duration}\n\n[[line]]\nname = "bus"\n'
            f'bitrate = 1000000\n\n[[serial]]\nname = "uart"\nbaud = {BAUD}\n']
    for name, source in (("Talker", talker), ("Echo", listener), ("Ack", LISTENER)):
        # (the line at 1 Mbit/s: a report's frame is shorter than a byte at 115,200 baud)
        (directory / f"{name}.c").write_text(source.replace(", 500000,", ", 1000000,"))
        sci = 'sci = { A = "uart" }\n' if name != "Ack" else ""
        keys = (talker_keys or {}) if name == "Talker" else {}
        text.append(f'[[board]]\nname = "{name}"\nmodel = "f28379d"\ncan = {{ A = "bus" }}\n'
                    f"{sci}firmware = {firmware_table([f'{name}.c'], **keys)}\n")
    (directory / "system.toml").write_text("\n".join(text))
    (directory / "run").mkdir()
    return run_system(load_system(directory / "system.toml"), directory / "run")


def report_start(end: int, data: bytes) -> int:
    """A report frame's start (ns): its end less its wire time at 1 Mbit/s."""
    return end - 1000 * reference_frame_bits(can.Message(arbitration_id=0x200, data=data,
                                                         is_extended_id=False))


def test_a_message_longer_than_the_fifo_arrives_back_to_back_at_the_baud(tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), TALKER, echo())
        reports = [m for m in frames(done.log_path) if m[1] == 0x200]
        # the talker refills its FIFO as each stop bit ends: byte k ends at (k + 1) bytes' time;
        # the listener, woken by it, reads it and reports it at once (1 Mbit/s: 1 us a bit)
        assert [bytes(data) for _, _, data, _ in reports] == [bytes((k, b)) for k, b in
                                                              enumerate(MESSAGE)]
        starts = [report_start(end, data) for end, _, data, _ in reports]
        # (python-can reads the log's ns as float seconds: 1 ns of rounding either way)
        assert [abs(start - (k + 1) * BYTE_NS) <= 1 for k, start in enumerate(starts)] == \
            [True] * 64
        echo_report = done.boards["Echo"]["sci"]["A"]
        assert echo_report == {"received": 64, "overruns": 0, "framing_errors": 0}
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


def test_a_c28x_char_string_is_sent_whole_with_byte_arrays(tmp_path: Path) -> None:
    assert CHAR_TALKER != TALKER
    received = []
    for keys in ({}, {"defines": '{ HIL_SCI_BYTE_ARRAYS = "1" }'}):
        done = run(tmp_path / str(len(keys)), CHAR_TALKER, echo(), talker_keys=keys)
        received.append(bytes(data[1] for _, can_id, data, _ in frames(done.log_path)
                              if can_id == 0x200))
    # as uint16_t words, the host's 8-bit chars pair up: every other one goes out; as bytes,
    # the message whole
    assert received[0][:16] == MESSAGE[0:32:2]
    assert received[1] == MESSAGE


def test_a_listener_at_the_wrong_baud_rate_counts_a_framing_error_a_byte(tmp_path: Path) -> None:
    done = run(tmp_path, TALKER, echo(baud=9600))
    assert done.boards["Echo"]["sci"]["A"] == {"received": 0, "overruns": 0,
                                               "framing_errors": 64}
    assert not [m for m in frames(done.log_path) if m[1] == 0x200]


# an ISR that writes 20 bytes with the blocking call: its FIFO holds 16
FLOODER = timer_board(
    "    for (int i = 0; i < 20; i++) SCI_writeCharBlockingFIFO(SCIA_BASE, 'x');\n",
    setup=SETUP.format(baud=BAUD))


def test_a_blocking_write_an_isr_cannot_finish_stops_the_board(tmp_path: Path) -> None:
    with pytest.raises(BenchError) as failed:
        run(tmp_path, FLOODER, echo())
    # (the 17th byte of the first interrupt's: at 1 ms, on the ISR's line)
    assert re.search(r"Talker exited with code 3:\nboard Talker \(TMS320F28379D\): firmware "
                     r"stopped at \S+/Talker\.c:7, bus time 0\.001000 s: "
                     r"SCI_writeCharBlockingFIFO: SCI-A's transmit FIFO is full in an ISR",
                     str(failed.value))


def test_autobaud_waits_for_an_a_and_then_receives_at_the_links_rate(tmp_path: Path) -> None:
    """TI's SCI examples built with AUTOBAUD: an SCI set to 9,600 baud on a 115,200 link
    locks its rate at the first 'A' or 'a' (SCI_lockAutobaud, in main() before EINT, as they
    call it); the bytes before it are not received, the 'A' and every byte after it are."""
    talker = TALKER.replace(MESSAGE.decode(), "xyz" + MESSAGE.decode()[:61])
    listener = echo(baud=9600).replace("    EINT;", "    SCI_lockAutobaud(SCIA_BASE);\n    EINT;")
    done = run(tmp_path, talker, listener)
    reports = [m for m in frames(done.log_path) if m[1] == 0x200]
    assert [bytes(data) for _, _, data, _ in reports] == [bytes((k, b)) for k, b in
                                                          enumerate(MESSAGE[:61])]
    # the 'A' is the talker's 4th byte: it ends 4 bytes' time in, and is read then
    starts = [report_start(end, data) for end, _, data, _ in reports]
    assert [abs(start - (k + 4) * BYTE_NS) <= 1 for k, start in enumerate(starts)] == \
        [True] * 61
    assert done.boards["Echo"]["sci"]["A"] == {"received": 61, "overruns": 0,
                                               "framing_errors": 0}


def test_autobaud_on_the_loopback_stops_the_board(tmp_path: Path) -> None:
    listener = echo().replace("    SCI_enableModule(SCIA_BASE);\n",
                              "    SCI_enableModule(SCIA_BASE);\n"
                              "    SCI_enableLoopback(SCIA_BASE);\n"
                              "    SCI_lockAutobaud(SCIA_BASE);\n", 1)
    with pytest.raises(BenchError) as caught:
        run(tmp_path, TALKER, listener)
    assert "SCI_lockAutobaud" in str(caught.value) and "needs a wired link" in str(caught.value)
