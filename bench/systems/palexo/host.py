"""The PALExo host as a participant: ``HostCommand`` every 20 ms (mode, control law, friction
compensation, load), through the DBC, from bus time 0 to the end of the run.

    python -m bench.systems.palexo.host --mode squat --controller smc-dob --load 25

The law goes out by its number in the master's list of laws (``CONTROLLERS``, which the DBC's
value table of ``Controller`` follows), not by rewriting its name into the DBC's spelling.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from bench.bus.client.serve import serve
from bench.host.controller import command_every
from firmware_emulators.firmware.palexo.force_control import CONTROLLERS
from firmware_emulators.firmware.palexo.network import LINES, database

PERIOD_NS = 20_000_000


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", required=True)
    parser.add_argument("--controller", default="smc-dob", choices=CONTROLLERS)
    parser.add_argument("--compensation", default="identified")
    parser.add_argument("--load", type=float, default=0.0)
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    command = {"Mode": args.mode, "Controller": CONTROLLERS.index(args.controller),
               "FrictionCompensation": args.compensation, "LoadMass": args.load}
    return serve("Host", args.socket, lambda node, _: command_every(
        node, database(LINES["L"]), "Host", LINES["L"], "HostCommand", command, PERIOD_NS),
        "host")


if __name__ == "__main__":
    raise SystemExit(main())
