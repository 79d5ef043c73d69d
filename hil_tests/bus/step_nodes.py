"""Participants for the real-time tests of a late participant, each a process of its own:
``python -m hil_tests.bus.step_nodes ROLE NAME SOCKET``.

* ``receiver``: reads every frame of ``test.line`` as it ends (woken by each), sends nothing.
* ``sleeper`` / ``computer``: every 1 ms of bus time it sends one frame and then takes 5 ms of
  wall time, sleeping or computing (holding its CPU), so that it is always late.
* ``hog``: no participant, a busy loop until it is killed: the computer's load on the CPUs
  without its place on the bus, the control of the computer's experiment (on this 2-core
  machine a busy loop takes half the machine from the other processes, whatever the bus does).
"""

from __future__ import annotations

import sys
import time

from bench.bus.client.participant import Participant

LINE = "test.line"
PERIOD_NS = 1_000_000
STEP_S = 0.005


def main() -> int:
    role, name, socket = sys.argv[1:4]
    if role == "hog":
        while True:
            pass
    with Participant(name, socket) as node:
        if role == "receiver":
            node.port(LINE, wake_on_rx=True)
        else:
            port = node.port(LINE)
            port.set_filters([])

            def step() -> None:
                port.send_frame(0x300, b"\x01\x02")
                until = time.monotonic() + STEP_S
                if role == "sleeper":
                    time.sleep(STEP_S)
                while time.monotonic() < until:
                    pass

            node.call_every(PERIOD_NS, step, first_ns=0)
        node.run()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
