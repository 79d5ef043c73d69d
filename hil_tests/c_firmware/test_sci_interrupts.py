"""The SCI's interrupts and its loopback on a C board, as TI's SCI examples use them: a
transmit ISR that refills its FIFO whenever it comes down to its level and a receive ISR at
its level, on the internal loopback of a lone SCI; a receive interrupt per FIFO level (or per
byte, without the FIFOs) from a wired link; a polling main() on the loopback. Every byte ends
10 bit times after the one before it; every ISR starts at the byte end that set its flag."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from hil_tests.c_firmware.c_systems import HEAD, frames, isr, run
from hil_tests.c_firmware.firmware_snippets import LISTENER, TX_SETUP
from hil_tests.c_firmware.test_sci import BYTE_NS, MESSAGE, TALKER
from hil_tests.c_firmware.test_sci import run as run_on_link
from hil_tests.reference_wire import reference_frame_bits

# 9,600 baud from LSPCLK (50 MHz): BRR = 650, 9,600.6 baud, which the model takes as 9,600
LOOP_BYTE_NS = (10 * 10**9 + 4800) // 9600
ISR_NS = 5000  # 1,000 cycles at 200 MHz

CONFIG = """    SCI_setConfig(SCIA_BASE, DEVICE_LSPCLK_FREQ, 9600, (SCI_CONFIG_WLEN_8 |
                  SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE));
    SCI_enableModule(SCIA_BASE);
    SCI_enableLoopback(SCIA_BASE);
    SCI_resetChannels(SCIA_BASE);
    SCI_enableFIFO(SCIA_BASE);
"""


def loopback_pairs(clear_txff: bool = True) -> str:
    """Pairs (k, k + 1) sent by the transmit ISR at FIFO level 2, read back by the receive
    ISR at level 2, each pair reported on CAN (0x300: its count and the pair)."""
    clear = "    SCI_clearInterruptStatus(SCIA_BASE, SCI_INT_TXFF);\n" if clear_txff else ""
    return HEAD + f"""
static uint16_t sent[2] = {{0, 1}}, pairs;

__interrupt void txISR(void)
{{
    SCI_writeCharArray(SCIA_BASE, sent, 2);
    sent[0] = (sent[0] + 1) & 0xFF;
    sent[1] = (sent[1] + 1) & 0xFF;
{clear}    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}}

__interrupt void rxISR(void)
{{
    uint16_t got[2];
    SCI_readCharArray(SCIA_BASE, got, 2);
    uint16_t data[3] = {{pairs & 0xFF, got[0], got[1]}};
    CAN_sendMessage(CANA_BASE, 1, 3, data);
    pairs++;
    SCI_clearOverflowStatus(SCIA_BASE);
    SCI_clearInterruptStatus(SCIA_BASE, SCI_INT_RXFF);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
    Example_PassCount++;
}}

void main(void)
{{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
{TX_SETUP.format(tx_id=0x300, length=3)}    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_SCIA_RX, rxISR);
    Interrupt_register(INT_SCIA_TX, txISR);
{CONFIG}    SCI_enableInterrupt(SCIA_BASE, SCI_INT_RXFF | SCI_INT_TXFF);
    SCI_disableInterrupt(SCIA_BASE, SCI_INT_RXERR);
    SCI_setFIFOInterruptLevel(SCIA_BASE, SCI_FIFO_TX2, SCI_FIFO_RX2);
    SCI_performSoftwareReset(SCIA_BASE);
    SCI_resetTxFIFO(SCIA_BASE);
    SCI_resetRxFIFO(SCIA_BASE);
    Interrupt_enable(INT_SCIA_RX);
    Interrupt_enable(INT_SCIA_TX);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
    EINT;
    ERTM;
    for (;;) {{
    }}
}}
"""


def start(end: int, data: bytes, can_id: int = 0x300, bitrate: int = 500_000) -> int:
    """A frame's start (ns): its end less its wire time."""
    bits = reference_frame_bits(can.Message(arbitration_id=can_id, data=data,
                                            is_extended_id=False))
    return end - bits * 10**9 // bitrate


def test_the_fifo_interrupts_keep_a_loopback_busy_and_read_it_pair_by_pair(
        tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", loopback_pairs()),
                                             "Listener": ("f28379d", LISTENER)})
        reports = [(end, data) for end, can_id, data, _ in frames(done.log_path)
                   if can_id == 0x300]
        # the transmit ISR ran at EINT (its FIFO empty, below level 2) and at once again (2
        # bytes: still at its level), then whenever its FIFO came down to 2: the wire never
        # idles, byte j ends at the first ISR's end plus (j + 1) byte times
        assert [data for _, data in reports] == [bytes((k, k, k + 1)) for k in
                                                 range(len(reports))]
        assert len(reports) == 47  # (0.1 s of 2.08 ms pairs)
        # the receive ISR starts at its pair's second byte's end; its frame leaves at its end
        assert [abs(start(end, data) - (ISR_NS + 2 * (k + 1) * LOOP_BYTE_NS + ISR_NS)) <= 1
                for k, (end, data) in enumerate(reports)] == [True] * len(reports)
        rx, tx = isr(done, "Node", "rxISR"), isr(done, "Node", "txISR")
        assert rx["lost"] == tx["lost"] == 0
        assert tx["runs"] == rx["runs"] + 2  # (two pairs ahead: the FIFO holds 4 at most)
        # (TI's examples count in device.c's watch variables: the report shows them)
        assert done.boards["Node"]["example"] == {"pass_count": rx["runs"], "fail": 0}
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


def test_a_transmit_isr_that_does_not_clear_its_flag_is_not_interrupted_again(
        tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", loopback_pairs(clear_txff=False)),
                          "Listener": ("f28379d", LISTENER)})
    # TXFF stays set: its line never rises again, whatever its FIFO's level does
    assert isr(done, "Node", "txISR")["runs"] == 1
    assert [data for _, can_id, data, _ in frames(done.log_path) if can_id == 0x300] == \
        [bytes((0, 0, 1))]


def receiver(fifo: bool) -> str:
    """A receive ISR at RXFF level 4 (or RXRDY, without the FIFOs) that reports what it read
    (0x200: its count, the first byte and the last; a 3-byte frame is shorter than a byte
    at 115,200 baud)."""
    mode = ("    SCI_enableFIFO(SCIA_BASE);\n    SCI_setFIFOInterruptLevel(SCIA_BASE, "
            "SCI_FIFO_TX0, SCI_FIFO_RX4);\n    SCI_enableInterrupt(SCIA_BASE, SCI_INT_RXFF);\n"
            if fifo else
            "    SCI_disableFIFO(SCIA_BASE);\n"
            "    SCI_enableInterrupt(SCIA_BASE, SCI_INT_RXRDY_BRKDT);\n")
    return HEAD + f"""
static uint16_t reads;

__interrupt void rxISR(void)
{{
    uint16_t n = {"SCI_getRxFIFOStatus(SCIA_BASE)" if fifo else "1"}, first = 0, last = 0;
    for (uint16_t i = 0; i < n; i++) {{
        last = SCI_readCharNonBlocking(SCIA_BASE);
        if (i == 0) first = last;
    }}
    uint16_t data[3] = {{reads & 0xFF, first, last}};
    CAN_sendMessage(CANA_BASE, 1, 3, data);
    reads++;
    SCI_clearInterruptStatus(SCIA_BASE, SCI_INT_RXFF);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}}

void main(void)
{{
    Device_init();
    Interrupt_initModule();
{TX_SETUP.format(tx_id=0x200, length=3)}    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_SCIA_RX, rxISR);
    SCI_setConfig(SCIA_BASE, DEVICE_LSPCLK_FREQ, 115200, (SCI_CONFIG_WLEN_8 |
                  SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE));
    SCI_enableModule(SCIA_BASE);
{mode}    Interrupt_enable(INT_SCIA_RX);
    EINT;
    for (;;) {{
    }}
}}
"""


@pytest.mark.parametrize(("fifo", "per_interrupt"), [(True, 4), (False, 1)])
def test_a_receive_interrupt_comes_at_the_byte_that_reaches_its_level(
        tmp_path: Path, fifo: bool, per_interrupt: int) -> None:
    done = run_on_link(tmp_path, TALKER, receiver(fifo))
    reports = [(end, data) for end, can_id, data, _ in frames(done.log_path) if can_id == 0x200]
    chunks = [MESSAGE[i:i + per_interrupt] for i in range(0, 64, per_interrupt)]
    # the talker's byte j ends at (j + 1) byte times; the ISR reads what reached its level
    assert [data for _, data in reports] == [bytes((k, c[0], c[-1]))
                                             for k, c in enumerate(chunks)]
    expected = [(k + 1) * per_interrupt * BYTE_NS + ISR_NS for k in range(len(chunks))]
    assert [abs(start(end, data, 0x200, 1_000_000) - at) <= 1
            for (end, data), at in zip(reports, expected, strict=True)] == [True] * len(chunks)
    assert done.boards["Echo"]["sci"]["A"] == {"received": 64, "overruns": 0, "framing_errors": 0}


POLLING_LOOPBACK = HEAD + f"""
void main(void)
{{
    Device_init();
{TX_SETUP.format(tx_id=0x300, length=2)}    CAN_startModule(CANA_BASE);
{CONFIG}    EINT;
    uint16_t sent = 0, echoes = 0;
    for (;;) {{
        SCI_writeCharNonBlocking(SCIA_BASE, sent);
        while (SCI_getRxFIFOStatus(SCIA_BASE) == SCI_FIFO_RX0) {{
        }}
        if (SCI_readCharBlockingFIFO(SCIA_BASE) != sent) ESTOP0;
        sent = (sent + 1) & 0xFF;
        if (++echoes % 16 == 0) {{
            uint16_t data[2] = {{echoes / 16, sent}};
            CAN_sendMessage(CANA_BASE, 1, 2, data);
        }}
    }}
}}
"""


def test_a_polling_main_reads_each_byte_back_at_its_stop_bits_end(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", POLLING_LOOPBACK),
                          "Listener": ("f28379d", LISTENER)})
    reports = [(end, data) for end, can_id, data, _ in frames(done.log_path) if can_id == 0x300]
    # the loop writes a byte, is woken as it arrives (one byte time later), writes the next
    assert [data for _, data in reports] == [bytes((j + 1, 16 * (j + 1) & 0xFF))
                                             for j in range(5)]
    assert [abs(start(end, data) - 16 * (j + 1) * LOOP_BYTE_NS) <= 1
            for j, (end, data) in enumerate(reports)] == [True] * 5


# at 9,600 baud on a 115,200-baud link every byte is garbled: RXERR interrupts, the ISR reads
# the errors and clears them with a software reset (0x200: its count, SCI_getRxStatus, the
# error flags of SCI_getInterruptStatus), so the next garbled byte interrupts again
GARBLED = HEAD + f"""
static uint16_t errors;

__interrupt void rxISR(void)
{{
    uint16_t status = SCI_getRxStatus(SCIA_BASE);
    uint32_t flags = SCI_getInterruptStatus(SCIA_BASE) & (SCI_INT_RXERR | SCI_INT_FE | SCI_INT_OE);
    uint16_t data[3] = {{errors & 0xFF, status, (uint16_t)flags}};
    CAN_sendMessage(CANA_BASE, 1, 3, data);
    errors++;
    SCI_performSoftwareReset(SCIA_BASE);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}}

void main(void)
{{
    Device_init();
    Interrupt_initModule();
{TX_SETUP.format(tx_id=0x200, length=3)}    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_SCIA_RX, rxISR);
    SCI_setConfig(SCIA_BASE, DEVICE_LSPCLK_FREQ, 9600, (SCI_CONFIG_WLEN_8 |
                  SCI_CONFIG_STOP_ONE | SCI_CONFIG_PAR_NONE));
    SCI_enableModule(SCIA_BASE);
    SCI_enableFIFO(SCIA_BASE);
    SCI_enableInterrupt(SCIA_BASE, SCI_INT_RXERR);
    Interrupt_enable(INT_SCIA_RX);
    EINT;
    for (;;) {{
    }}
}}
"""


def test_a_receive_error_interrupts_until_a_software_reset_clears_it(tmp_path: Path) -> None:
    done = run_on_link(tmp_path, TALKER, GARBLED)
    reports = [(end, data) for end, can_id, data, _ in frames(done.log_path) if can_id == 0x200]
    # each garbled byte sets the framing error (SCI_RXSTATUS_FRAMING | _ERROR) and RXERR with
    # FE; the reset clears them, and the next byte's end interrupts again
    assert [data for _, data in reports] == [bytes((k, 0x90, 0x21)) for k in range(64)]
    expected = [(k + 1) * BYTE_NS + ISR_NS for k in range(64)]
    assert [abs(start(end, data, 0x200, 1_000_000) - at) <= 1
            for (end, data), at in zip(reports, expected, strict=True)] == [True] * 64
    assert done.boards["Echo"]["sci"]["A"]["framing_errors"] == 64
