"""The kernel's bus log: every frame and error frame, stamped with its EOF's bus time.

Written through python-can's ``Logger``, so the format follows the file's suffix. Binary and
vendor formats number their channels: there a line is logged as its index in the configuration
(BLF/ASC/TRC show it as index + 1); text formats keep the line's name. Read back, every
frame's timestamp is its bus time.
"""

from __future__ import annotations

from pathlib import Path

import can

from bench.bus.config import NUMBERED_CHANNEL_FORMATS
from bench.bus.server.line import CanLine, Frame
from bench.units import NS_PER_S


class BusLog:
    def __init__(self, path: Path, lines: list[CanLine]) -> None:
        self._writer: can.Listener | None = can.Logger(str(path))
        if isinstance(self._writer, can.BLFWriter):
            # python-can counts a BLF's times from its first frame's whole millisecond, and a
            # start before 1990 reads back as 0: bus time would lose up to 999 ms. From 0, the
            # file's times are bus time exactly.
            self._writer.start_timestamp = 0.0
        numbered = path.suffix.lower() in NUMBERED_CHANNEL_FORMATS
        self._channel: dict[str, str | int] = {
            line.name: (i if numbered else line.name) for i, line in enumerate(lines)
        }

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

    def stop(self) -> None:
        if self._writer is not None:
            self._writer.stop()
            self._writer = None
