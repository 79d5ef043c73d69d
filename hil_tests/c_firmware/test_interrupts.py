"""The CPU of a C board as the chip's: ISRs by priority when the CPU is free, each lasting its
declared cycles, outputs at their end; the PIE group blocked until acknowledged; a CAN
receive interrupt at the frame's end — all exact in virtual time (the background loop:
test_background.py)."""

from __future__ import annotations

from pathlib import Path

import can

from hil_tests.c_firmware.c_systems import HEAD, isr, run, starts
from hil_tests.c_firmware.firmware_snippets import (
    LISTENER,
    SEND_N,
    echo_isr,
    echo_setup,
    timer_board,
)
from hil_tests.reference_wire import reference_frame_bits


def test_an_isr_leaves_its_frame_at_its_end_and_costs_its_cycles(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28335", timer_board(SEND_N)),
                          "Listener": ("f28379d", LISTENER)},
               firmware={"isr_cycles": "{ tickISR = 3000 }"})
    # 3,000 cycles at 150 MHz: 20 us after each 1 ms interrupt
    assert starts(done.log_path, 0x100) == [k * 1000 + 20 for k in range(1, 100)]
    tick = isr(done, "Node", "tickISR")  # (its 100th run is at the end time: its frame is not)
    assert (tick["runs"], tick["overruns"], tick["lost"], tick["worst_us"]) == (100, 0, 0, 20.0)
    assert abs(done.boards["Node"]["cpu"]["load"] - 0.02) < 0.001


def test_an_isr_that_does_not_acknowledge_its_group_is_never_entered_again(
        tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", timer_board(SEND_N, ack=False)),
                          "Listener": ("f28379d", LISTENER)})
    tick = isr(done, "Node", "tickISR")
    # the second interrupt waits in its flag for the acknowledge, every later one is lost
    assert (tick["runs"], tick["lost"]) == (1, 98)  # of 100
    assert len(starts(done.log_path, 0x100)) == 1


def test_a_flag_set_while_its_vector_is_disabled_runs_its_isr_once_it_is_enabled(
        tmp_path: Path) -> None:
    late = timer_board(SEND_N).replace("    Interrupt_enable(INT_TIMER0);\n", "").replace(
        "    EINT;\n", "    EINT;\n    DEVICE_DELAY_US(2500);\n    Interrupt_enable(INT_TIMER0);\n")
    done = run(tmp_path, {"Node": ("f28379d", late), "Listener": ("f28379d", LISTENER)})
    # the interrupts at 1 and 2 ms set the PIE flag (once: the second finds it set); enabling
    # the vector at 2.5 ms runs the ISR then, and every 1 ms interrupt after it
    assert starts(done.log_path, 0x100) == [2505] + [k * 1000 + 5 for k in range(3, 100)]
    assert isr(done, "Node", "tickISR")["lost"] == 0  # (a disabled vector loses nothing)


def test_an_isr_longer_than_its_period_overruns_and_loses_interrupts(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", timer_board(SEND_N)),
                          "Listener": ("f28379d", LISTENER)},
               firmware={"isr_cycles": "{ tickISR = 300000 }"})  # 1.5 ms every 1 ms
    tick = isr(done, "Node", "tickISR")
    assert tick["runs"] > 0 and tick["overruns"] == tick["runs"] and tick["lost"] > 0
    assert done.boards["Node"]["cpu"]["load"] == 0.99  # busy from the first interrupt, at 1 ms
    begun = starts(done.log_path, 0x100)
    assert begun[:3] == [2500, 4000, 5500]  # back to back, 1.5 ms apart


RESPONDER = (HEAD + echo_isr() + "\nvoid main(void)\n{\n    Interrupt_initModule();\n"
             + echo_setup() + "    EINT;\n    for (;;) {\n    }\n}\n")


def test_a_receive_interrupt_runs_at_the_frames_end(tmp_path: Path) -> None:
    boards = {"Responder": ("f28379d", RESPONDER), "Node": ("f28379d", timer_board(SEND_N))}
    done = run(tmp_path, boards, firmware={"isr_cycles": "{ canISR = 2000 }"})
    requests = [m for m in can.LogReader(str(done.log_path)) if m.arbitration_id == 0x100]
    replies = [m for m in can.LogReader(str(done.log_path)) if m.arbitration_id == 0x200]
    assert len(replies) == len(requests) == 99
    for request, reply in zip(requests, replies, strict=True):
        # the reply starts 2,000 cycles (10 us at 200 MHz) after the request's end
        start = round(reply.timestamp * 1e6) - reference_frame_bits(reply) * 2
        assert start - round(request.timestamp * 1e6) == 10
        assert reply.data == request.data
    assert isr(done, "Responder", "canISR")["runs"] == 99


# object 1 (0x100) interrupts on line 0, object 2 (0x200) on line 1 (the mux's bit 1); each
# line's ISR reports on 0x300 which line it is and the cause register (INT0ID, INT1ID)
TWO_LINES = HEAD + """
static void report(uint16_t line, uint32_t cause)
{
    uint16_t data[3] = {line, cause & 0xFF, (cause >> 16) & 0xFF};
    CAN_sendMessage(CANA_BASE, 3, 3, data);
}

__interrupt void line0ISR(void)
{
    uint32_t cause = CAN_getInterruptCause(CANA_BASE);
    report(0, cause);
    CAN_clearInterruptStatus(CANA_BASE, cause & 0xFFFF);
    CAN_clearGlobalInterruptStatus(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}

__interrupt void line1ISR(void)
{
    uint32_t cause = CAN_getInterruptCause(CANA_BASE);
    report(1, cause);
    CAN_clearInterruptStatus(CANA_BASE, cause >> 16);
    CAN_clearGlobalInterruptStatus(CANA_BASE, CAN_GLOBAL_INT_CANINT1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}

void main(void)
{
    Interrupt_initModule();
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
    CAN_setupMessageObject(CANA_BASE, 1, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_RX_INT_ENABLE, 2);
    CAN_setupMessageObject(CANA_BASE, 2, 0x200, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_RX_INT_ENABLE, 2);
    CAN_setupMessageObject(CANA_BASE, 3, 0x300, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 3);
    CAN_setInterruptMux(CANA_BASE, 1U << 1);
    if (CAN_getInterruptMux(CANA_BASE) != 1U << 1) ESTOP0;
    CAN_enableInterrupt(CANA_BASE, CAN_INT_IE0 | CAN_INT_IE1);
    CAN_enableGlobalInterrupt(CANA_BASE, CAN_GLOBAL_INT_CANINT0 | CAN_GLOBAL_INT_CANINT1);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_CANA0, &line0ISR);
    Interrupt_register(INT_CANA1, &line1ISR);
    Interrupt_enable(INT_CANA0);
    Interrupt_enable(INT_CANA1);
    EINT;
    for (;;) {
    }
}
"""


def test_the_interrupt_mux_puts_an_objects_interrupt_on_line_1(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", TWO_LINES),
                          "Sender1": ("f28379d", timer_board(SEND_N, tx_id=0x100)),
                          "Sender2": ("f28379d", timer_board(SEND_N, tx_id=0x200,
                                                             period_us=2000))})
    log = [m for m in can.LogReader(str(done.log_path))]
    reports = [bytes(m.data) for m in log if m.arbitration_id == 0x300]
    # each frame's report comes after it: 0x100 on line 0 (INT0ID 1), 0x200 on line 1
    # (INT1ID 2), never the other line's cause
    expected = [b"\x00\x01\x00" if m.arbitration_id == 0x100 else b"\x01\x00\x02"
                for m in log if m.arbitration_id in (0x100, 0x200)]
    assert reports == expected[:len(reports)] and len(reports) >= len(expected) - 1
    assert (isr(done, "Node", "line0ISR")["runs"], isr(done, "Node", "line1ISR")["runs"]) == \
        (99, 49)
