"""Channels of a two-line log: each is described by its own DBC, a channel no DBC names is left
out (and said so), never folded into one that is named; channel 0 is printed as 0."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import can
import cantools
import pytest

DBC_DIR = Path(__file__).resolve().parents[2] / "dbc"
LEFT, RIGHT = DBC_DIR / "palexo_left.dbc", DBC_DIR / "palexo_right.dbc"
LEFT_FRAMES, RIGHT_FRAMES = 300, 200


def bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", *args], capture_output=True,
                          text=True, timeout=120)


def two_line_log(path: Path) -> Path:
    """300 frames of one left-line message on channel 0, 200 on channel 1 (the right line's
    first message, and every tenth a left-line ID: what folding would miscount)."""
    left, right = (cantools.database.load_file(p) for p in (LEFT, RIGHT))
    lmsg, rmsg = left.messages[0], right.messages[0]
    with can.Logger(str(path)) as log:
        for i in range(LEFT_FRAMES):
            log(can.Message(timestamp=0.004 * i, arbitration_id=lmsg.frame_id,
                            is_extended_id=False, data=bytes(lmsg.length), channel=0))
        for i in range(RIGHT_FRAMES):
            spec = lmsg if i % 10 == 0 else rmsg
            log(can.Message(timestamp=0.004 * i + 0.001, arbitration_id=spec.frame_id,
                            is_extended_id=False, data=bytes(spec.length), channel=1))
    return path


@pytest.fixture
def log(tmp_path: Path) -> Path:
    return two_line_log(tmp_path / "two.blf")


def test_timing_counts_only_the_channel_named(log: Path) -> None:
    done = bench("timing", str(log), "--dbc", f"0={LEFT}")
    assert done.returncode == 0, done.stderr
    lines = json.loads(done.stdout)["lines"]
    assert set(lines) == {"0"} and lines["0"]["frames"] == LEFT_FRAMES
    assert f"{RIGHT_FRAMES} frame(s) on channel 1 left out" in done.stderr


def test_timing_with_a_dbc_per_channel_reports_each_line_under_its_name(log: Path) -> None:
    done = bench("timing", str(log), "--dbc", f"0:palexo.left={LEFT}",
                 "--dbc", f"1:palexo.right={RIGHT}")
    assert done.returncode == 0, done.stderr
    lines = json.loads(done.stdout)["lines"]
    assert {k: v["frames"] for k, v in lines.items()} == {
        "palexo.left": LEFT_FRAMES, "palexo.right": RIGHT_FRAMES}
    assert done.stderr == ""


def test_a_dbc_without_channel_describes_each_channel_on_its_own(log: Path) -> None:
    done = bench("timing", str(log), "--dbc", str(LEFT))
    lines = json.loads(done.stdout)["lines"]
    assert {k: v["frames"] for k, v in lines.items()} == {"0": LEFT_FRAMES, "1": RIGHT_FRAMES}


def test_decode_prints_channel_0_in_every_format(log: Path) -> None:
    text = bench("decode", "--dbc", f"0={LEFT}", str(log))
    assert text.returncode == 0, text.stderr
    assert {line.split()[1] for line in text.stdout.splitlines()} == {"0"}
    assert len(text.stdout.splitlines()) == LEFT_FRAMES
    assert f"{RIGHT_FRAMES} frame(s) on channel 1 left out" in text.stderr
    rows = [json.loads(line) for line in bench("decode", "--dbc", f"0={LEFT}", "--format",
                                               "jsonl", str(log)).stdout.splitlines()]
    assert {row["line"] for row in rows} == {"0"}
    table = list(csv.DictReader(io.StringIO(bench("decode", "--dbc", f"0={LEFT}", "--format",
                                                  "csv", str(log)).stdout)))
    assert {row["line"] for row in table} == {"0"}


def test_decode_takes_a_dbc_per_channel_and_keeps_the_log_order(log: Path) -> None:
    done = bench("decode", "--dbc", f"0:palexo.left={LEFT}", "--dbc",
                 f"1:palexo.right={RIGHT}", "--format", "jsonl", str(log))
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(rows) == LEFT_FRAMES + RIGHT_FRAMES
    assert [row["timestamp"] for row in rows] == [m.timestamp for m in can.LogReader(log)]
    right = [row for row in rows if row["line"] == "palexo.right"]
    # the left-line ID on the right line is unknown to the right line's DBC
    assert sum("undecoded" in row for row in right) == RIGHT_FRAMES // 10
    assert all("signals" in row for row in rows if row["line"] == "palexo.left")


@pytest.mark.parametrize(("args", "needle"), [
    (["--dbc", f"0={LEFT}", "--dbc", f"0={RIGHT}"], "two DBC files for channel 0"),
    (["--dbc", f"0:x={LEFT}", "--dbc", f"1:x={RIGHT}"], "are both called x"),
    (["--dbc", f"={LEFT}"], "write [CHANNEL[:NAME]=]FILE"),
])
def test_mistakes_in_the_channel_form_are_one_line(log: Path, args: list[str],
                                                   needle: str) -> None:
    done = bench("timing", str(log), *args)
    assert done.returncode == 2 and needle in done.stderr and len(
        done.stderr.splitlines()) == 1, done.stderr


def test_a_named_channel_keeps_its_own_dbc_beside_a_default_one() -> None:
    """The default DBC describes the channels not named, never one that is."""
    from bench.cli.dbc_args import DbcMap

    both = DbcMap.parse([f"0:left={LEFT}", str(RIGHT)])
    assert both.lookup("0") is not None and both.lookup("0").path == LEFT
    assert both.lookup("0").label("0") == "left"
    assert both.lookup("1") is not None and both.lookup("1").path == RIGHT
    assert both.lookup("7") is both.lookup("1")  # any other channel: the default
    assert DbcMap.parse([f"0={LEFT}"]).lookup("1") is None  # no default: not described
