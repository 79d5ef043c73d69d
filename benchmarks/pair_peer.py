"""One side of a two-process CAN throughput test: ``pair_peer.py IFACE send|receive N SOCKET``.

IFACE is ``simcan`` (SOCKET is the kernel socket) or ``udp_multicast`` (SOCKET is ``-``).
The sender sends N 8-byte frames, numbered, as fast as the bus takes them; the receiver prints
one JSON line: frames received, rate over the receive window, loss, and whether order held.
"""

from __future__ import annotations

import json
import sys
import time

import can


def open_bus(interface: str, socket_path: str) -> can.BusABC:
    if interface == "simcan":
        return can.Bus(interface="simcan", channel="pair", socket=socket_path)
    from can.interfaces.udp_multicast import UdpMulticastBus

    return can.Bus(interface="udp_multicast", channel=UdpMulticastBus.DEFAULT_GROUP_IPv4)


def main() -> int:
    interface, role, count, socket_path = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    with open_bus(interface, socket_path) as bus:
        if role == "send":
            for seq in range(count):
                bus.send(can.Message(arbitration_id=0x100, is_extended_id=False,
                                     data=seq.to_bytes(4, "big") + bytes(4)))
            return 0
        print("ready", flush=True)
        seqs: list[int] = []
        first = last = 0.0
        while len(seqs) < count and (msg := bus.recv(3.0)) is not None:
            last = time.monotonic()
            first = first or last
            seqs.append(int.from_bytes(msg.data[:4], "big"))
        window = max(last - first, 1e-9)
        print(json.dumps({"received": len(seqs), "rate": len(seqs) / window,
                          "loss": 1 - len(seqs) / count, "in_order": seqs == sorted(seqs)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
