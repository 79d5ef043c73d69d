"""One-shot transmission (CAN_disableRetry, the DCAN's DAR) on a C board: each frame gets one
attempt. One that fails (no ACK) is not sent again, one that loses arbitration is not either;
both are confirmed to the board as aborted (its request is gone), where a retrying module
sends them again until they go."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hil_tests.c_firmware.c_systems import frames, run
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board

ONE_SHOT = "    CAN_disableRetry(CANA_BASE);\n"


def accounted(done: Any) -> None:
    """A dropped frame leaves the line's count: every frame it still counts went on the wire
    or is queued at the end (none vanishes)."""
    line = done.kernel["lines"]["bus"]
    assert line["accepted"] == line["frames"] + line["queued_at_end"]


def test_a_one_shot_frame_that_gets_no_ack_is_not_sent_again(tmp_path: Path) -> None:
    retrying = run(tmp_path / "retry", {"Node": ("f28379d", timer_board(SEND_N))}, duration=0.01)
    once = run(tmp_path / "once", {"Node": ("f28379d", timer_board(SEND_N, setup=ONE_SHOT))},
               duration=0.01)
    # alone on its line nobody acknowledges: retrying, the first frame fails again and again
    # (an attempt and its error frame every 148 us from 1 ms on); one-shot, each of the 9
    # requests fails once and is dropped
    assert len([f for f in frames(retrying.log_path) if f[3]]) > 5 * 9
    errors = [f for f in frames(once.log_path) if f[3]]
    assert len(errors) == 9 and not [f for f in frames(once.log_path) if not f[3]]
    counters = once.boards["Node"]["can"]["A"]
    assert (counters["aborted"], counters["transmitted"]) == (9, 0)
    accounted(once)


def test_a_one_shot_frame_that_loses_arbitration_is_dropped(tmp_path: Path) -> None:
    def network(setup: str) -> dict[str, tuple[str, str]]:
        return {"Low": ("f28379d", timer_board(SEND_N, tx_id=0x200, setup=setup)),
                "High": ("f28379d", timer_board(SEND_N, tx_id=0x100)),
                "Listener": ("f28379d", LISTENER)}

    retrying = run(tmp_path / "retry", network(""))
    once = run(tmp_path / "once", network(ONE_SHOT))
    # both request at each 1 ms ISR's end: 0x100 wins the bus; retrying, 0x200 follows it
    assert [f[1] for f in frames(retrying.log_path)] == [0x100, 0x200] * 99
    assert [f[1] for f in frames(once.log_path)] == [0x100] * 99
    counters = once.boards["Low"]["can"]["A"]
    assert (counters["aborted"], counters["transmitted"], counters["tec"]) == (99, 0, 0)
    accounted(once)
