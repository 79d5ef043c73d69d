"""Arbitration never starts a frame of a bus-off node: it is held on the node's port until the
node recovers, and the next pending frame of another node wins instead."""

from __future__ import annotations

from types import SimpleNamespace

from bench.bus.server.line import CanLine, Frame


def frame(can_id: int, sender: str, port: object, seq: int) -> Frame:
    f = Frame(can_id, 0, 1, b"\x00", False, False, 0, object(), sender, seq)
    f.port = port
    return f


def test_a_bus_off_nodes_frame_is_held_and_the_next_one_wins() -> None:
    line = CanLine("t", 1_000_000, 0)
    off = SimpleNamespace(errors=SimpleNamespace(tec=256), held=[])
    fine = SimpleNamespace(errors=SimpleNamespace(tec=0), held=[])
    blocked = frame(0x010, "a", off, 0)  # would win arbitration on its ID
    other = frame(0x200, "b", fine, 1)
    line.submit(blocked)
    line.submit(other)
    assert line.arbitrate(0) is other
    assert off.held == [blocked] and line.pending == 0


def test_an_error_passive_nodes_frame_still_wins() -> None:
    line = CanLine("t", 1_000_000, 0)
    passive = SimpleNamespace(errors=SimpleNamespace(tec=255), held=[])
    first = frame(0x010, "a", passive, 0)
    line.submit(first)
    line.submit(frame(0x200, "b", passive, 1))
    assert line.arbitrate(0) is first and passive.held == []
