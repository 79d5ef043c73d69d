"""Remote frames on C boards, as driverlib's message objects have them: a receive-direction
object (CAN_MSG_OBJ_TYPE_TX_REMOTE or _RX) sends a remote frame when asked
(CAN_sendRemoteRequestMessage, CAN_sendMessage) and takes the data frame that answers it; an
auto-answer object (CAN_MSG_OBJ_TYPE_RXTX_REMOTE) answers a remote frame of its identifier
with its data at once, with no ISR; receive objects never take a remote frame as data."""

from __future__ import annotations

from pathlib import Path

import can

from hil_tests.c_firmware.c_systems import HEAD, run
from hil_tests.reference_wire import reference_frame_bits

BIT_NS = 2000  # c_system's line: 500 kbit/s
ISR_NS = 5000  # 1,000 cycles at 200 MHz

# asks for 0x321 every 1 ms (timer 0), reports each answer on 0x100 (its count and byte 0)
REQUESTER = HEAD + """
static uint16_t answers;

__interrupt void tickISR(void)
{
    CAN_sendRemoteRequestMessage(CANA_BASE, 1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}

__interrupt void canISR(void)
{
    uint16_t data[2];
    if (CAN_getInterruptCause(CANA_BASE) == 1 && CAN_readMessage(CANA_BASE, 1, data)) {
        uint16_t report[2] = {answers & 0xFF, data[0]};
        CAN_sendMessage(CANA_BASE, 2, 2, report);
        answers++;
    }
    CAN_clearInterruptStatus(CANA_BASE, 1);
    CAN_clearGlobalInterruptStatus(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}

void main(void)
{
    Device_init();
    Interrupt_initModule();
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_setupMessageObject(CANA_BASE, 1, 0x321, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX_REMOTE,
                           0, CAN_MSG_OBJ_RX_INT_ENABLE, 0);
    CAN_setupMessageObject(CANA_BASE, 2, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_enableInterrupt(CANA_BASE, CAN_INT_IE0);
    CAN_enableGlobalInterrupt(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_CANA0, &canISR);
    Interrupt_enable(INT_CANA0);
    Interrupt_register(INT_TIMER0, &tickISR);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000U - 1U);
    CPUTimer_setPreScaler(CPUTIMER0_BASE, 0);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    for (;;) {
    }
}
"""

# answers 0x321 with 0xAB 0x01 (set, and sent once, at set-up); nothing else
RESPONDER = HEAD + """
void main(void)
{
    Device_init();
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_setupMessageObject(CANA_BASE, 1, 0x321, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RXTX_REMOTE,
                           0, CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_startModule(CANA_BASE);
    uint16_t data[2] = {0xAB, 0x01};
    CAN_sendMessage(CANA_BASE, 1, 2, data);
    EINT;
    for (;;) {
    }
}
"""

# a receive object for 0x321, polled by nobody: its counters say what it took
BYSTANDER = HEAD + """
void main(void)
{
    CAN_initModule(CANA_BASE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x321, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_startModule(CANA_BASE);
    EINT;
    for (;;) {
    }
}
"""


def wire_ns(message: can.Message) -> int:
    return reference_frame_bits(message) * BIT_NS


def test_a_remote_request_is_answered_at_once_by_the_auto_answer_object(tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Requester": ("f28379d", REQUESTER),
                                             "Responder": ("f28335", RESPONDER),
                                             "Bystander": ("f28379d", BYSTANDER)})
        log = list(can.LogReader(str(done.log_path)))
        logs.append(done.log_path.read_bytes())
        kinds = [(m.arbitration_id, m.is_remote_frame, bytes(m.data)) for m in log]
        # set-up's data frame (answered by nobody: taken by the requester's object), then
        # each 1 ms: the remote frame, its answer, the requester's report
        assert kinds[:2] == [(0x321, False, b"\xab\x01"), (0x100, False, b"\x00\xab")]
        cycles = [kinds[k:k + 3] for k in range(2, len(kinds) - 2, 3)]
        assert cycles == [[(0x321, True, b""), (0x321, False, b"\xab\x01"),
                           (0x100, False, bytes((k + 1, 0xAB)))] for k in range(len(cycles))]
        assert len(cycles) == 99
        for k in range(2, len(log) - 2, 3):
            remote, answer = log[k], log[k + 1]
            # (its DLC is the object's: set-up left it 0, the first data frame made it 2)
            assert remote.dlc == 2
            # the request leaves at its ISR's end; the answer starts when the bus is free
            # after it (3 bits of intermission), requested at the remote frame's end
            # (python-can reads the log's ns as float seconds: 1 ns of rounding either way)
            remote_start = round(remote.timestamp * 1e9) - wire_ns(remote)
            assert abs(remote_start - ((k + 1) // 3 * 1_000_000 + ISR_NS)) <= 1
            answer_start = round(answer.timestamp * 1e9) - wire_ns(answer)
            assert abs(answer_start - (round(remote.timestamp * 1e9) + 3 * BIT_NS)) <= 1
        # the bystander's receive object took the 100 data frames, and no remote frame
        assert done.boards["Bystander"]["can"]["A"]["received"] == 100
        assert done.boards["Responder"]["can"]["A"]["transmitted"] == 100
    assert logs[0] == logs[1]
