"""Firmware apps, found by name: ``sampler`` here, more from the entry-point group
``hil_bench.firmware`` (``name = "package.module:setup"``). A firmware is a function
``setup(board)`` that configures peripherals and registers its interrupts."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Any

from bench.errors import ConfigError

FIRMWARE = {
    "sampler": "firmware_emulators.firmware.sampler:setup",
    "bus-load": "firmware_emulators.firmware.bus_load:setup",
    "palexo-master": "firmware_emulators.firmware.palexo.master:setup",
    "transp-joint": "firmware_emulators.firmware.transp.joint:setup",
}

Setup = Callable[[Any], None]


def available() -> dict[str, str]:
    found = dict(FIRMWARE)
    for ep in entry_points(group="hil_bench.firmware"):
        found.setdefault(ep.name, ep.value)
    return found


def load_firmware(name: str) -> Setup:
    """A registered name, or ``package.module:function`` for firmware outside the registry."""
    known = available()
    if name not in known and ":" not in name:
        raise ConfigError(f"unknown firmware {name!r}; available: {', '.join(sorted(known))}")
    module_name, _, attr = known.get(name, name).partition(":")
    try:
        setup: Setup = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"firmware {name!r} cannot be loaded: {exc}") from exc
    return setup
