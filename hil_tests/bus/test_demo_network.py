"""The demo network against its DBC, and python-can's player replaying a kernel's log."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import can
import cantools

from bench.demo import run_demo
from bench.procs import Child
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import drain

DBC = Path(__file__).resolve().parents[2] / "dbc" / "demo.dbc"


def test_every_demo_frame_decodes_and_counts_up(tmp_path: Path) -> None:
    log = tmp_path / "demo.log"
    result = run_demo(16, 0.2, seed=5, log_path=log, workdir=tmp_path)
    assert result.node_exit_codes == [0] * 16
    db = cantools.database.load_file(DBC, strict=True)
    counters: dict[int, list[int]] = defaultdict(list)
    for msg in can.LogReader(log):
        decoded = db.decode_message(msg.arbitration_id, msg.data)
        counters[msg.arbitration_id].append(int(decoded["Counter"]))
        sender = db.get_message_by_frame_id(msg.arbitration_id).senders
        assert sender == [f"node_{msg.arbitration_id & 0xFF:02d}"]
    assert len(counters) == 32
    for seen in counters.values():
        assert seen == list(range(len(seen))) and len(seen) >= 49  # 250 Hz over 0.2 s


def test_can_player_replays_a_kernel_log(start_kernel: KernelFactory, tmp_path: Path) -> None:
    log = tmp_path / "demo.log"
    run_demo(4, 0.05, seed=9, log_path=log, workdir=tmp_path)
    recorded = [(m.arbitration_id, bytes(m.data)) for m in can.LogReader(log)]
    kernel = start_kernel("demo:1000000")
    with can.Bus(interface="simcan", channel="demo", socket=str(kernel.socket_path)) as bus:
        player = Child.python(
            "can.player", ["-m", "can.player", "-i", "simcan", "-c", "demo",
                           "--ignore-timestamps", str(log)],
            env={"HIL_BENCH_SOCKET": str(kernel.socket_path)},
        )
        assert player.wait(60) == 0, player.output
        replayed = [(m.arbitration_id, bytes(m.data)) for m in drain(bus)]
    # A sender's queue is served by priority, as TX mailboxes are: frames the player had
    # queued together may leave in ID order, but each ID keeps its own order and nothing is lost.
    def per_id(frames: list[tuple[int, bytes]]) -> dict[int, list[bytes]]:
        grouped: dict[int, list[bytes]] = defaultdict(list)
        for can_id, data in frames:
            grouped[can_id].append(data)
        return dict(grouped)

    assert per_id(replayed) == per_id(recorded) and len(recorded) > 40
