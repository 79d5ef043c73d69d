"""CAN-A and CAN-B of one C board on the same line, as TI's can_ex3_external_transmit wires a
LaunchPad's two transceivers together: one port of the kernel carries both, each module hears
the other's frames as any node would and acknowledges them, so a lone board's frames go out
without an error; a confirmation is its sender's. What one port cannot do for one of two
modules alone (a test mode, one-shot) stops the board naming it. And, for the same TI example,
an identifier wider than its frame keeps the bits the chip keeps."""

from __future__ import annotations

from pathlib import Path

import can

from hil_tests.c_firmware.c_systems import c_system, isr, run, starts, up
from hil_tests.c_firmware.firmware_snippets import (
    LISTENER,
    SEND_N,
    echo_isr,
    echo_setup,
    timer_board,
)

# CAN-B answers each frame of CAN-A's timer on the same line
ECHO, CANB_SETUP = echo_isr("B", "canbISR"), echo_setup("B", "canbISR")

BOTH = 'A = "bus", B = "bus"'


def test_each_module_hears_and_acknowledges_the_others_frames(tmp_path: Path) -> None:
    node = timer_board(SEND_N, globals_=ECHO, setup=CANB_SETUP)
    logs = []
    for attempt in range(2):
        done = run(tmp_path / str(attempt), {"Node": ("f28379d", node)}, can=BOTH,
                   firmware={"isr_cycles": "{ canbISR = 2000 }"})
        messages = list(can.LogReader(str(done.log_path)))
        # no other node is on the line: each frame was acknowledged by the other module
        assert [m for m in messages if m.is_error_frame] == []
        requests = [m for m in messages if m.arbitration_id == 0x100]
        replies = [m for m in messages if m.arbitration_id == 0x200]
        assert len(requests) == len(replies) == 99
        assert [r.data for r in replies] == [q.data for q in requests]
        # CAN-B's ISR runs at the end of CAN-A's frame and its reply leaves 10 us later (2,000
        # cycles at 200 MHz); CAN-A's timer frames keep their 1 ms grid
        assert starts(done.log_path, 0x100) == [k * 1000 + 5 for k in range(1, 100)]
        ends = [round(q.timestamp * 1e6) for q in requests]
        assert [s - e for s, e in zip(starts(done.log_path, 0x200), ends, strict=True)] == \
            [10] * 99
        assert isr(done, "Node", "canbISR")["runs"] == 99
        # (CAN-A receives CAN-B's replies too, but has no object for them: dropped)
        logs.append(done.log_path.read_bytes())
    assert logs[0] == logs[1]


def test_a_test_mode_on_a_shared_line_stops_the_board(tmp_path: Path) -> None:
    node = timer_board(SEND_N, globals_=ECHO, setup=CANB_SETUP.replace(
        "    CAN_startModule(CANB_BASE);\n",
        "    CAN_enableTestMode(CANB_BASE, CAN_TEST_EXL);\n    CAN_startModule(CANB_BASE);\n"))
    done = up(c_system(tmp_path, {"Node": ("f28379d", node)}, can=BOTH))
    lines = [line for line in done.stderr.splitlines() if "CAN_enableTestMode" in line]
    assert done.returncode != 0 and lines, done.stderr
    assert "CAN-B shares its line with CAN-A" in lines[0] and "Node.c:" in lines[0]


def test_python_firmware_keeps_one_line_a_module(tmp_path: Path) -> None:
    path = c_system(tmp_path, {"Node": ("f28379d", "")}, can=BOTH)
    text = path.read_text()
    start = text.index("firmware = {")
    path.write_text(text[:start] + 'firmware = "nowhere:setup"\n')
    done = up(path)
    assert done.returncode == 2
    assert "A, B are all on line 'bus'" in done.stderr
    assert "(a C board's CAN modules may share one)" in done.stderr


def test_an_identifier_wider_than_its_frame_keeps_the_chips_bits_and_is_counted(
        tmp_path: Path) -> None:
    """TI's can_ex3 sets up its extended object as 0x95555555, 32 bits: the chip's ARB field
    keeps the low 29, 0x15555555, which the frame carries; the report counts the cut."""
    sender = timer_board(SEND_N).replace(
        "0x100, CAN_MSG_FRAME_STD", "0x95555555, CAN_MSG_FRAME_EXT")
    assert sender != timer_board(SEND_N)
    done = run(tmp_path, {"Node": ("f28379d", sender), "Listener": ("f28379d", LISTENER)})
    ids = {(m.arbitration_id, m.is_extended_id) for m in can.LogReader(str(done.log_path))}
    assert ids == {(0x15555555, True)}
    assert done.boards["Node"]["can"]["A"]["ids_cut"] == 1
    assert "ids_cut" not in done.boards["Listener"]["can"]["A"]
