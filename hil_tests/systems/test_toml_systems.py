"""A system described in TOML runs on the one runner (``hil-bench up``); its timing follows
its description exactly; every mistake in the file is one line naming file, key and what is
allowed (exit 2, no traceback)."""

from __future__ import annotations

import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.procs import Child
from hil_tests.helpers import wait_for_bus_time
from hil_tests.reference_wire import reference_frame_bits

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "two_boards"


def up(*args: str, cwd: Path | None = None,
       env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", "up", *args], capture_output=True,
                          text=True, timeout=120, cwd=cwd,
                          env={"COLUMNS": "200", "PATH": os.environ["PATH"], **(env or {})})


def copy_example(tmp_path: Path, edit: tuple[str, str] | None = None) -> Path:
    target = tmp_path / "two_boards"
    shutil.copytree(EXAMPLE, target, ignore=shutil.ignore_patterns("__pycache__"))
    if edit is not None:
        toml = target / "system.toml"
        text = toml.read_text()
        assert edit[0] in text, edit
        toml.write_text(text.replace(*edit, 1))
    return target / "system.toml"


def sensor_frames(log: Path) -> list[can.Message]:
    return [m for m in can.LogReader(str(log)) if m.arbitration_id == 0x100]


def test_the_example_runs_and_its_report_comes_from_its_dbc(tmp_path: Path) -> None:
    log, report = tmp_path / "run.blf", tmp_path / "report.json"
    done = up(str(copy_example(tmp_path)), "--log", str(log), "--report", str(report))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "two-boards: every process ended cleanly" in done.stdout
    data = json.loads(report.read_text())
    assert data["kind"] == "system" and data["name"] == "two-boards" and data["passed"]
    line = data["timing"]["lines"]["example.can"]
    assert line["messages"]["SensorValue"]["count"] == 199  # 10 ms .. 1.99 s
    assert line["messages"]["ControllerCommand"]["count"] == 199
    assert set(data["timing"]["boards"]) == {"Sensor", "Controller"}
    frames = sensor_frames(log)
    # the controller acts on the counter of the sensor frame 5 ms before it
    commands = [m for m in can.LogReader(str(log)) if m.arbitration_id == 0x200]
    assert [m.data[2] for m in commands[:5]] == [0, 1, 2, 3, 4]
    assert len(frames) == 199


def test_the_bitrate_in_the_file_sets_the_frames_wire_time(tmp_path: Path) -> None:
    loads = {}
    for bitrate in (500000, 125000):
        log, report = tmp_path / f"{bitrate}.log", tmp_path / f"{bitrate}.json"
        system = copy_example(tmp_path / str(bitrate), ("bitrate = 500000",
                                                        f"bitrate = {bitrate}"))
        dbc = system.parent / "two_boards.dbc"  # its Baudrate attribute agrees with the file
        dbc.write_bytes(dbc.read_bytes().replace(b'BA_ "Baudrate" 500000;',
                                                 f'BA_ "Baudrate" {bitrate};'.encode()))
        done = up(str(system), "--duration", "0.5", "--log", str(log), "--report", str(report))
        assert done.returncode == 0, done.stderr
        # every sensor frame starts (its end less its wire time at this bitrate, from the
        # tests' own bit count) exactly 10 ms after the one before: the wire time is the
        # bitrate's, payload by payload (stuff bits differ with the ADC code)
        starts = [m.timestamp - reference_frame_bits(m) / bitrate for m in sensor_frames(log)]
        assert {round(b - a, 6) for a, b in itertools.pairwise(starts)} == {0.01}, bitrate
        loads[bitrate] = json.loads(report.read_text())["timing"]["lines"]["example.can"][
            "load_percent"]
    # the same frames (same seed, same payloads) take four times as long at a quarter the rate
    assert loads[125000] / loads[500000] == pytest.approx(4.0, rel=1e-3), loads


def test_the_period_in_the_file_sets_the_frames_period(tmp_path: Path) -> None:
    log = tmp_path / "fast.blf"
    system = copy_example(tmp_path, ('params = { period_ms = "10" }',
                                     'params = { period_ms = "4" }'))
    done = up(str(system), "--duration", "1", "--log", str(log))
    # the file's own limit on the sensor's period now fails the verdict: exit 1, and says which
    assert done.returncode == 1, done.stderr
    row = next(r for r in done.stdout.splitlines() if "SensorValue: period_mean_ms" in r)
    assert "FAIL" in row and "9.999 .. 10.001" in row
    frames = sensor_frames(log)
    assert len(frames) == 249
    # each frame starts (its EOF less its wire time) exactly one period after the one before
    starts = [m.timestamp - reference_frame_bits(m) / 500_000 for m in frames]
    assert {round(b - a, 7) for a, b in itertools.pairwise(starts)} == {0.004}


def test_a_shipped_dbc_goes_by_its_bare_name_from_a_system_file(tmp_path: Path) -> None:
    """A file beside the system wins; a bare name the bench ships (a wheel has no dbc/ folder)
    is found without a path, and its Baudrate attribute is then checked against the line."""
    from bench.systems.toml_file import load_system

    system = copy_example(tmp_path, ("dbc = \"two_boards.dbc\"", "dbc = \"demo.dbc\""))
    text = system.read_text()
    system.write_text(text[:text.index("[[limit]]")])  # its limits name two_boards.dbc's frames
    with pytest.raises(ValueError, match=r"line\[0\]\.bitrate: 500000, but its DBC's Baudrate "
                                         "attribute says 1000000"):
        load_system(system)
    system.write_text(system.read_text().replace("bitrate = 500000", "bitrate = 1000000", 1))
    assert load_system(system).lines[0].dbc.name == "demo.dbc"  # type: ignore[union-attr]


@pytest.mark.parametrize(("edit", "needle"), [
    (("model = \"f28335\"", "model = \"f2837\""),
     "board[0].model: unknown board model 'f2837' (allowed: f28335, f28379d)"),
    (("firmware = \"firmware:sensor\"", "firmware = \"firmware:nothing\""),
     "board[0].firmware: firmware 'firmware:nothing' cannot be loaded"),
    (("firmware = \"firmware:sensor\"", "firmware = \"nowhere:sensor\""),
     "board[0].firmware: firmware 'nowhere:sensor' cannot be loaded"),
    (("can = { A = \"example.can\" }", "can = { C = \"example.can\" }"),
     "board[0].can.C: the TMS320F28335 has no CAN module C (it has A, B)"),
    (("can = { A = \"example.can\" }", "can = { A = \"other.can\" }"),
     "board[0].can.A: no line 'other.can' is declared (lines: example.can)"),
    (("can = { A = \"example.can\" }", "can = { A = \"example.can\", B = \"example.can\" }"),
     "board[0].can: A, B are all on line 'example.can': each of a board's modules needs a line"),
    (("name = \"Controller\"", "name = \"Sensor\""), "board 'Sensor' is named twice"),
    (("bitrate = 500000", "bitrate = 0"), "line[0].bitrate: must be positive, not 0"),
    (("bitrate = 500000", "bitrate = \"fast\""), "line[0].bitrate: must be int, not 'fast'"),
    # the kernel's own checks, at load with the file and the key, not when the kernel starts
    (("name = \"example.can\"", "name = \"bad name\""),
     "system.toml: line[0].name: line name 'bad name': use letters, digits"),
    (("bitrate = 500000", "bitrate = 2000000"),
     "system.toml: line[0].bitrate: line example.can: bitrate 2000000 bit/s is outside classic"),
    (("dbc = \"two_boards.dbc\"", "dbc = \"missing.dbc\""), "line[0].dbc: no DBC file at"),
    (("dbc = \"two_boards.dbc\"", "dbc = \".\""), "line[0].dbc: "),
    (("node_id = 1", "nodeid = 1"),
     "board[0]: unknown key 'nodeid' (allowed: adc, adc_noise_v, can, firmware,"),
    (("node_id = 1", 'node_id = 1\nspi = { A = "Sensor.angle" }'),
     "board[0].spi: wires an encoder for C firmware (Python firmware attaches its own"),
    (("node_id = 1", 'node_id = 1\nadc = { A0 = "Sensor.volts" }'),
     "board[0].adc: wires ADC inputs for C firmware (Python firmware connects its own"),
    (("seed = 1", "seed = 1\nspeed = 2"), "the file: unknown key 'speed'"),
    (("[[line]]", "[[line]\n"), "not valid TOML"),
    (("line = \"example.can\"\nmessage = \"SensorValue\"", "line = \"other\"\nmessage = \"X\""),
     "limit[0].line: no line 'other' is declared"),
    (("message = \"SensorValue\"", "message = \"Nothing\""),
     "limit[0].message: no message 'Nothing' in the DBC of example.can"),
    (("low = 9.999\nhigh = 10.001", ""), "limit[0]: give 'low', 'high' or both"),
    (("board = \"Controller\"\nfield", "line = \"example.can\"\nboard = \"Controller\"\nfield"),
     "limit[4]: name either a 'line' (and perhaps a 'message') or a 'board'"),
    (("high = 10.001\nclock = \"virtual\"", "high = 10.001\nclock = \"sometimes\""),
     "limit[0].clock: 'sometimes': one of any, virtual, realtime"),
    (("req = \"EX-SRS-1\"           #", "req = 12 #"), "limit[0].req"),
    (("field = \"period_mean_ms\"   # the sensor's", "field = \"period_men_ms\" #"),
     "limit[0].field: 'period_men_ms' is not a field of a message's report; did you mean "
     "'period_mean_ms'?"),
    (("field = \"cpu_load_percent\"", "field = \"cnt\""),
     "limit[4].field: 'cnt' is not a field of a board's report; one of cpu_load_percent"),
])
def test_a_mistake_in_the_file_is_one_line(tmp_path: Path, edit: tuple[str, str],
                                           needle: str) -> None:
    system = copy_example(tmp_path, edit)
    done = up(str(system))
    assert done.returncode == 2, done.stdout + done.stderr
    assert len(done.stderr.splitlines()) == 1, done.stderr
    assert done.stderr.startswith(f"hil-bench up: error: {system}") or \
        done.stderr.startswith("hil-bench up: error: ")
    assert needle in done.stderr, done.stderr


@pytest.mark.parametrize(("module_level", "needle"), [
    ("import sys\nsys.exit(0)\n", "exits when imported (SystemExit 0): a module may define"),
    ("raise SystemExit('no')\n", "exits when imported (SystemExit 'no')"),
    ("while True:\n    pass\n", "did not finish importing within 1 s (a loop at module level?)"),
])
def test_firmware_that_exits_or_loops_at_import_is_one_line(tmp_path: Path, module_level: str,
                                                            needle: str) -> None:
    """Before the fix, ``sys.exit(0)`` in the firmware made ``up`` exit 0 saying nothing, and
    a loop hung it forever."""
    system = copy_example(tmp_path)
    firmware = system.parent / "firmware.py"
    text = firmware.read_text()
    future = "from __future__ import annotations\n"
    firmware.write_text(text.replace(future, future + module_level, 1))
    done = up(str(system), env={"HIL_BENCH_IMPORT_DEADLINE": "1"})
    assert done.returncode == 2, done.stdout + done.stderr
    assert len(done.stderr.splitlines()) == 1, done.stderr
    assert f"board[0].firmware: firmware 'firmware:sensor' {needle}" in done.stderr


def test_a_dbc_that_does_not_parse_is_cantools_message_in_one_line(tmp_path: Path) -> None:
    system = copy_example(tmp_path)
    (system.parent / "two_boards.dbc").write_text("VERSION \"\"\nBO_ 256 Broken: x\n")
    done = up(str(system))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "line[0].dbc: " in done.stderr and "is not a valid DBC file" in done.stderr


def test_a_line_named_twice_and_a_missing_file_are_one_line(tmp_path: Path) -> None:
    system = copy_example(tmp_path)
    text = system.read_text()
    block = text[text.index("[[line]]"):text.index("[[board]]")]
    system.write_text(text.replace(block, block + block, 1))
    done = up(str(system))
    assert done.returncode == 2 and "line 'example.can' is named twice" in done.stderr
    done = up(str(tmp_path / "none.toml"))
    assert done.returncode == 2 and "no system file at" in done.stderr


def test_list_shows_the_systems_in_the_current_directory(tmp_path: Path) -> None:
    """The three seed systems, the files ``up`` runs, and apart those it refuses (before, a
    broken file was listed as a system, and KNEE and TRANSP were not listed)."""
    copy_example(tmp_path)
    (tmp_path / "notes.toml").write_text("title = 'not a system'\n")
    broken = tmp_path / "two_boards" / "broken.toml"  # beside its DBC and firmware
    broken.write_text((tmp_path / "two_boards" / "system.toml").read_text().replace(
        'model = "f28335"', 'model = "f2837"', 1))
    done = subprocess.run([sys.executable, "-m", "bench", "list"], capture_output=True,
                          text=True, timeout=60, cwd=tmp_path)
    _, built_in, runnable, refused, dbcs = done.stdout.split("\n\n")
    assert [line.split()[0] for line in built_in.splitlines()[1:]] == ["palexo", "knee",
                                                                       "transp"]
    assert runnable.splitlines() == [
        "system files here (hil-bench up FILE):",
        "  two_boards/system.toml  two-boards: 2 board(s) on example.can 500000"]
    assert refused.splitlines() == [
        "system files here that hil-bench up refuses:",
        "  two_boards/broken.toml  board[0].model: unknown board model 'f2837' (allowed: f28335, "
        "f28379d)"]
    assert dbcs.strip().endswith("palexo_left.dbc, palexo_right.dbc, transparent_exo.dbc")


def test_up_records_the_lines_that_have_a_dbc(tmp_path: Path) -> None:
    from bench.record.readback import rows_per_entity

    rrd = tmp_path / "run.rrd"
    done = up(str(copy_example(tmp_path)), "--duration", "0.5", "--record", str(rrd))
    assert done.returncode == 0, done.stderr
    assert rows_per_entity(rrd)["/can/example.can/SensorValue/Code"] == 49  # 10 .. 490 ms


def test_an_interrupted_up_keeps_its_log_and_a_report_marked_incomplete(
        tmp_path: Path) -> None:
    """As ``run`` does (before, ``up`` wrote no report at all)."""
    log, report, private = tmp_path / "run.blf", tmp_path / "up.json", tmp_path / "bus"
    private.mkdir(mode=0o700)
    child = Child.python("up", ["-m", "bench", "up", str(copy_example(tmp_path)), "--duration",
                                "3600", "--clock", "realtime", "--log", str(log), "--socket",
                                str(private / "kernel.sock"), "--report", str(report)])
    try:
        # 49 sensor frames by then
        wait_for_bus_time(child.proc, private / "kernel.sock", 0.5, lambda: child.output)
        child.proc.send_signal(signal.SIGINT)
        assert child.wait(30) == 130, child.output
    finally:
        child.stop()
    assert "two-boards: interrupted by SIGINT at" in child.output
    assert f"of 3600 s of bus time; no verdict; kept log {log} up to " in child.output
    assert f"report {report} (marked incomplete)" in child.output
    assert len(sensor_frames(log)) >= 49
    data = json.loads(report.read_text())
    assert data["complete"] is False and data["passed"] is None and data["measurements"] == []
    assert data["kind"] == "system" and data["name"] == "two-boards"
    assert data["interrupted_by"] == "SIGINT" and data["timing"] is None
    assert 0.5 <= data["bus_s"] < 3600 and data["duration_s"] == 3600


def test_an_mf4_log_is_written_and_read_back_through_asammdf(tmp_path: Path) -> None:
    """MF4 is python-can's through asammdf (hil-bench[mf4]: not in the test extra, since
    python-can then imports it at ``import can``; the missing-package path is tested below)."""
    pytest.importorskip("asammdf", reason="MF4 needs asammdf: pip install 'hil-bench[mf4]'")
    log = tmp_path / "run.mf4"
    done = up(str(copy_example(tmp_path)), "--duration", "0.2", "--log", str(log))
    assert done.returncode == 0, done.stderr
    assert len(sensor_frames(log)) == 19  # 10 ms .. 190 ms


def test_a_log_format_whose_package_is_missing_is_one_line_before_the_run(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """Before, ``--log x.mf4`` without asammdf ran the whole run, then a traceback: no
    verdict, no log, no report."""
    from bench import user_files
    from bench.cli.main import main

    monkeypatch.setitem(user_files.NEEDS, ".mf4", ("asammdf_is_not_installed", "mf4"))
    log = tmp_path / "run.mf4"
    assert main(["up", str(copy_example(tmp_path)), "--log", str(log)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"hil-bench up: error: --log {log}: the MF4 format needs asammdf_is_not_installed: "
        "pip install 'hil-bench[mf4]'"]
    assert not log.exists()


@pytest.mark.parametrize("placement", ["per-board", "1"])
def test_a_firmware_asking_for_a_module_the_file_did_not_attach_names_its_board_and_key(
        tmp_path: Path, placement: str) -> None:
    """Before: the process's name (every board of a packed one) and emulate's --can flag."""
    system = copy_example(tmp_path, ('can = { A = "example.can" }\nnode_id = 1',
                                     'can = { B = "example.can" }\nnode_id = 1'))
    done = up(str(system), "--duration", "0.2", "--placement", placement)
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.splitlines() == [
        "hil-bench up: error: board Sensor: its firmware uses TMS320F28335 eCAN-A, which is "
        "not attached to a line (attached: B); attach it: can = { A = \"LINE\" } in a system "
        "file, --can A=LINE with hil-bench emulate"]


def test_a_firmware_that_raises_in_its_setup_shows_its_own_frames_first(tmp_path: Path) -> None:
    system = copy_example(tmp_path)
    firmware = system.parent / "firmware.py"
    firmware.write_text(firmware.read_text().replace(
        "def sensor(board: Any) -> None:\n",
        "def sensor(board: Any) -> None:\n    raise RuntimeError('broken on purpose')\n", 1))
    done = up(str(system), "--duration", "0.2")
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    at = lines.index("Traceback (most recent call last):")
    assert lines[at - 1] == "board Sensor: firmware 'firmware:sensor' raised in its setup"
    assert lines[at + 1].startswith(f'  File "{firmware}", line ')  # not the bench's frames
    assert lines[at + 3] == "RuntimeError: broken on purpose"


def test_a_dbc_cut_at_a_statement_warns_once_however_many_parts_read_it(tmp_path: Path) -> None:
    system = copy_example(tmp_path)
    dbc = system.parent / "two_boards.dbc"
    dbc.write_text(dbc.read_text().rstrip("\n"))  # no final line break: perhaps cut
    done = up(str(system), "--duration", "0.2")
    assert done.returncode == 0, done.stderr
    warned = [line for line in done.stderr.splitlines() if "does not end with a line break"
              in line]
    assert len(warned) == 1, done.stderr


def test_a_candump_log_names_each_line_as_the_docs_say(tmp_path: Path) -> None:
    """``up --log run.log`` wrote ``can0``: the kernel's own candump log has the line's name."""
    log = tmp_path / "run.log"
    done = up(str(copy_example(tmp_path)), "--duration", "0.1", "--log", str(log))
    assert done.returncode == 0, done.stderr
    with can.LogReader(str(log)) as frames:
        assert {m.channel for m in frames} == {"example.can"}


def test_a_line_whose_bitrate_disagrees_with_its_dbc_is_one_line(tmp_path: Path) -> None:
    system = copy_example(tmp_path, ("bitrate = 500000", "bitrate = 250000"))
    done = up(str(system))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "line[0].bitrate: 250000, but its DBC's Baudrate attribute says 500000" in done.stderr
