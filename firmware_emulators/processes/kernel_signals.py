"""The plant's signals for a board whose CAN runs on a python-can bus (``--bus``).

A board on the real-time board runner has no kernel for its CAN, but its pins still belong to
the plant, which runs in the kernel's clock. This connects the board to a realtime kernel as an
observer: it subscribes to the signals its firmware samples and publishes the ones it drives,
and it takes the kernel's bus time as its own clock (the wall clock since bus time 0), so that
what it does on the external bus and what the plant sees happen in one time base. It waits for
bus time to start, and the kernel's end of the run ends the board.
"""

from __future__ import annotations

import time
from pathlib import Path

from bench.bus import protocol as p
from bench.bus.client.link import Link
from bench.bus.client.participant import SignalIn
from bench.errors import BenchTimeoutError, ConfigError, KernelStopped

START_TIMEOUT_S = 60.0


class KernelSignalOut:
    """A signal the board drives: each value holds from when the kernel reads it."""

    def __init__(self, owner: KernelSignals, name: str) -> None:
        self.owner, self.link, self.name = owner, owner.link, name
        self.index = self.link.open_signal(name, subscribe=False, publish=True)
        self.value: float | None = None
        self.updates = 0

    def publish(self, value: float, at_ns: int | None = None) -> None:
        self.value = float(value)
        self.updates += 1
        if self.owner.ended is not None:
            return  # the run is over: the pin drives nothing any more
        record = p.pack_record(p.SIGNAL_LINE, p.NOW, self.index, 0, 8,
                               p.SIGNAL_VALUE.pack(self.value))
        try:
            self.link.send(bytes((p.SEND,)) + record)
        except KernelStopped as exc:  # the run ended (its ENDED not read yet): so does the board
            self.owner.ended = str(exc)


class KernelSignals:
    def __init__(self, name: str, socket: str | Path) -> None:
        self.link = Link(f"{name}-signals", False, socket)
        if not self.link.realtime:
            self.link.close()
            raise ConfigError("a board on a python-can bus takes its signals from a kernel in "
                              "--clock realtime; this kernel runs in virtual time")
        self.inputs: dict[int, SignalIn] = {}
        self.ended: str | None = None

    def signal_in(self, name: str) -> SignalIn:
        index = self.link.open_signal(name, subscribe=True, publish=False)
        return self.inputs.setdefault(index, SignalIn(name))

    def signal_out(self, name: str) -> KernelSignalOut:
        return KernelSignalOut(self, name)

    def wait_for_start(self) -> float:
        """The ``time.monotonic()`` of bus time 0, once bus time has started."""
        deadline = time.monotonic() + START_TIMEOUT_S
        while True:
            origin = self.link.query("clock")
            if origin["started"]:
                return float(origin["t0_monotonic"])
            if time.monotonic() > deadline:
                raise BenchTimeoutError(f"bus time did not start within {START_TIMEOUT_S:g} s")
            time.sleep(0.001)

    def wait_for_inputs(self) -> None:
        """Until every subscribed signal has its first value (the plant publishes at bus time
        0, but on a loaded machine it can reach this process after the board's first ISR,
        which would then read an input that has none)."""
        deadline = time.monotonic() + START_TIMEOUT_S
        while self.ended is None and any(s.value is None for s in self.inputs.values()):
            if time.monotonic() > deadline:
                missing = sorted(s.name for s in self.inputs.values() if s.value is None)
                raise BenchTimeoutError(f"no value of {', '.join(missing)} within "
                                        f"{START_TIMEOUT_S:g} s of bus time's start")
            self.poll(wait_s=0.05)  # (returns as soon as an update comes)

    def poll(self, wait_s: float = 0.0) -> None:
        """Take the signal updates that have arrived (waiting up to ``wait_s`` for the first);
        note the end of the run."""
        while self.ended is None:
            try:
                packet = self.link.recv(wait_s)
                wait_s = 0.0
            except KernelStopped as exc:
                self.ended = str(exc)
                return
            if packet is None:
                return
            if packet[0] == p.ENDED:
                self.ended = p.ended_reason(packet)
            elif packet[0] == p.DELIVER:
                for record in p.iter_records(memoryview(packet)[1:]):
                    signal = self.inputs.get(record[2]) if record[0] == p.SIGNAL_LINE else None
                    if signal is not None:
                        signal._update(record[1], record[5])

    def close(self) -> None:
        self.link.close()
