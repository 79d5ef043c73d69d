"""A saturated line: full load, exactly as many frames as the bits allow, nothing lost."""

from __future__ import annotations

import can
import pytest

from bench.bus.client.participant import Participant
from firmware_emulators.periodic_node import start_filling
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain
from hil_tests.reference_wire import INTERMISSION as INTERMISSION_BITS
from hil_tests.reference_wire import reference_frame_bits as frame_bits

SATURATING_ID = 0x300  # always has a full transmit queue
PERIODIC_ID = 0x100  # one frame per millisecond, higher priority
RUN_US = 1_000_000


def saturating_payload(seq: int) -> bytes:
    return seq.to_bytes(4, "big") + b"\xa5\x5a\xc3\x3c"


def periodic_payload(seq: int) -> bytes:
    return seq.to_bytes(4, "big") + bytes(4)


def saturating_sender(node: Participant) -> None:
    port = node.port("sat")
    port.set_filters([])
    start_filling(node, port, SATURATING_ID, 1000 * US)


def periodic_sender(node: Participant) -> None:
    port = node.port("sat")
    port.set_filters([])
    seq = [0]

    def send() -> None:
        data = periodic_payload(seq[0])
        port.send(can.Message(arbitration_id=PERIODIC_ID, is_extended_id=False, data=data))
        seq[0] += 1

    node.call_every(1000 * US, send, first_ns=0)


def test_saturated_line_carries_every_frame_back_to_back(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("sat:1000000", participants=3, until_ns=RUN_US * US)
    received: list[can.Message] = []

    def receiver(node: Participant) -> None:
        port = node.port("sat")
        port.on_message = received.append
        node.call_every(1000 * US, lambda: None)  # a polling firmware's 1 ms tick

    with can.Bus(interface="simcan", channel="sat", socket=str(kernel.socket_path)) as bus:
        threads = [
            ParticipantThread("saturator", kernel.socket_path, saturating_sender),
            ParticipantThread("periodic", kernel.socket_path, periodic_sender),
            ParticipantThread("receiver", kernel.socket_path, receiver),
        ]
        for thread in threads:
            thread.join(120)
        kernel.wait(30)
        observed = drain(bus)

    # Back to back from t = 0: each EOF ends 3 + bits bit times after the previous one.
    end = -INTERMISSION_BITS
    for msg in observed:
        end += INTERMISSION_BITS + frame_bits(msg)
        assert round(msg.timestamp * 1e6) == end
    # ... and no further frame fits: what would have won next ends after 1 s.
    assert not any(m.is_extended_id for m in observed)
    sat = [int.from_bytes(m.data[:4], "big") for m in observed if m.arbitration_id == 0x300]
    per = [int.from_bytes(m.data[:4], "big") for m in observed if m.arbitration_id == 0x100]
    next_start = end + INTERMISSION_BITS
    if next_start >= len(per) * 1000:  # the next periodic frame is already released
        following = can.Message(
            arbitration_id=PERIODIC_ID, is_extended_id=False, data=periodic_payload(len(per))
        )
    else:
        following = can.Message(
            arbitration_id=SATURATING_ID, is_extended_id=False, data=saturating_payload(len(sat))
        )
    assert end <= RUN_US < next_start + frame_bits(following)

    # Nothing lost, nothing reordered, for both receivers.
    assert sat == list(range(len(sat)))
    assert per == list(range(len(per))) and len(per) == 1000
    assert [(m.arbitration_id, bytes(m.data), m.timestamp) for m in received] == [
        (m.arbitration_id, bytes(m.data), m.timestamp) for m in observed
    ]
    line = kernel.report()["lines"]["sat"]
    assert line["frames"] == len(observed)
    # the line was held from 0 to the last EOF and its intermission, up to the run's end: at
    # most 100 % (the intermission past the end made it 100.1 %)
    assert line["load"] == pytest.approx(min(end + INTERMISSION_BITS, RUN_US) / RUN_US,
                                         abs=1e-9)
    assert 0.999 <= line["load"] <= 1.0
    assert line["per_sender"] == {"periodic": len(per), "saturator": len(sat)}
