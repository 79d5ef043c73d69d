"""Where a run's recording goes (kept apart from the recorder so that naming it does not
import the Rerun SDK)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class RecordSpec:
    """A file (``--record run.rrd``), a viewer spawned on this machine (``--spawn``, needs a
    display), a remote viewer (``--connect URL``); any combination."""

    path: Path | None = None
    spawn: bool = False
    connect: str | None = None
