"""``hil-bench busload`` on DBC files: the table, the exit code, and bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import cantools
from cantools.database import Database, Message, Signal

from bench.timing.busload import bus_load

DEMO = Path(__file__).resolve().parents[2] / "dbc" / "demo.dbc"


def busload(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", "busload", *args],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "COLUMNS": "200"})


def small_dbc(tmp_path: Path) -> Path:
    signal = [Signal("Value", start=0, length=8)]
    db = Database(messages=[
        Message(frame_id=0x100, name="Fast", length=8, signals=signal, cycle_time=2),
        Message(frame_id=0x200, name="Slow", length=2, signals=signal, cycle_time=10),
        Message(frame_id=0x300, name="Event", length=1, signals=signal),
    ])
    path = tmp_path / "small.dbc"
    path.write_text(db.as_dbc_string())
    return path


def test_a_schedulable_dbc_prints_its_table_and_exits_0(tmp_path: Path) -> None:
    path = small_dbc(tmp_path)
    done = busload(str(path))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Fast" in done.stdout and "0x100" in done.stdout and "Event" in done.stdout
    result = bus_load(path)
    fast, slow = result.results
    assert (fast.wcet_ns, slow.wcet_ns) == (135_000, 75_000)  # worst-case bits at 1 us
    assert fast.response_ns == 75_000 + 135_000  # blocked once by Slow, then on the wire
    # Slow: blocked by the event frame (65 us), then Fast may come first (135 us).
    assert slow.response_ns == 65_000 + 135_000 + 75_000
    assert round(result.load, 6) == round(135 / 2000 + 75 / 10000, 6)
    assert result.event_messages == ["Event"]


def test_the_overloaded_demo_network_is_flagged_and_exits_1() -> None:
    # 32 frames of 8 bytes every 4 ms: 108 % at worst-case stuffing (92 % as actually stuffed).
    done = busload(str(DEMO))
    assert done.returncode == 1
    assert "can miss their deadline" in done.stdout and "Node15_Msg2" in done.stdout
    result = bus_load(DEMO)
    assert round(result.load, 3) == round(32 * 135 / 4000, 3)


def test_jitter_makes_a_tight_message_miss(tmp_path: Path) -> None:
    path = small_dbc(tmp_path)
    assert busload(str(path), "--jitter", "Slow=9800").returncode == 1


def test_bad_input_gives_one_line(tmp_path: Path) -> None:
    broken = tmp_path / "broken.dbc"
    broken.write_text("BO_ not a message\n")
    for args, needle in [
        ([str(broken)], "is not a valid DBC file"),
        ([str(tmp_path / "missing.dbc")], "no DBC file at"),
        ([str(small_dbc(tmp_path)), "--jitter", "Nope=5"], "unknown messages: Nope"),
        ([str(small_dbc(tmp_path)), "--bitrate", "2000000"], "5000..1000000"),
    ]:
        done = busload(*args)
        assert done.returncode == 2 and needle in done.stderr, done.stderr
        assert "Traceback" not in done.stderr
    assert cantools.database.load_file(str(DEMO), strict=True).messages


def test_a_dbc_of_thousands_of_messages_is_tabled_whole_in_aligned_text(tmp_path: Path) -> None:
    """10,000 messages took 110 s (the analysis' sums in Python, then rich's layout); the
    analysis is numpy's now, and a table beyond 500 rows is aligned text. The list of misses
    names the first 20 and counts the rest."""
    signal = [Signal("Value", start=0, length=8)]
    db = Database(messages=[
        Message(frame_id=0x10000 + k, name=f"M{k}", length=8, is_extended_frame=True,
                signals=signal, cycle_time=100 + k % 7 * 100) for k in range(2000)])
    path = tmp_path / "big.dbc"
    path.write_text(db.as_dbc_string())
    done = busload(str(path))
    assert done.returncode == 1, done.stderr  # 2000 x 160 us every 100..700 ms: overloaded
    lines = done.stdout.splitlines()
    assert lines[1].split() == ["message", "ID", "DLC", "period", "ms", "bits", "C", "us",
                                "load", "%", "R", "us", "slack", "us"]
    rows = {line.split()[0]: line.split() for line in lines[3:] if line.startswith("M")}
    assert len(rows) == 2000 and rows["M0"][-1] == "ok" and rows["M1999"][-1] == "MISS"
    # by hand: an extended 8-byte frame is 160 bits at worst (Davis Eq. 1 with g = 54), 160 us;
    # the highest priority waits behind one lower frame, then sends: R = 160 + 160 us
    assert rows["M0"][5:8] == ["160", "0.16", "320"]
    misses = next(line for line in lines if "can miss their deadline" in line)
    count = sum(row[-1] == "MISS" for row in rows.values())
    assert misses.startswith(f"{count} message(s) can miss their deadline: ")
    assert misses.endswith(f"and {count - 20} more (in the table)") and len(misses) < 400


def test_the_benchs_own_dbc_files_go_by_name_alone_anywhere(tmp_path: Path) -> None:
    """From a wheel there is no dbc/ folder: the README's ``busload palexo_left.dbc`` works
    from any directory; a file at the path wins; a missing one names the bench's own."""
    def here(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "bench", "busload", *args],
                              capture_output=True, text=True, timeout=60, cwd=tmp_path,
                              env={**os.environ, "COLUMNS": "200"})

    shipped = here("palexo_left.dbc")
    assert shipped.returncode == 0 and "palexo_left.dbc at 1000000 bit/s: worst-case load " \
        "28.7 %" in shipped.stdout, shipped.stderr
    (tmp_path / "palexo_left.dbc").write_text(small_dbc(tmp_path).read_text())
    own = here("palexo_left.dbc")
    assert "MotorCommand_MotorL1" not in own.stdout and "Fast" in own.stdout
    missing = here("palexo_middle.dbc")
    assert missing.returncode == 2 and missing.stderr.strip().endswith(
        "(the bench's own go by name alone: demo.dbc, knee_exo.dbc, palexo_left.dbc, "
        "palexo_right.dbc, transparent_exo.dbc)")
