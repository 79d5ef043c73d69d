"""Several C boards in one process (docs/c-firmware.md): each keeps its own globals, even two
boards of one build; the bus log is the same packed as per board; and a board's crash names
it, ending the boards of its process with it."""

from __future__ import annotations

from pathlib import Path

import can

from hil_tests.c_firmware.c_systems import up
from hil_tests.c_firmware.firmware_snippets import LISTENER, SEND_N, timer_board

SENDER = timer_board(SEND_N)


def two_lines(directory: Path, placement: str, sender: str = SENDER) -> Path:
    """A sender and a listener on each of two lines, both senders one build (one source, no
    defines), both listeners another: a shared global would count twice as fast."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "sender.c").write_text(sender)
    (directory / "listener.c").write_text(LISTENER)
    text = [f'name = "packed"\nduration = 0.02\nplacement = {placement}\n']
    for line in ("left", "right"):
        text.append(f'[[line]]\nname = "{line}"\nbitrate = 500000\n')
    for line in ("left", "right"):
        for role in ("sender", "listener"):
            text.append(f'[[board]]\nname = "{role.title()}{line.title()}"\nmodel = "f28379d"\n'
                        f'can = {{ A = "{line}" }}\nfirmware = {{ c = ["{role}.c"] }}\n')
    path = directory / "system.toml"
    path.write_text("\n".join(text))
    return path


def counts(log: Path) -> dict[int, list[int]]:
    """The counter of each frame, by the log's channel (its line)."""
    found: dict[int, list[int]] = {}
    for m in can.LogReader(str(log)):
        found.setdefault(m.channel, []).append(m.data[0] | m.data[1] << 8)
    return found


def test_boards_of_one_build_in_one_process_keep_their_own_globals(tmp_path: Path) -> None:
    logs = []
    for placement in ("1", '"per-board"'):
        log = tmp_path / f"{len(logs)}.blf"
        done = up(two_lines(tmp_path / str(len(logs)), placement), "--log", log)
        assert done.returncode == 0, done.stdout + done.stderr
        logs.append(log.read_bytes())
        by_line = counts(log)
        assert len(by_line) == 2, by_line
        for values in by_line.values():  # 1 kHz for 20 ms, each sender counting alone
            assert values == list(range(len(values))) and len(values) >= 19, values
    assert logs[0] == logs[1]


def test_a_packed_boards_crash_names_it_and_ends_its_process(tmp_path: Path) -> None:
    crasher = timer_board("    if (n == 5) *(volatile int *)NULL = 1;\n" + SEND_N)
    done = up(two_lines(tmp_path, "1", sender=crasher))
    assert done.returncode != 0
    output = done.stdout + done.stderr
    assert ("boards ListenerLeft, SenderLeft, ListenerRight, SenderRight exited with code 3"
            in output), output
    assert ("board SenderLeft (TMS320F28379D): firmware crashed with SEGV in ISR tickISR at "
            "bus time 0.006" in output), output
