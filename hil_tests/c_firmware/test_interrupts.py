"""The CPU of a C board as the chip's: ISRs by priority when the CPU is free, each lasting its
declared cycles, outputs at their end; the PIE group blocked until acknowledged; a CAN
receive interrupt at the frame's end; a background loop that spins on an ISR's flag, or waits
with DEVICE_DELAY_US, in bus time — all exact in virtual time, run after run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import can

from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import HEAD, c_system, frames
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board
from hil_tests.reference_wire import reference_frame_bits

BITRATE = 500_000


def run(directory: Path, boards: dict[str, tuple[str, str]], **kwargs: Any) -> Any:
    system = load_system(c_system(directory, boards, **kwargs))
    (directory / "run").mkdir()
    return run_system(system, directory / "run")


def isr(done: Any, board: str, name: str) -> dict[str, Any]:
    return done.boards[board]["cpu"]["isrs"][name]


def starts(log: Path, can_id: int) -> list[int]:
    """Each frame's start in us (a log's timestamps hold a microsecond exactly; every time
    here is whole microseconds): its end less its wire time, 2 us a bit."""
    return [round(m.timestamp * 1e6) - reference_frame_bits(m) * 1_000_000 // BITRATE
            for m in can.LogReader(str(log)) if m.arbitration_id == can_id]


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


def test_an_isr_longer_than_its_period_overruns_and_loses_interrupts(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28379d", timer_board(SEND_N)),
                          "Listener": ("f28379d", LISTENER)},
               firmware={"isr_cycles": "{ tickISR = 300000 }"})  # 1.5 ms every 1 ms
    tick = isr(done, "Node", "tickISR")
    assert tick["runs"] > 0 and tick["overruns"] == tick["runs"] and tick["lost"] > 0
    assert done.boards["Node"]["cpu"]["load"] == 0.99  # busy from the first interrupt, at 1 ms
    begun = starts(done.log_path, 0x100)
    assert begun[:3] == [2500, 4000, 5500]  # back to back, 1.5 ms apart


RESPONDER = HEAD + """
__interrupt void canISR(void)
{
    uint32_t cause = CAN_getInterruptCause(CANA_BASE);
    if (cause == 1) {
        uint16_t data[8];
        CAN_readMessage(CANA_BASE, 1, data);
        CAN_sendMessage(CANA_BASE, 2, 2, data);
        CAN_clearInterruptStatus(CANA_BASE, 1);
    }
    CAN_clearGlobalInterruptStatus(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP9);
}

void main(void)
{
    Interrupt_initModule();
    CAN_initModule(CANA_BASE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_RX_INT_ENABLE, 8);
    CAN_setupMessageObject(CANA_BASE, 2, 0x200, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_enableInterrupt(CANA_BASE, CAN_INT_IE0);
    CAN_enableGlobalInterrupt(CANA_BASE, CAN_GLOBAL_INT_CANINT0);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_CANA0, &canISR);
    Interrupt_enable(INT_CANA0);
    EINT;
    for (;;) {
    }
}
"""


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


SPINNER = timer_board(
    "    ready = 1;\n", tx_id=0x100, globals_="static volatile int ready;\n",
    background="        if (ready) {\n            ready = 0;\n            uint16_t d[2] = {n & 0xFF"
               ", 0};\n            n++;\n            CAN_sendMessage(CANA_BASE, 1, 2, d);\n"
               "        }\n")


def test_a_background_loop_sees_its_isrs_flag_and_sends_where_the_isr_ends(
        tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", SPINNER),
                                             "Listener": ("f28379d", LISTENER)})
        # the ISR (1,000 cycles: 5 us) sets the flag; main() sends when the ISR has ended
        assert starts(done.log_path, 0x100) == [k * 1000 + 5 for k in range(1, 100)]
        assert [m[2][0] for m in frames(done.log_path)] == list(range(99))
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


DELAYER = HEAD + """
void main(void)
{
    CAN_initModule(CANA_BASE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_startModule(CANA_BASE);
    EINT;
    for (uint16_t n = 0;; n++) {
        uint16_t data[2] = {n & 0xFF, n >> 8};
        CAN_sendMessage(CANA_BASE, 1, 2, data);
        DEVICE_DELAY_US(2500);
    }
}
"""


def test_a_background_delay_waits_in_bus_time(tmp_path: Path) -> None:
    done = run(tmp_path, {"Node": ("f28335", DELAYER), "Listener": ("f28379d", LISTENER)})
    assert starts(done.log_path, 0x100) == [k * 2500 for k in range(40)]
