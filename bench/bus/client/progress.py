"""A progress bar of bus time against the scenario's duration, for runs on a terminal.

A thread connects to the kernel as an untimed client (it opens no line, so it receives no
frames and cannot hold bus time back) and asks for the bus time four times a second."""

from __future__ import annotations

import threading
from pathlib import Path
from types import TracebackType

from bench.bus.client.link import Link
from bench.errors import BenchError

POLL_S = 0.25


class BusProgress:
    def __init__(self, socket_path: Path, duration_s: float, title: str) -> None:
        self.socket_path, self.duration_s, self.title = socket_path, duration_s, title
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bus-progress", daemon=True)

    def __enter__(self) -> BusProgress:
        self._thread.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._stop.set()
        self._thread.join(timeout=2)

    def _run(self) -> None:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        columns = (TextColumn("{task.description}"), BarColumn(),
                   TextColumn("{task.completed:.2f} / {task.total:g} s bus time"),
                   TimeElapsedColumn())
        try:
            link = Link("progress", timed=False, socket_path=self.socket_path)
        except BenchError:
            return  # the run is already over, or the kernel went away: nothing to show
        try:
            with Progress(*columns, transient=True) as bar:
                task = bar.add_task(self.title, total=self.duration_s)
                while not self._stop.wait(POLL_S):
                    try:
                        now = float(link.query("stats").get("bus_time_s", 0.0))
                    except (BenchError, OSError):
                        return  # the run ended between two polls
                    bar.update(task, completed=min(now, self.duration_s))
        finally:
            link.close()
