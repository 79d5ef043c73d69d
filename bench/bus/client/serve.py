"""A participant process's whole life, written once for every ``python -m`` host, plant and
node: join the kernel, set up what it sends and receives, run to the kernel's end. A bench
error (no kernel at the socket, a line it does not have) is one line on stderr and exit
status 2, never a traceback."""

from __future__ import annotations

import sys
from collections.abc import Callable
from contextlib import ExitStack

from bench.bus.client.participant import Participant
from bench.errors import BenchError

# set-up of a joined participant; what it opens for the run (a log file) goes on the stack
SetUp = Callable[[Participant, ExitStack], None]


def serve(name: str, socket: str | None, set_up: SetUp, who: str | None = None) -> int:
    """Run participant ``name`` on the kernel at ``socket``; ``who`` names it in an error."""
    try:
        with Participant(name, socket) as node, ExitStack() as opened:
            set_up(node, opened)
            node.run()
    except BenchError as exc:
        print(f"{who or name}: error: {exc}", file=sys.stderr)
        return 2
    return 0
