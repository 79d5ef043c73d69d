"""Named physical values at a board's pins, with sample-and-hold semantics.

The plant (or a test, or ``--param``) sets inputs; peripherals read the value most recently set
before the bus time they sample at. Outputs (motor commands, enable lines) are recorded with the
bus time they were written at, for the plant to read.
"""

from __future__ import annotations

from bench.errors import ConfigError


class Inputs:
    def __init__(self) -> None:
        self._values: dict[str, float] = {}

    def set(self, name: str, value: float) -> None:
        self._values[name] = float(value)

    def get(self, name: str) -> float:
        try:
            return self._values[name]
        except KeyError:
            known = ", ".join(sorted(self._values)) or "none yet"
            raise ConfigError(f"no input named {name!r} (inputs: {known})") from None


class Outputs:
    def __init__(self) -> None:
        self.values: dict[str, float] = {}
        self.history: list[tuple[int, str, float]] = []

    def write(self, now_ns: int, name: str, value: float) -> None:
        self.values[name] = float(value)
        self.history.append((now_ns, name, float(value)))
