"""Test helpers: timed participants run in threads of the test process, observers, checks."""

from __future__ import annotations

import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import can

from bench.bus.client.link import Link
from bench.bus.client.participant import Participant
from bench.errors import BenchError

US = 1_000
# processes a module-scoped fixture keeps across its tests (a browser and its driver), with
# their descendants: the leftover-process check (conftest.py) leaves them to that fixture
LONG_LIVED: set[int] = set()


class ParticipantThread:
    """A :class:`Participant` set up in the caller's thread and run in its own thread."""

    def __init__(
        self, name: str, socket_path: Path, setup: Callable[[Participant], None]
    ) -> None:
        self.participant = Participant(name, socket_path)
        setup(self.participant)
        self.error: BaseException | None = None
        self.reason: str | None = None
        self.thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        try:
            self.reason = self.participant.run()
        except BaseException as exc:  # re-raised in join(), in the test's thread
            self.error = exc
        finally:
            self.participant.close()

    def join(self, timeout: float = 30.0) -> str | None:
        self.thread.join(timeout)
        if self.thread.is_alive():
            raise AssertionError(f"{self.participant.name} still runs after {timeout} s")
        if self.error is not None:
            raise self.error
        return self.reason


def periodic_sender(
    port_line: str, can_id: int, period_ns: int, data: bytes, first_ns: int = 0
) -> Callable[[Participant], None]:
    """Setup for a participant that sends one frame every ``period_ns`` from ``first_ns``."""

    def setup(node: Participant) -> None:
        port = node.port(port_line)
        port.set_filters([])
        node.call_every(
            period_ns,
            lambda: port.send(can.Message(arbitration_id=can_id, is_extended_id=False, data=data)),
            first_ns=first_ns,
        )

    return setup


def drain(bus: can.BusABC, quiet_s: float = 0.5) -> list[can.Message]:
    """Every message a bus yields until it stays quiet for ``quiet_s``."""
    messages = []
    while (msg := bus.recv(quiet_s)) is not None:
        messages.append(msg)
    return messages


def wait_for_bus_time(proc: subprocess.Popen[str], sock: Path, seconds: float,
                      output: Callable[[], str] = lambda: "") -> None:
    """Until the kernel at ``sock`` reports ``seconds`` of bus time (asked, not guessed);
    ``proc`` (the command that started it) must stay alive meanwhile."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        assert proc.poll() is None, output()
        if sock.exists():
            try:
                link = Link("test-watch", timed=False, socket_path=sock)
            except BenchError:
                pass
            else:
                try:
                    if float(link.query("stats")["bus_time_s"]) >= seconds:
                        return
                finally:
                    link.close()
        time.sleep(0.05)  # polling the kernel, not a guess at how long it takes
    raise AssertionError(f"bus time did not reach {seconds} s")


def still_running_after(processes: list[Any], seconds: float) -> list[Any]:
    """The psutil processes that have not ended within ``seconds``. A zombie has ended: with
    its parent killed it waits for PID 1 to reap it (this VM's init reaps 1-2 s later,
    measured), and ``psutil.wait`` would count that time too."""
    import psutil

    deadline = time.monotonic() + seconds
    left = list(processes)
    while left and time.monotonic() < deadline:
        for process in list(left):
            try:
                if process.status() == psutil.STATUS_ZOMBIE:
                    left.remove(process)
            except psutil.NoSuchProcess:
                left.remove(process)
        time.sleep(0.01)
    return left


def traffic_against(log: Path, reference: Path) -> tuple[dict[tuple[int, int], tuple[int, int]],
                                                         float]:
    """A real-time run's log against the same network's virtual one: per (channel, ID) the
    frame counts of each, and the share of frames (the k-th of each ID against the k-th) that
    ended at the same bus time to the nanosecond. In real time the bus does not wait for a late
    participant, so its frames move; those of the participants that kept up do not."""
    from collections import Counter

    import numpy as np

    from bench.decode.blf_arrays import BlfArrayReader

    def columns(path: Path) -> dict[tuple[int, int], np.ndarray]:
        with BlfArrayReader(path) as reader:
            frames = [(int(c), int(i), float(t)) for part in reader for c, i, t, e in zip(
                part.channel, part.can_ids, part.stamps - reader.start, part.error,
                strict=True) if not e]
        out: dict[tuple[int, int], list[float]] = {}
        for channel, can_id, stamp in frames:
            out.setdefault((channel, can_id), []).append(stamp)
        return {key: np.rint(np.array(v) * 1e9) for key, v in out.items()}

    mine, theirs = columns(log), columns(reference)
    counts = {key: (len(mine.get(key, ())), len(theirs.get(key, ())))
              for key in sorted(set(mine) | set(theirs))}
    same = Counter[bool]()
    for key, stamps in mine.items():
        other = theirs.get(key, np.zeros(0))
        n = min(len(stamps), len(other))
        same[True] += int((stamps[:n] == other[:n]).sum())
        same[False] += len(stamps) - int((stamps[:n] == other[:n]).sum())
    total = same[True] + same[False]
    return counts, (same[True] / total if total else 0.0)


@contextmanager
def heard_on(bus: can.BusABC) -> Iterator[list[can.Message]]:
    """Every frame ``bus`` receives while the block runs, taken as it comes by a thread (a
    socket's buffer holds only a few hundred), in the order it came."""
    frames: list[can.Message] = []
    stop = threading.Event()

    def listen() -> None:
        while not stop.is_set():
            msg = bus.recv(0.05)
            if msg is not None:
                frames.append(msg)

    listener = threading.Thread(target=listen, daemon=True)
    listener.start()
    try:
        yield frames
    finally:
        stop.set()
        listener.join(5)
