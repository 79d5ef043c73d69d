"""A fault on a serial link: a burst of seeded random bytes written into it at a bus time, as
a loose connector or a second device on the line would. Every other endpoint receives them
interleaved with what the link's own sender is sending.

    python -m bench.scenarios.link_noise --link gui --at 3.0 --count 64 --seed 1
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Sequence

from bench.bus.participant import Participant
from bench.errors import BenchError


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--link", required=True)
    parser.add_argument("--at", type=float, required=True, help="bus time of the burst, s")
    parser.add_argument("--count", type=int, default=64, help="bytes in the burst")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--name", default="link-noise")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    burst = random.Random(f"noise:{args.seed}").randbytes(args.count)
    try:
        with Participant(args.name, args.socket) as node:
            endpoint = node.serial(args.link)
            node.call_at(round(args.at * 1e9), lambda: endpoint.write(burst))
            node.run()
    except BenchError as exc:
        print(f"{args.name}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
