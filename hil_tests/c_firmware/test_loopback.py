"""CAN test modes, as TI's loopback examples use them: in external loopback (CAN_TEST_EXL) a
lone board's frames go on the line, it acknowledges them itself (no ACK error, no error
frame) and reads each back in its receive object; in internal loopback (CAN_TEST_LBACK)
nothing goes on the line and each frame comes back at its EOF on the internal wire (silent
mode alone: test_silent.py)."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from bench.errors import BenchError
from hil_tests.c_firmware.c_systems import HEAD, frames, run
from hil_tests.c_firmware.firmware_snippets import LISTENER
from hil_tests.reference_wire import reference_frame_bits

# can_ex1_loopback's loop, the bench's way: send, wait 1 ms, read the echo back; a mismatch
# or a missing echo stops the board (ESTOP0); each round trip's data counts up from 1
LOOPER = HEAD + """
__interrupt void rxISR(void)
{
    /* (internal loopback) the bus time its frame came back, on CAN-B: what the line sees */
    uint64_t now = HIL_getBusTimeNs() / 1000U;
    uint16_t data[4] = {now & 0xFF, (now >> 8) & 0xFF, (now >> 16) & 0xFF, (now >> 24) & 0xFF};
    CAN_sendMessage(CANB_BASE, 1, 4, data);
    CAN_clearInterruptStatus(CANA_BASE, 2);
    CAN_clearGlobalInterruptStatus(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    Interrupt_initVectorTable();
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_enableTestMode(CANA_BASE, MODE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x95, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_setupMessageObject(CANA_BASE, 2, 0x95, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           RX_FLAGS, 2);
    CAN_startModule(CANA_BASE);
#if RX_ISR
    CAN_initModule(CANB_BASE);
    CAN_setBitRate(CANB_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_setupMessageObject(CANB_BASE, 1, 0x300, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 4);
    CAN_startModule(CANB_BASE);
    CAN_enableInterrupt(CANA_BASE, CAN_INT_IE0);
    CAN_enableGlobalInterrupt(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    Interrupt_register(INT_CANA0, &rxISR);
    Interrupt_enable(INT_CANA0);
#endif
    EINT;
    ERTM;
    uint16_t tx[2] = {1, 1}, rx[2] = {0, 0};
    for (;;) {
        CAN_sendMessage(CANA_BASE, 1, 2, tx);
        DEVICE_DELAY_US(1000);
        if (!CAN_readMessage(CANA_BASE, 2, rx) || rx[0] != tx[0] || rx[1] != tx[1]) {
            ESTOP0;
        }
        tx[0]++;
        tx[1]++;
    }
}
"""


def looper(mode: str, rx_isr: bool = False) -> str:
    flags = "CAN_MSG_OBJ_RX_INT_ENABLE" if rx_isr else "CAN_MSG_OBJ_NO_FLAGS"
    return (f"#define MODE {mode}\n#define RX_FLAGS {flags}\n#define RX_ISR {int(rx_isr)}\n"
            + LOOPER)


def test_external_loopback_alone_on_its_line_acknowledges_and_reads_back_its_frames(
        tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", looper("CAN_TEST_EXL"))}, duration=0.0105)
    log = frames(done.log_path)
    # a frame every 1 ms from 0, each read back (else ESTOP0 would have stopped it), none an
    # error frame: nobody else is on the line, and it acknowledged its own
    assert [(can_id, data, error) for _, can_id, data, error in log] == \
        [(0x95, bytes((k, k)), False) for k in range(1, 12)]
    counters = done.boards["Node"]["can"]["A"]
    assert (counters["transmitted"], counters["received"], counters["tec"]) == (11, 11, 0)


# (with silent mode too, "hot self-test": the same, the line neither driven nor heard)
@pytest.mark.parametrize("mode", ["CAN_TEST_LBACK", "CAN_TEST_LBACK | CAN_TEST_SILENT"])
def test_internal_loopback_puts_nothing_on_the_line_and_ends_each_frame_at_its_eof(
        tmp_path: Path, mode: str) -> None:
    # (CAN-A alone on its own line; the reports on CAN-B, where a listener acknowledges them)
    done = run(tmp_path, {"Node": ("f28379d", looper(mode, rx_isr=True)),
                          "Listener": ("f28379d", LISTENER)},
               duration=0.0105, extra='\n[[line]]\nname = "a"\nbitrate = 500000\n',
               can='A = "a", B = "bus"')
    reports = [m for m in can.LogReader(str(done.log_path)) if m.arbitration_id == 0x300]
    assert not [m for m in can.LogReader(str(done.log_path)) if m.arbitration_id == 0x95]
    loop_bits = [reference_frame_bits(can.Message(arbitration_id=0x95, data=bytes((k, k)),
                                                  is_extended_id=False)) for k in range(1, 12)]
    # the receive ISR starts when the looped frame's EOF ends: its request (k ms) plus its
    # bits at 500 kbit/s (2 us each, stuff bits included)
    assert [int.from_bytes(m.data, "little") for m in reports] == \
        [k * 1000 + 2 * bits for k, bits in enumerate(loop_bits)]
    assert done.boards["Node"]["can"]["A"]["received"] == 11


def test_a_test_mode_the_chip_does_not_combine_is_one_error(tmp_path: Path) -> None:
    with pytest.raises(BenchError, match=r"CAN_enableTestMode: test mode 0x108: the bench "
                                         r"emulates CAN_TEST_LBACK"):
        run(tmp_path, {"Node": ("f28379d", looper("CAN_TEST_EXL | CAN_TEST_SILENT"))},
            duration=0.005)
