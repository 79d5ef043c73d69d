"""The scenarios users type, gathered from the systems' packages: each lists its own (and its
default fault campaign, read by :mod:`bench.faults.matrix`) in ``bench/systems/<name>/
catalog.py``, and a system is known by its one line in :data:`bench.systems.seeds.SYSTEMS`."""

from __future__ import annotations

import importlib
from functools import cache
from types import ModuleType

from bench.errors import ConfigError
from bench.scenarios.scenario import Scenario
from bench.systems.seeds import SYSTEMS


@cache
def catalog(system: str) -> ModuleType:
    if system not in SYSTEMS:
        raise ConfigError(f"unknown system {system!r}; choose one of {', '.join(SYSTEMS)}")
    return importlib.import_module(f"bench.systems.{system}.catalog")


SCENARIOS: dict[str, Scenario] = {
    s.name: s for system in SYSTEMS for s in catalog(system).SCENARIOS}


def scenario(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None
