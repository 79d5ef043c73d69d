"""CAN silent mode (CAN_TEST_SILENT) on a C board, a bus monitor's mode: the module receives
every frame of its line and sends nothing, no frame and no acknowledge. A monitor on a line
with an acknowledging node changes nothing on it (the log is the same without it); alone with
a sender it acknowledges nothing, so the sender's frames end in ACK errors. Its own requests
never start: they stay pending until aborted."""

from __future__ import annotations

from pathlib import Path

from hil_tests.c_firmware.c_systems import HEAD, frames, run
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board

SENDER = timer_board(SEND_N)


def monitor(mode: str = "CAN_TEST_SILENT", abort_at_us: int = 0) -> str:
    """Receives 0x100 in object 1 (polled) and asks to send 0x200 from object 2 at set-up;
    with ``abort_at_us``, withdraws that request then (CAN_clearMessage)."""
    abort = (f"    DEVICE_DELAY_US({abort_at_us});\n    CAN_clearMessage(CANA_BASE, 2);\n"
             if abort_at_us else "")
    test_mode = f"    CAN_enableTestMode(CANA_BASE, {mode});\n" if mode else ""
    return HEAD + f"""
void main(void)
{{
    Device_init();
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 500000, 20);
{test_mode}    CAN_setupMessageObject(CANA_BASE, 1, 0x100, CAN_MSG_FRAME_STD,
                           CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 2);
    CAN_setupMessageObject(CANA_BASE, 2, 0x200, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 1);
    CAN_startModule(CANA_BASE);
    EINT;
    uint16_t hello[1] = {{0x55}};
    CAN_sendMessage(CANA_BASE, 2, 1, hello);
{abort}    for (;;) {{
    }}
}}
"""


def test_a_silent_monitor_hears_every_frame_and_leaves_the_line_as_it_was(
        tmp_path: Path) -> None:
    without = run(tmp_path / "without", {"Sender": ("f28379d", SENDER),
                                         "Listener": ("f28379d", LISTENER)})
    done = run(tmp_path / "with", {"Sender": ("f28379d", SENDER),
                                   "Listener": ("f28379d", LISTENER),
                                   "Monitor": ("f28379d", monitor())})
    assert done.log_path.read_bytes() == without.log_path.read_bytes()
    can_a = done.boards["Monitor"]["can"]["A"]
    assert (can_a["received"], can_a["transmitted"], can_a["tec"]) == (99, 0, 0)
    assert not [f for f in frames(done.log_path) if f[1] == 0x200]  # (its request never went)
    # the same board out of silent mode sends its frame on the line
    loud = run(tmp_path / "loud", {"Sender": ("f28379d", SENDER),
                                   "Listener": ("f28379d", LISTENER),
                                   "Monitor": ("f28379d", monitor(mode=""))})
    assert [f[2] for f in frames(loud.log_path) if f[1] == 0x200] == [b"\x55"]


def test_a_silent_monitor_alone_with_a_sender_acknowledges_nothing(tmp_path: Path) -> None:
    heard = run(tmp_path / "acks", {"Sender": ("f28379d", SENDER),
                                    "Monitor": ("f28379d", monitor(mode=""))})
    silent = run(tmp_path / "silent", {"Sender": ("f28379d", SENDER),
                                       "Monitor": ("f28379d", monitor())})
    # acknowledged by the monitor out of silent mode, every frame arrives; in silent mode the
    # sender's first frame fails at its ACK slot, again and again, and none arrives
    assert len([f for f in frames(heard.log_path) if f[1] == 0x100 and not f[3]]) == 99
    assert not [f for f in frames(silent.log_path) if f[1] == 0x100 and not f[3]]
    assert [f for f in frames(silent.log_path) if f[3]]  # error frames
    assert silent.boards["Monitor"]["can"]["A"]["received"] == 0
    assert silent.boards["Sender"]["can"]["A"]["state"] == "error-passive"


def test_a_silent_modules_request_is_withdrawn_at_once_by_an_abort(tmp_path: Path) -> None:
    done = run(tmp_path, {"Sender": ("f28379d", SENDER), "Listener": ("f28379d", LISTENER),
                          "Monitor": ("f28379d", monitor(abort_at_us=500))})
    assert done.boards["Monitor"]["can"]["A"]["aborted"] == 1
    assert not [f for f in frames(done.log_path) if f[1] == 0x200]
