"""The SPI's FIFOs and interrupts on a C board, as TI's SPI FIFO examples use them: a transmit
ISR that refills its FIFO whenever it comes down to its level and a receive ISR at its level,
on the internal loopback; a main() that writes and reads blocking, in bus time; a receive
FIFO that overflows; and the calls that cannot be met, one line each. At 100 kHz a 16-bit
word takes 160 us, and the words go out back to back while the CPU goes on."""

from __future__ import annotations

from pathlib import Path

from hil_tests.c_firmware.c_systems import HEAD, c_system, frames, isr, run, up
from hil_tests.c_firmware.firmware_snippets import LISTENER, TX_SETUP
from hil_tests.c_firmware.test_sci_interrupts import ISR_NS, start

WORD_NS = 16 * 10**9 // 100_000  # 160 us

SETUP = """    SPI_setConfig(SPIA_BASE, DEVICE_LSPCLK_FREQ, SPI_PROT_POL0PHA0, SPI_MODE_MASTER,
                  100000, 16);
    SPI_enableLoopback(SPIA_BASE);
    SPI_enableFIFO(SPIA_BASE);
    SPI_resetTxFIFO(SPIA_BASE);
    SPI_resetRxFIFO(SPIA_BASE);
    SPI_enableModule(SPIA_BASE);
"""


def loopback_pairs() -> str:
    """Pairs (2k, 2k + 1) written by the transmit ISR at TXFF level 2, read back by the
    receive ISR at RXFF level 2, each pair reported on CAN (0x300: its count and the pair)."""
    return HEAD + f"""
static uint16_t next, pairs;

__interrupt void txISR(void)
{{
    SPI_writeDataNonBlocking(SPIA_BASE, next);
    SPI_writeDataNonBlocking(SPIA_BASE, next + 1);
    next += 2;
    SPI_clearInterruptStatus(SPIA_BASE, SPI_INT_TXFF);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP6);
}}

__interrupt void rxISR(void)
{{
    uint16_t a = SPI_readDataNonBlocking(SPIA_BASE), b = SPI_readDataNonBlocking(SPIA_BASE);
    uint16_t data[3] = {{pairs & 0xFF, a & 0xFF, b & 0xFF}};
    CAN_sendMessage(CANA_BASE, 1, 3, data);
    pairs++;
    SPI_clearInterruptStatus(SPIA_BASE, SPI_INT_RXFF);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP6);
}}

void main(void)
{{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
{TX_SETUP.format(tx_id=0x300, length=3)}    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_SPIA_RX, rxISR);
    Interrupt_register(INT_SPIA_TX, txISR);
{SETUP}    SPI_setFIFOInterruptLevel(SPIA_BASE, SPI_FIFO_TX2, SPI_FIFO_RX2);
    SPI_enableInterrupt(SPIA_BASE, SPI_INT_RXFF | SPI_INT_TXFF);
    Interrupt_enable(INT_SPIA_RX);
    Interrupt_enable(INT_SPIA_TX);
    EINT;
    ERTM;
    for (;;) {{
    }}
}}
"""


def test_the_fifo_interrupts_keep_the_loopback_busy_and_read_it_pair_by_pair(
        tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", loopback_pairs()),
                                             "Listener": ("f28379d", LISTENER)})
        reports = [(end, data) for end, can_id, data, _ in frames(done.log_path)
                   if can_id == 0x300]
        # each pair comes back whole and in order
        assert [data for _, data in reports] == [
            bytes((k & 0xFF, 2 * k & 0xFF, (2 * k + 1) & 0xFF)) for k in range(len(reports))]
        # the transmit ISR ran at EINT (an empty FIFO is below level 2) and at once again,
        # then whenever the FIFO came down to 2: the shifter never idles, word j ends at the
        # first ISR's end plus (j + 1) word times; the receive ISR starts at its pair's
        # second word's end, and its frame leaves at its end
        assert len(reports) == 312  # (0.1 s of 320 us pairs, less the first)
        # (to 1 ns: the log's timestamps are floats in seconds)
        assert [abs(start(end, data) - (ISR_NS + 2 * (k + 1) * WORD_NS + ISR_NS)) <= 1
                for k, (end, data) in enumerate(reports)] == [True] * len(reports)
        rx, tx = isr(done, "Node", "rxISR"), isr(done, "Node", "txISR")
        assert rx["lost"] == tx["lost"] == 0
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


def blocking_main(words: int, then: str = "") -> str:
    """main() writes ``words`` words blocking and reads them back blocking, then reports on
    CAN (0x301): how many came back right, the bus time it took (us) and the FIFO's status."""
    return HEAD + f"""
void main(void)
{{
    Device_init();
{TX_SETUP.format(tx_id=0x301, length=6)}    CAN_startModule(CANA_BASE);
{SETUP}    EINT; /* (bus time runs from here: set-up takes none) */
    ERTM;
    uint64_t t0 = HIL_getBusTimeNs();
    for (uint16_t i = 0; i < {words}; i++) SPI_writeDataBlockingFIFO(SPIA_BASE, 0x100 + i);
    uint16_t right = 0;
    for (uint16_t i = 0; i < {words}; i++)
        right += SPI_readDataBlockingFIFO(SPIA_BASE) == 0x100 + i;
    uint64_t us = (HIL_getBusTimeNs() - t0) / 1000U;
{then}    uint16_t data[6] = {{right, us & 0xFF, (us >> 8) & 0xFF, (us >> 16) & 0xFF,
                         SPI_getRxFIFOStatus(SPIA_BASE), SPI_getInterruptStatus(SPIA_BASE)}};
    CAN_sendMessage(CANA_BASE, 1, 6, data);
    for (;;) {{
    }}
}}
"""


def report(done: object, can_id: int = 0x301) -> bytes:
    (data,) = [data for _, cid, data, _ in frames(done.log_path) if cid == can_id]  # type: ignore[attr-defined]
    return data


def test_a_blocking_main_waits_for_room_and_for_each_word_in_bus_time(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", blocking_main(20)),
                          "Listener": ("f28379d", LISTENER)})
    data = report(done)
    # 20 words: the 18th waits for room (16 in the FIFO, one in the shifter), the reads
    # take each word as it ends; the last ends 20 word times after the first write
    assert data[0] == 20
    assert int.from_bytes(data[1:4], "little") == 20 * WORD_NS // 1000
    assert (data[4], data[5] & 0x08) == (0, 0)  # empty, no overflow


def test_a_receive_fifo_nobody_reads_overflows_and_keeps_the_first_sixteen(
        tmp_path: Path) -> None:
    source = HEAD + f"""
void main(void)
{{
    Device_init();
{TX_SETUP.format(tx_id=0x301, length=3)}    CAN_startModule(CANA_BASE);
{SETUP}    EINT;
    ERTM;
    for (uint16_t i = 0; i < 17; i++) SPI_writeDataNonBlocking(SPIA_BASE, i);
    SPI_writeDataNonBlocking(SPIA_BASE, 99); /* (a full transmit FIFO: lost) */
    DEVICE_DELAY_US(20 * 160);
    uint16_t first = SPI_readDataNonBlocking(SPIA_BASE);
    uint16_t data[3] = {{first, SPI_getRxFIFOStatus(SPIA_BASE),
                         SPI_getInterruptStatus(SPIA_BASE) & SPI_INT_RXFF_OVERFLOW}};
    CAN_sendMessage(CANA_BASE, 1, 3, data);
    for (;;) {{
    }}
}}
"""
    done = run(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)})
    # 17 words went out (16 waited, one shifted at once), the 18th was lost; the receive
    # FIFO kept the first 16 and lost the 17th: overflow
    assert report(done) == bytes((0, 15, 0x08))


def test_what_cannot_be_met_stops_the_board_with_its_call_and_line(tmp_path: Path) -> None:
    cases = {
        "empty": ("    SPI_readDataBlockingFIFO(SPIA_BASE);\n",
                  "SPI_readDataBlockingFIFO", "no word is on its way"),
        "flags": ("    SPI_enableInterrupt(SPIA_BASE, 0x0020);\n",
                  "SPI_enableInterrupt", "SPI interrupt flags 0x0020"),
        "mixed": ("    SPI_writeDataBlockingNonFIFO(SPIA_BASE, 1);\n",
                  "SPI_writeDataBlockingNonFIFO", "has its FIFOs on"),
    }
    for name, (call, what, says) in cases.items():
        source = (HEAD + "void main(void)\n{\n    Device_init();\n" + SETUP + call
                  + "    for (;;) {\n    }\n}\n")
        system = c_system(tmp_path / name, {"Node": ("f28379d", source)})
        done = up(system)
        lines = [line for line in done.stderr.splitlines() if what in line]
        assert done.returncode != 0 and lines and says in lines[0], done.stderr
        assert "Node.c:" in lines[0], lines  # the source line of the call


def test_without_the_fifos_a_word_written_non_blocking_is_read_back_when_it_ends(
        tmp_path: Path) -> None:
    """TI's spi_ex1_loopback's loop (its FIFOs off): a word written non-blocking, then read
    blocking, one word time later; two words written with no read between: OVERRUN."""
    NO_FIFO = SETUP.replace("    SPI_enableFIFO(SPIA_BASE);\n", "")
    source = HEAD + f"""
void main(void)
{{
    Device_init();
{TX_SETUP.format(tx_id=0x301, length=5)}    CAN_startModule(CANA_BASE);
{NO_FIFO}    EINT;
    ERTM;
    uint64_t t0 = HIL_getBusTimeNs();
    uint16_t right = 0;
    for (uint16_t i = 0; i < 10; i++) {{
        SPI_writeDataNonBlocking(SPIA_BASE, 0x200 + i);
        right += SPI_readDataBlockingNonFIFO(SPIA_BASE) == 0x200 + i;
    }}
    uint64_t us = (HIL_getBusTimeNs() - t0) / 1000U;
    uint16_t before = SPI_getInterruptStatus(SPIA_BASE) & SPI_INT_RX_OVERRUN;
    SPI_writeDataNonBlocking(SPIA_BASE, 1);
    SPI_writeDataNonBlocking(SPIA_BASE, 2); /* (its buffer and the shifter: both taken) */
    DEVICE_DELAY_US(400);
    uint16_t data[5] = {{right, us & 0xFF, us >> 8, before,
                         SPI_getInterruptStatus(SPIA_BASE) & SPI_INT_RX_OVERRUN}};
    CAN_sendMessage(CANA_BASE, 1, 5, data);
    for (;;) {{
    }}
}}
"""
    done = run(tmp_path, {"Node": ("f28379d", source), "Listener": ("f28379d", LISTENER)})
    us = 10 * WORD_NS // 1000
    assert report(done) == bytes((10, us & 0xFF, us >> 8, 0, 1))
