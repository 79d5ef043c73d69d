"""A test node: sends a few periodic frames with seeded phases and payloads.

Each message gets its own phase within the period and its own payload, both drawn from the
node's seed, and carries a rolling counter in its first byte, so a receiver can check that no
frame was lost or reordered. Used by the demo network, the determinism tests and benchmarks::

    python -m firmware_emulators.periodic_node --name node-01 --line demo \
        --ids 0x101,0x102 --period-us 4000 --seed 7
"""

from __future__ import annotations

import argparse
import random
from collections.abc import Sequence

from bench.bus.client.participant import Participant, Port
from bench.bus.client.serve import serve

US = 1000


def start_periodic(
    node: Participant, port: Port, ids: Sequence[int], period_ns: int, seed: int,
    dlc: int = 8, aligned: bool = False, phase_ns: int | None = None,
) -> None:
    """Register one timer per ID on ``node``; phases in whole microseconds from ``seed``
    (one per ID, or one per node when ``aligned``), unless ``phase_ns`` fixes them all."""
    rng = random.Random(seed)
    shared_phase = rng.randrange(period_ns // US) * US if phase_ns is None else phase_ns
    for can_id in ids:
        phase = shared_phase if aligned or phase_ns is not None else (
            rng.randrange(period_ns // US) * US
        )
        payload = bytearray(rng.randbytes(dlc))
        counter = [0]

        def send(can_id: int = can_id, payload: bytearray = payload,
                 counter: list[int] = counter) -> None:
            payload[0] = counter[0] & 0xFF
            counter[0] += 1
            port.send_frame(can_id, bytes(payload))

        node.call_every(period_ns, send, first_ns=phase)


def start_filling(node: Participant, port: Port, can_id: int, period_ns: int) -> None:
    """Keep the transmit queue full: top it up at t = 0 and then every ``period_ns``."""
    seq = [0]

    def top_up() -> None:
        while port.tx_free:
            port.send_frame(can_id, seq[0].to_bytes(4, "big") + b"\xa5\x5a\xc3\x3c")
            seq[0] += 1

    node.call_at(0, top_up)
    node.call_every(period_ns, top_up, first_ns=period_ns)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--name", required=True)
    parser.add_argument("--line", required=True)
    parser.add_argument("--ids", required=True, help="comma-separated IDs, e.g. 0x101,0x102")
    parser.add_argument("--period-us", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--dlc", type=int, default=8, choices=range(1, 9))
    parser.add_argument("--aligned", action="store_true",
                        help="one phase for all IDs of the node (one wake per period)")
    parser.add_argument("--phase-us", type=int,
                        help="one fixed phase for every ID (a SYNC-driven node)")
    parser.add_argument("--fill", action="store_true",
                        help="saturate: keep the transmit queue full with the first ID")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    try:
        ids = [int(text, 0) for text in args.ids.split(",")]
    except ValueError:
        parser.error(f"--ids {args.ids!r}: give comma-separated integers such as 0x101,0x102")
    return serve(args.name, args.socket, lambda node, _: _set_up(node, args, ids),
                 f"periodic_node {args.name}")


def _set_up(node: Participant, args: argparse.Namespace, ids: list[int]) -> None:
    port = node.port(args.line)
    port.set_filters([])  # a pure sender: ask the kernel not to ship it anyone's frames
    phase = None if args.phase_us is None else args.phase_us * US
    if args.fill:
        start_filling(node, port, ids[0], args.period_us * US)
    else:
        start_periodic(node, port, ids, args.period_us * US, args.seed, args.dlc,
                       args.aligned, phase)


if __name__ == "__main__":
    raise SystemExit(main())
