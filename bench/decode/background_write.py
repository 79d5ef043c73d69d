"""Writing a decoded log's text while the next chunk is decoded.

Writing is a third or more of decoding a log to text: the kernel copies every byte into the
page cache, 0.2-0.6 s for the 200 MB of a million frames as JSON lines on this project's
machine, while the process waits in ``write`` with the GIL released. A thread of its own
does the writing, so that the copy overlaps the decoding of the next chunk. At most
``depth`` chunks wait, so memory stays bounded. An error in the write (a full disk, a reader
gone with ``| head``) is raised in the caller's thread, at its next ``put`` or at the end. It
is never lost with the thread.
"""

from __future__ import annotations

import queue
import threading
from types import TracebackType
from typing import TextIO

DEPTH = 2  # chunks waiting to be written
POLL_S = 0.1  # how often a full queue is looked at for a writer that failed


class BackgroundWriter:
    def __init__(self, out: TextIO, depth: int = DEPTH) -> None:
        self.out = out
        self.chunks: queue.Queue[str | None] = queue.Queue(depth)
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._write, name="decode-writer", daemon=True)
        self.thread.start()

    def _write(self) -> None:
        while (text := self.chunks.get()) is not None:
            if self.error is not None:
                continue  # failed: drain what is still put, write nothing more
            try:
                self.out.write(text)
            except BaseException as exc:  # raised again in the caller's thread
                self.error = exc

    def put(self, text: str) -> None:
        while True:
            self._raise_if_failed()
            try:
                self.chunks.put(text, timeout=POLL_S)
                return
            except queue.Full:
                continue

    def _raise_if_failed(self) -> None:
        if self.error is not None:
            raise self.error

    def __enter__(self) -> BackgroundWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.chunks.put(None)  # the writer drains the queue and ends (it never blocks for long)
        self.thread.join()
        if kind is None:
            self._raise_if_failed()
