"""The background loop of a C board (its main() after EINT): it runs after the ISRs of a wake,
at their end, for a turn counted in basic blocks of its code; a loop that spins on an ISR's
flag sees it in its turn, a job longer than a turn goes on at the next wakes, where it stops
depending on its code only; a delay waits in bus time; an idle loop gets no more turns."""

from __future__ import annotations

import itertools
from pathlib import Path

from hil_tests.c_firmware.c_systems import HEAD, frames, run, starts
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board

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
        background = done.boards["Node"]["background"]
        # a turn after each interrupt and after each frame's confirmation (it polls)
        assert background["state"] == "polling" and background["turns"] >= 2 * 99
        assert done.boards["Listener"]["background"]["state"] == "idle"
    assert logs[0] == logs[1]


# each job: 25,000 iterations of one basic block each (a volatile sum: not vectorised)
WORKER = timer_board(
    "    ready = 1;\n", tx_id=0x100,
    globals_="static volatile int ready;\nstatic volatile uint32_t sum;\n",
    background="        if (ready) {\n            ready = 0;\n            sum = n;\n"
               "            for (uint32_t i = 0; i < 25000; i++) sum += i;\n"
               "            uint16_t d[2] = {n & 0xFF, sum & 0xFF};\n            n++;\n"
               "            CAN_sendMessage(CANA_BASE, 1, 2, d);\n        }\n")


def test_a_job_longer_than_its_turn_ends_at_the_same_wake_run_after_run(
        tmp_path: Path) -> None:
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", WORKER),
                                             "Listener": ("f28379d", LISTENER)})
        ends = starts(done.log_path, 0x100)
        # 10,000 blocks a turn (after an interrupt, and after a frame's confirmation): a job
        # spans turns, and its frame leaves where the ISR of the wake it ended at did
        assert all(start % 1000 == 5 for start in ends)
        assert {b - a for a, b in itertools.pairwise(ends)} <= {1000, 2000, 3000}
        assert 33 <= len(ends) <= 80
        background = done.boards["Node"]["background"]
        assert background["blocks"] >= 25_000 * len(ends)
        assert background["blocks"] <= 10_000 * background["turns"]
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]
    # a turn of 100,000 blocks holds a job: one after each interrupt
    done = run(tmp_path / "long", {"Node": ("f28379d", WORKER),
                                   "Listener": ("f28379d", LISTENER)},
               firmware={"background_blocks": "100000"})
    assert starts(done.log_path, 0x100) == [k * 1000 + 5 for k in range(1, 100)]


# a loop the compiler leaves nothing in but the runtime's callback (m++ is never seen)
CALLBACK_ONLY = LISTENER.replace("for (;;) {\n    }", "for (;;) {\n        m++;\n    }").replace(
    "void main(void)", "static int m;\n\nvoid main(void)")


def test_an_idle_loop_gets_no_more_turns(tmp_path: Path) -> None:
    assert CALLBACK_ONLY != LISTENER
    done = run(tmp_path, {"Node": ("f28379d", SPINNER), "Listener": ("f28379d", CALLBACK_ONLY)})
    listener = done.boards["Listener"]["background"]
    # set-up, then the turn in which it is found idle
    assert (listener["state"], listener["turns"]) == ("idle", 2)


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
    assert done.boards["Node"]["background"]["state"] == "waiting"


# main() polls a receive object that has no interrupt, and echoes each frame on 0x200
POLLER = HEAD + """
void main(void)
{
    CAN_initModule(CANA_BASE);
    CAN_setupMessageObject(CANA_BASE, 1, 0x100, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_setupMessageObject(CANA_BASE, 2, 0x200, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_startModule(CANA_BASE);
    EINT;
    for (;;) {
        if (CAN_getNewDataFlags(CANA_BASE) & 1U) {
            uint16_t data[2];
            CAN_readMessage(CANA_BASE, 1, data);
            CAN_sendMessage(CANA_BASE, 2, 2, data);
        }
    }
}
"""


def test_a_polling_loop_sees_each_frame_when_it_ends(tmp_path: Path) -> None:
    """Its objects have no receive interrupt, yet each frame wakes the board while main()
    polls (an idle board's frames wait for its next wake: they cost the bus no instant)."""
    done = run(tmp_path, {"Poller": ("f28379d", POLLER),
                          "Node": ("f28379d", timer_board(SEND_N))})
    ends = [round(m[0] / 1000) for m in frames(done.log_path) if m[1] == 0x100]  # in us
    replies = starts(done.log_path, 0x200)
    assert len(replies) == len(ends) == 99
    # each reply waits only for the intermission after its request (3 bits, 2 us each)
    assert [start - end for start, end in zip(replies, ends, strict=True)] == [6] * 99
