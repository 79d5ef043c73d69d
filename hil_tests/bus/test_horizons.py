"""The kernel's horizons (bench/bus/server/lookahead.py): how far a woken participant that
asks for one may run ahead, bounded by everything that could still reach it."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest

from bench.bus import protocol as p
from bench.bus.config import KernelConfig, LineSpec, SerialSpec
from bench.bus.server.kernel import Kernel
from bench.bus.server.lookahead import UNBOUNDED
from bench.bus.server.peer import Peer
from bench.errors import ProtocolError


@pytest.fixture
def kernel(tmp_path: Path) -> Iterator[Kernel]:
    own = Kernel(KernelConfig([LineSpec("l")], socket_path=tmp_path / "unused.sock"))
    yield own
    own.mux.selector.close()


def peer(name: str, timed: bool = True, lookahead: bool = False) -> Peer:
    return Peer(SimpleNamespace(pid=0), name=name, timed=timed,  # type: ignore[arg-type]
                lookahead=lookahead)


def granted(kernel: Kernel, board: Peer, due: list[Peer], now: int,
            until: int | None = None) -> int | None:
    board.pending.clear()
    kernel.horizons.grant(due, now, until)
    records = [r for r in p.iter_records(b"".join(board.pending)) if r[0] == p.HORIZON_LINE]
    assert len(records) <= 1
    return records[0][1] if records else None


def test_the_horizon_is_the_soonest_of_what_could_reach_it(kernel: Kernel) -> None:
    board, plant = peer("board", lookahead=True), peer("plant")
    kernel.signals.open(board, "plant.x", subscribe=True, publish=False)
    kernel.signals.open(plant, "plant.x", subscribe=False, publish=True)
    plant.next_wake = 90_000
    # a frame not begun yet: 36 bit times at 1 Mbit/s
    assert granted(kernel, board, [board], 1_000) == 37_000
    plant.next_wake = 5_000  # its publisher's next wake
    assert granted(kernel, board, [board], 1_000) == 5_000
    assert granted(kernel, board, [board], 1_000, until=3_000) == 3_000  # the run's end
    assert granted(kernel, board, [board, plant], 1_000) is None  # woken with it: none
    kernel.signals.publish(plant, 0, 2_000, p.SIGNAL_VALUE.pack(1.0))  # a value queued
    assert granted(kernel, board, [board], 1_000) == 2_000


def test_only_a_participant_that_asked_gets_one_and_an_untimed_publisher_allows_none(
        kernel: Kernel) -> None:
    board, python = peer("board", lookahead=True), peer("python")
    kernel.horizons.grant([python], 1_000, None)
    assert python.pending == []
    assert granted(kernel, board, [board], 1_000) == 37_000  # (it subscribes to nothing)
    tool = peer("tool", timed=False)
    kernel.signals.open(board, "tool.y", subscribe=True, publish=False)
    kernel.signals.open(tool, "tool.y", subscribe=False, publish=True)
    assert granted(kernel, board, [board], 1_000) is None
    kernel.signals.forget(tool)
    assert granted(kernel, board, [board], 1_000) == 37_000


def test_serial_bytes_bound_it_and_nothing_at_all_leaves_it_unbounded(tmp_path: Path) -> None:
    serial = Kernel(KernelConfig([], socket_path=tmp_path / "s.sock",
                                 serial=[SerialSpec("gui", 115_200)]))
    alone = Kernel(KernelConfig([], socket_path=tmp_path / "a.sock"))
    try:
        board = peer("board", lookahead=True)
        # a byte's 10 bits at 115,200 baud: 86,805.6 ns, to the ns
        assert granted(serial, board, [board], 0) == 86_806
        assert granted(alone, board, [board], 0) == UNBOUNDED
    finally:
        serial.mux.selector.close()
        alone.mux.selector.close()


def test_a_publisher_woken_with_it_bounds_it_by_its_lead(kernel: Kernel) -> None:
    """A plant that declared it publishes a step ahead (AHEAD) lets the boards sampling it,
    woken with it, run that far: its wake plus its lead, or less if something else comes
    sooner; without a lead, not at all."""
    board, plant = peer("board", lookahead=True), peer("plant")
    kernel.signals.open(board, "plant.x", subscribe=True, publish=False)
    kernel.signals.open(plant, "plant.x", subscribe=False, publish=True)
    assert granted(kernel, board, [board, plant], 1_000) is None
    plant.publish_lead = 20_000
    assert granted(kernel, board, [board, plant], 1_000) == 21_000
    plant.publish_lead = 1_000_000  # (a frame not begun yet comes sooner)
    assert granted(kernel, board, [board, plant], 1_000) == 37_000
    plant.next_wake = 5_000  # not woken now: its next wake, as before
    assert granted(kernel, board, [board], 1_000) == 5_000


def test_the_kernel_holds_a_publisher_to_its_lead(kernel: Kernel) -> None:
    """AHEAD only before the first yield; from then on (virtual time) a value held from
    sooner than the lead after the wake is a protocol error, in the C path and Python's."""
    plant = peer("plant")
    index = kernel.signals.open(plant, "plant.x", subscribe=False, publish=True)
    ahead = memoryview(p.TIME_BODY.pack(1_000_000))
    kernel.requests.on_ahead(plant, ahead)
    assert plant.publish_lead == 1_000_000 and plant.lead_enforced == 0
    with pytest.raises(ProtocolError, match="not negative"):
        kernel.requests.on_ahead(plant, memoryview(p.TIME_BODY.pack(-1)))
    kernel.clock.now = 0
    first = p.SIGNAL_RECORD.pack(p.SIGNAL_LINE, 0, index, 0, 8, 1.0)
    kernel.requests.accept_frames(plant, memoryview(first))  # its initial value, at 0
    kernel.signals.deliver_due(0)
    plant.awaiting = True
    kernel.roster.awaiting = 1
    kernel.requests.finish_yield(plant, 1_000_000)
    assert plant.joined and plant.lead_enforced == 1_000_000
    with pytest.raises(ProtocolError, match="before its first yield"):
        kernel.requests.on_ahead(plant, ahead)
    kernel.clock.now = 1_000_000
    on_time = p.SIGNAL_RECORD.pack(p.SIGNAL_LINE, 2_000_000, index, 0, 8, 2.0)
    kernel.requests.accept_frames(plant, memoryview(on_time))
    assert kernel.signals.next_event() == 2_000_000
    early = p.SIGNAL_RECORD.pack(p.SIGNAL_LINE, 1_500_000, index, 0, 8, 3.0)
    with pytest.raises(ProtocolError, match="1000000 ns ahead of its wake"):
        kernel.requests.accept_frames(plant, memoryview(early))
