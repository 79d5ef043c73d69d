"""Named physical values at a board's pins, with sample-and-hold semantics.

The plant (or a test, or ``--param``) sets inputs; peripherals read the value most recently set
before the bus time they sample at. Outputs (motor commands, enable lines) are recorded with the
bus time they were written at, for the plant to read.
"""

from __future__ import annotations

from collections import deque

from bench.bus.client.participant import SignalIn, SignalOut
from bench.errors import ConfigError
from firmware_emulators.hal.node import Node


class Inputs:
    """Values set locally (tests, ``--param``) or bound to the plant's I/O signals."""

    def __init__(self, node: Node | None = None) -> None:
        self.node = node
        self._values: dict[str, float] = {}
        self._bound: dict[str, SignalIn] = {}

    def set(self, name: str, value: float) -> None:
        self._values[name] = float(value)

    def bind(self, name: str, signal: str | None = None) -> None:
        """Read ``name`` from the kernel's I/O signal ``signal`` (default: the same name)."""
        if self.node is None:
            raise ConfigError("these inputs belong to no participant; nothing to bind to")
        self._bound[name] = self.node.signal_in(signal or name)

    def get(self, name: str) -> float:
        bound = self._bound.get(name)
        if bound is not None:
            if bound.value is None:
                raise ConfigError(f"input {name!r}: signal {bound.name!r} has no value yet")
            return bound.value
        try:
            return self._values[name]
        except KeyError:
            known = ", ".join(sorted({*self._values, *self._bound})) or "none yet"
            raise ConfigError(f"no input named {name!r} (inputs: {known})") from None


HISTORY = 1_000  # writes kept


class Outputs:
    """Values the board writes, with their bus times; published as I/O signals when bound."""

    def __init__(self, node: Node | None = None) -> None:
        self.node = node
        self.values: dict[str, float] = {}
        # the latest writes (tests, debugging): bounded, so a long run's memory stays flat
        self.history: deque[tuple[int, str, float]] = deque(maxlen=HISTORY)
        self._bound: dict[str, SignalOut] = {}

    def bind(self, name: str, signal: str | None = None) -> None:
        if self.node is None:
            raise ConfigError("these outputs belong to no participant; nothing to bind to")
        self._bound[name] = self.node.signal_out(signal or name)

    def write(self, now_ns: int, name: str, value: float) -> None:
        """Set ``name``; a bound output is published only when its value changes (its
        subscribers hold the last one), which spares the kernel one update per write."""
        value = float(value)
        changed = self.values.get(name) != value
        self.values[name] = value
        self.history.append((now_ns, name, value))
        bound = self._bound.get(name)
        if bound is not None and changed:
            bound.publish(value, at_ns=now_ns)
