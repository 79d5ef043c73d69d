"""The SPI's interrupts without its FIFOs, as driverlib names them: SPI_INT_RX_DATA_TX_EMPTY
(the chip's INT_FLAG: a word came into SPIRXBUF) and SPI_INT_RX_OVERRUN (one came before the
last was read, and took its place), both on the module's RX line. A receive ISR that reads
each word of the internal loopback and writes the next keeps the shifter going one word and
one ISR at a time; a word nobody reads is overrun by the next, and the overrun's ISR starts at
that word's end. At 100 kHz a 16-bit word takes 160 us."""

from __future__ import annotations

from pathlib import Path

import can

from hil_tests.c_firmware.c_systems import HEAD, frames, isr, run
from hil_tests.c_firmware.firmware_snippets import LISTENER, TX_SETUP
from hil_tests.c_firmware.test_sci_interrupts import ISR_NS, start
from hil_tests.c_firmware.test_spi_fifo import SETUP, WORD_NS
from hil_tests.reference_wire import reference_frame_bits

NO_FIFO = SETUP.replace("    SPI_enableFIFO(SPIA_BASE);\n", "")


def board(isr_body: str, enable: str, main_body: str, length: int) -> str:
    """A lone loopback SPI-A without FIFOs, ``enable``'s interrupts on its RX line served by
    ``rxISR`` (``isr_body``), which reports on CAN (0x300, ``length`` bytes)."""
    return HEAD + f"""
static uint16_t count;

__interrupt void rxISR(void)
{{
{isr_body}    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP6);
}}

void main(void)
{{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
{TX_SETUP.format(tx_id=0x300, length=length)}    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_SPIA_RX, rxISR);
{NO_FIFO}    SPI_enableInterrupt(SPIA_BASE, {enable});
    Interrupt_enable(INT_SPIA_RX);
    EINT;
    ERTM;
{main_body}    for (;;) {{
    }}
}}
"""


CHAIN = """    uint16_t word = SPI_readDataBlockingNonFIFO(SPIA_BASE);
    uint16_t flags = SPI_getInterruptStatus(SPIA_BASE);
    uint16_t data[2] = {word & 0xFF, flags}; /* (2 bytes: a frame within one period) */
    CAN_sendMessage(CANA_BASE, 1, 2, data);
    count++;
    SPI_writeDataBlockingNonFIFO(SPIA_BASE, 0x300 + count);
"""


def test_each_word_read_in_its_receive_isr_starts_the_next(tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        source = board(CHAIN, "SPI_INT_RX_DATA_TX_EMPTY",
                       "    SPI_writeDataBlockingNonFIFO(SPIA_BASE, 0x300);\n", 2)
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", source),
                                             "Listener": ("f28379d", LISTENER)})
        reports = [(end, data) for end, can_id, data, _ in frames(done.log_path)
                   if can_id == 0x300]
        # every word came back, in order, and reading it cleared INT_FLAG (no OVERRUN either)
        assert [data for _, data in reports] == [
            bytes(((0x300 + k) & 0xFF, 0))
            for k in range(len(reports))]
        # word 0 went out from main() at 0; each ISR starts at its word's end and the next
        # word at the ISR's end: ISR k ends (k + 1) x (word + ISR)
        assert [abs(start(end, data) - (k + 1) * (WORD_NS + ISR_NS)) <= 1
                for k, (end, data) in enumerate(reports)] == [True] * len(reports)
        frame_ns = reference_frame_bits(can.Message(arbitration_id=0x300, data=bytes(2),
                                                    is_extended_id=False)) * 10**9 // 500_000
        ended = [k for k in range(1000) if (k + 1) * (WORD_NS + ISR_NS) + frame_ns <= 10**8]
        assert len(reports) == len(ended)
        assert isr(done, "Node", "rxISR")["lost"] == 0
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


OVERRUN = """    uint16_t flags = SPI_getInterruptStatus(SPIA_BASE);
    uint16_t word = SPI_readDataNonBlocking(SPIA_BASE);
    SPI_clearInterruptStatus(SPIA_BASE, SPI_INT_RX_OVERRUN);
    uint16_t data[4] = {count++, flags, word & 0xFF, SPI_getInterruptStatus(SPIA_BASE)};
    CAN_sendMessage(CANA_BASE, 1, 4, data);
"""


def test_a_word_nobody_read_is_overrun_and_the_overrun_isr_starts_at_the_next_end(
        tmp_path: Path) -> None:
    source = board(OVERRUN, "SPI_INT_RX_OVERRUN",
                   "    SPI_writeDataNonBlocking(SPIA_BASE, 0x11);\n"
                   "    SPI_writeDataNonBlocking(SPIA_BASE, 0x22);\n", 4)
    done = run(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)})
    reports = [(end, data) for end, can_id, data, _ in frames(done.log_path) if can_id == 0x300]
    # word 0x11 came at 160 us and raised nothing (only OVERRUN is enabled); 0x22 took its
    # place at 320 us: OVERRUN and INT_FLAG; the ISR read 0x22, cleared OVERRUN and left
    # nothing set (the read took the word); it ran once
    assert [data for _, data in reports] == [bytes((0, 0x03, 0x22, 0))]
    assert abs(start(*reports[0]) - (2 * WORD_NS + ISR_NS)) <= 1


def test_clearing_int_flag_drops_the_word_not_read(tmp_path: Path) -> None:
    """driverlib clears SPI_INT_RX_DATA_TX_EMPTY with the module's software reset: the word
    waiting in SPIRXBUF is gone, and the next interrupt is the next word's."""
    body = """    uint16_t flags = SPI_getInterruptStatus(SPIA_BASE);
    SPI_clearInterruptStatus(SPIA_BASE, SPI_INT_RX_DATA_TX_EMPTY);
    uint16_t data[4] = {count++, flags, SPI_getInterruptStatus(SPIA_BASE), 0};
    CAN_sendMessage(CANA_BASE, 1, 4, data);
"""
    source = board(body, "SPI_INT_RX_DATA_TX_EMPTY",
                   "    SPI_writeDataNonBlocking(SPIA_BASE, 0x11);\n"
                   "    DEVICE_DELAY_US(1000);\n"
                   "    SPI_writeDataNonBlocking(SPIA_BASE, 0x22);\n", 4)
    done = run(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)})
    reports = [(end, data) for end, can_id, data, _ in frames(done.log_path) if can_id == 0x300]
    assert [data for _, data in reports] == [bytes((0, 0x02, 0, 0)), bytes((1, 0x02, 0, 0))]
    assert abs(start(*reports[1]) - (1_000_000 + WORD_NS + ISR_NS)) <= 1
