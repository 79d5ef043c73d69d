"""The kernel's bus log: every frame and error frame, stamped with its EOF's bus time.

A BLF log's objects are made in C as the kernel delivers frames, and written in containers by
:class:`~bench.bus.server.blf_file.BlfFile` (the file python-can's writer would write). Every
other format is written through python-can's ``Logger``, the format following the file's
suffix. Binary and vendor formats number their channels: there a line is logged as its index in
the configuration (BLF/ASC/TRC show it as index + 1); text formats keep the line's name. Read
back, every frame's timestamp is its bus time.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import can

from bench.bus.config import NUMBERED_CHANNEL_FORMATS
from bench.bus.server._core import BlfObjects
from bench.bus.server.blf_file import BlfFile
from bench.bus.server.line import CanLine, Frame
from bench.units import NS_PER_S


class BusLog:
    def __init__(self, path: Path, lines: list[CanLine]) -> None:
        self._blf = BlfFile(path) if path.suffix.lower() == ".blf" else None
        self._writer: can.Listener | None = None if self._blf else can.Logger(str(path))
        numbered = path.suffix.lower() in NUMBERED_CHANNEL_FORMATS
        self._channel: dict[str, str | int] = {
            line.name: (i if numbered else line.name) for i, line in enumerate(lines)
        }

    @property
    def sink(self) -> BlfObjects | Callable[[CanLine, int, Frame | None], None]:
        """What the kernel's delivery logs each frame to: the BLF objects, or :meth:`write`."""
        return self._blf.objects if self._blf else self.write

    def write(self, line: CanLine, t: int, frame: Frame | None) -> None:
        """A frame, or an error frame (``frame`` None), that ended at bus time ``t``."""
        if self._writer is None:
            return
        channel = self._channel[line.name]
        if frame is None:
            msg = can.Message(timestamp=t / NS_PER_S, is_error_frame=True, channel=channel)
        else:
            msg = can.Message(
                timestamp=t / NS_PER_S, arbitration_id=frame.can_id,
                is_extended_id=frame.extended, is_remote_frame=frame.remote, dlc=frame.dlc,
                data=b"" if frame.remote else frame.data[: frame.dlc], channel=channel,
                is_rx=True,
            )
        self._writer(msg)

    def flush(self) -> None:
        """Write what has gathered (BLF: whole containers)."""
        if self._blf is not None:
            self._blf.flush()

    def stop(self) -> None:
        if self._blf is not None:
            self._blf.close()
        if self._writer is not None:
            self._writer.stop()
            self._writer = None
