"""A system file's firmware, imported before anything starts, as its board process will
import it (the same ``pythonpath``): a module that raises, exits or does not finish importing
is one clear error naming the board's key, instead of a silent exit or a hang."""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench.errors import BenchError, ConfigError


def importable(check: Any, where: str, firmware: str, pythonpath: tuple[Path, ...]) -> None:
    """The firmware must load here as it will in its board process (same ``pythonpath``)."""
    from firmware_emulators.firmware import load_firmware

    added = [str(p) for p in pythonpath if str(p) not in sys.path]
    sys.path[:0] = added
    try:
        with import_deadline(firmware):
            load_firmware(firmware)
    except BenchError as exc:
        raise check.fail(where, str(exc)) from None
    except SystemExit as exc:  # not an Exception: it would end the command, silently
        raise check.fail(where, f"firmware {firmware!r} exits when imported (SystemExit "
                                f"{exc.code!r}): a module may define, not run") from None
    except Exception as exc:  # the user's module itself fails to import (SyntaxError, ...)
        raise check.fail(where, f"firmware {firmware!r} cannot be imported: "
                                f"{type(exc).__name__}: {exc}") from None
    finally:
        for entry in added:
            sys.path.remove(entry)


# A firmware module that takes longer to import is taken as stuck (HIL_BENCH_IMPORT_DEADLINE,
# seconds, sets another).
IMPORT_DEADLINE_S = 20.0


@contextmanager
def import_deadline(firmware: str) -> Iterator[None]:
    """An import that does not end (a loop at module level) fails after
    :data:`IMPORT_DEADLINE_S` of wall time instead of hanging the command; in the main thread
    only, where a signal can interrupt it (elsewhere the import is not timed)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    deadline = float(os.environ.get("HIL_BENCH_IMPORT_DEADLINE", IMPORT_DEADLINE_S))

    def stuck(signum: int, frame: object) -> None:
        raise ConfigError(f"firmware {firmware!r} did not finish importing within "
                          f"{deadline:g} s (a loop at module level?)")

    previous = signal.signal(signal.SIGALRM, stuck)
    signal.setitimer(signal.ITIMER_REAL, deadline)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
