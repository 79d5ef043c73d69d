"""python-can's entry point for ``interface="simcan"``: python-can calls it as it calls a bus
class, and it opens the bus asked for. ``timed=True`` (or "true", "yes", "1", as a config
file or ``--bus-kwarg`` gives it) is a timed participant (:mod:`bench.bus.client.simcan_timed`),
otherwise an observer (:mod:`bench.bus.client.simcan`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import can
from can.typechecking import AutoDetectedConfig

from bench.bus.client.simcan import SimcanBus
from bench.bus.client.simcan_timed import TimedSimcanBus
from bench.errors import ConfigError

TRUE, FALSE = ("1", "true", "yes"), ("0", "false", "no")


def simcan_bus(channel: str | None = None, *, timed: bool | str = False,
               **kwargs: Any) -> can.BusABC:
    flag = str(timed).lower()
    if flag not in TRUE + FALSE:
        raise ConfigError(f"simcan: timed={timed!r}; give true or false")
    if channel is None:
        raise ConfigError("simcan: give a channel, the line's name (for example "
                          "'palexo.left')")
    if flag in FALSE:
        return SimcanBus(channel, **kwargs)
    if kwargs.pop("timestamps", None) not in (None, "bus"):
        raise ConfigError("simcan: a timed bus lives in bus time; timestamps='absolute' is "
                          "for untimed buses")
    return TimedSimcanBus(channel, **kwargs)


def _detect_available_configs() -> Sequence[AutoDetectedConfig]:
    return SimcanBus._detect_available_configs()


# python-can's detect_available_configs asks the interface's entry for its lines
simcan_bus._detect_available_configs = _detect_available_configs  # type: ignore[attr-defined]
