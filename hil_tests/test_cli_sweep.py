"""The sweep of docs/cli-mistakes.md: every ``hil-bench`` subcommand's ``--help``, and every file
a user names given missing, as a directory, empty and truncated: one clear line on stderr,
exit 2, no traceback, nothing written."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.cli.main import build_parser

ROOT = Path(__file__).resolve().parents[1]
LEFT = ROOT / "dbc" / "palexo_left.dbc"


def bench(*args: str, cwd: Path | None = None,
          env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", *args], capture_output=True,
                          text=True, timeout=60, cwd=cwd, env={**os.environ, **(env or {})})


def every_parser() -> list[tuple[str, argparse.ArgumentParser]]:
    found: list[tuple[str, argparse.ArgumentParser]] = []

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        found.append((path, parser))
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}".strip())

    walk(build_parser(), "")
    return found


def test_every_option_of_every_command_has_a_help_text() -> None:
    missing = [f"{path} {action.option_strings or action.dest}"
               for path, parser in every_parser() for action in parser._actions
               if not action.help and not isinstance(action, argparse._SubParsersAction)]
    assert missing == []


@pytest.mark.parametrize("command", sorted({path.split()[0] for path, _ in every_parser()
                                            if path}))
def test_every_command_prints_its_help(command: str) -> None:
    done = bench(command, "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: hil-bench") \
        and done.stderr == ""


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    """A good log and a good DBC, and the four bad kinds of each file a user names."""
    log = tmp_path / "good.blf"
    with can.Logger(str(log)) as writer:
        for i in range(2000):
            writer(can.Message(timestamp=i * 1e-3, arbitration_id=0x100, data=bytes(4),
                               is_extended_id=False, channel=0))
    out = {"log": log, "dbc": LEFT, "dir": tmp_path}
    for kind, suffix, good in (("log", ".blf", log), ("dbc", ".dbc", LEFT),
                               ("csv", ".csv", None)):
        (tmp_path / f"empty{suffix}").write_bytes(b"")
        out[f"empty-{kind}"] = tmp_path / f"empty{suffix}"
        out[f"missing-{kind}"] = tmp_path / f"missing{suffix}"
        text = good.read_bytes() if good else b"speed,torque\n100,5\n200,4\n-100,"
        out[f"truncated-{kind}"] = tmp_path / f"truncated{suffix}"
        out[f"truncated-{kind}"].write_bytes(text[: len(text) * 3 // 5 + 5] if good else text)
    return out


# (command with {placeholders}, the file's kind): each placeholder filled with each bad kind
USES = [
    ("busload {dbc}", "dbc"),
    ("decode --dbc {dbc} {log}", "dbc"),
    ("decode --dbc {dbc} {log}", "log"),
    ("timing {log} --dbc 0={dbc}", "dbc"),
    ("timing {log} --dbc 0={dbc}", "log"),
    ("monitor --dbc {dbc} --channel x --snapshot 1", "dbc"),
    ("replay {log} --line x", "log"),
    ("identify-friction {csv}", "csv"),
]
BAD = {"missing": "no {what} at", "dir": "is a directory", "empty": "is empty",
       "truncated": ""}
WHAT = {"dbc": "DBC file", "log": "log file", "csv": "data file"}


@pytest.mark.parametrize("bad", sorted(BAD))
@pytest.mark.parametrize(("template", "kind"), USES)
def test_a_bad_file_is_one_clear_line(files: dict[str, Path], template: str, kind: str,
                                      bad: str) -> None:
    chosen = {"log": files["log"], "dbc": files["dbc"], "csv": files["missing-csv"]}
    chosen[kind] = files["dir"] if bad == "dir" else files[f"{bad}-{kind}"]
    args = template.format(**{k: str(v) for k, v in chosen.items()}).split()
    done = bench(*args)
    assert done.returncode == 2, (args, done.stdout, done.stderr)
    assert len(done.stderr.splitlines()) == 1, done.stderr  # no traceback, one line
    assert done.stderr.startswith(f"hil-bench {args[0]}: error: ")
    assert BAD[bad].format(what=WHAT[kind]) in done.stderr
    assert done.stdout == ""


@pytest.mark.parametrize("args", [
    ["run", "palexo-friction", "--log", "{dir}"],
    ["run", "palexo-friction", "--log", "{dir}/run.xyz"],
    ["run", "palexo-friction", "--report", "{dir}"],
    ["run", "palexo-friction", "--record", "{dir}/nowhere/run.rrd"],
    ["record", "--line", "x", "-o", "{dir}"],
    ["bus", "--line", "x:1000000", "--log", "{dir}"],
    ["bus", "--line", "x:1000000", "--stats", "{dir}"],
    ["demo", "--log", "{dir}/nowhere/x.asc"],
    ["timing", "{log}", "--dbc", str(LEFT), "-o", "{dir}"],
    ["timing", "{log}", "--dbc", str(LEFT), "--baseline", "{dir}/empty.dbc"],
    ["identify-friction", "--write-sample", "{dir}"],
    ["emulate", "--board", "f28335", "--firmware", "sampler", "--report", "{dir}"],
])
def test_a_bad_output_path_is_one_line_before_any_work(files: dict[str, Path],
                                                        args: list[str]) -> None:
    filled = [a.format(dir=files["dir"], log=files["log"]) for a in args]
    done = bench(*filled)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert done.stderr.startswith(f"hil-bench {args[0]}: error: ")


def test_spawn_without_a_display_says_so_at_once() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = subprocess.run([sys.executable, "-m", "bench", "run", "palexo-swing", "--spawn"],
                          capture_output=True, text=True, timeout=30, env=env)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1
    assert "no display here" in done.stderr and "--record" in done.stderr


def test_identify_friction_writes_a_sample_it_can_fit(tmp_path: Path) -> None:
    sample = tmp_path / "friction.csv"
    made = bench("identify-friction", "--write-sample", str(sample))
    assert made.returncode == 0 and sample.read_text().startswith("# hil-bench")
    fitted = bench("identify-friction", str(sample), env={"COLUMNS": "200"})
    assert fitted.returncode == 0, fitted.stderr
    row = next(line for line in fitted.stdout.splitlines() if "Fc+" in line)
    assert 140 < float(row.split("│")[2]) < 153  # Eq. 42: 146.551, found again through noise


def test_a_missing_dbc_resource_is_one_error_before_any_process(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from bench.errors import ConfigError
    from bench.systems.palexo.system import Setup, run_network
    from firmware_emulators.firmware.palexo import network

    monkeypatch.setitem(network.DBC_NAMES, "palexo.left", "gone.dbc")
    with pytest.raises(ConfigError, match=r"the bench's DBC file gone\.dbc is missing: neither"):
        run_network(Setup("swing", "swing_following", duration_s=2.0), tmp_path)


def test_a_dbc_cut_at_a_statement_boundary_is_warned_about(tmp_path: Path) -> None:
    text = LEFT.read_bytes()
    cut = tmp_path / "cut.dbc"
    cut.write_bytes(text[: text.index(b";", len(text) // 2) + 1])  # ends with a whole statement
    done = bench("busload", str(cut))
    assert "does not end with a line break: if it was cut short" in done.stderr
    assert "0 with a GenMsgCycleTime" in done.stderr
    assert "warning: no message of" in done.stdout  # and busload says what that means


def test_demo_runs_its_network_and_prints_the_summary(tmp_path: Path) -> None:
    log = tmp_path / "demo.asc"
    done = bench("demo", "--nodes", "3", "--duration", "0.2", "--log", str(log), cwd=tmp_path,
                 env={"COLUMNS": "200"})
    assert done.returncode == 0, done.stderr
    assert "demo: 3 node processes" in done.stdout and "3/3 nodes ended cleanly" in done.stdout
    assert len(list(can.LogReader(str(log)))) == 3 * 2 * 50  # 2 frames per node at 250 Hz


@pytest.mark.parametrize(("args", "needle"), [
    (["serial-pty", "--link", "gui", "--socket", "{dir}/none.sock"], "no hil-bench kernel at"),
    (["record", "--line", "x", "-o", "{dir}/r.blf", "--socket", "{dir}/none.sock"],
     "no hil-bench kernel at"),
    (["record", "--line", "x", "-o", "{dir}/r.blf", "--duration", "0"],
     "--duration 0: give a finite number of seconds, more than 0"),
    (["demo", "--nodes", "0"], "--nodes takes 1..64"),
    # nan and inf parse as floats: every number of seconds is checked to be finite
    *[([*command, option, value], f"{option} {value}: give a finite number of seconds")
      for command, option in [
          (["record", "--line", "x", "-o", "{dir}/r.blf"], "--duration"),
          (["demo"], "--duration"),
          (["bus", "--line", "a:1000000"], "--until"),
          (["bus", "--line", "a:1000000"], "--watchdog"),
          (["decode", "--dbc", str(LEFT), "--interface", "simcan", "--channel", "x"],
           "--duration"),
          (["monitor", "--dbc", str(LEFT), "--channel", "x"], "--snapshot"),
          (["gui", "simserial://gui"], "--duration"),
          (["emulate", "--board", "f28335", "--firmware", "sampler"], "--duration"),
          (["bridge", "--line", "x", "--to", "socketcan:vcan0"], "--duration")]
      for value in ("nan", "inf")],
])
def test_no_kernel_or_a_bad_number_is_one_line(tmp_path: Path, args: list[str],
                                               needle: str) -> None:
    done = bench(*[a.format(dir=tmp_path) for a in args])
    assert done.returncode == 2 and needle in done.stderr, done.stderr
    assert len(done.stderr.splitlines()) == 1
    assert not (tmp_path / "r.blf").exists()  # nothing written half


def test_piped_tables_are_complete_not_cut_to_80_columns() -> None:
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    done = subprocess.run([sys.executable, "-m", "bench", "busload", str(LEFT)],
                          capture_output=True, text=True, timeout=60, env=env)
    assert done.returncode == 0, done.stderr
    rows = [line for line in done.stdout.splitlines() if line.startswith("│")]
    assert max(len(line) for line in done.stdout.splitlines()) > 80
    names = {line.split("│")[1].strip() for line in rows}
    assert {"MotorCommand_MotorL1", "Heartbeat_AngleBack", "MasterStatus"} <= names
    assert all(len(line.split("│")) == 12 for line in rows)  # one line per row, nothing folded


@pytest.mark.parametrize("name", sorted(__import__("bench.scenarios.registry",
                                                   fromlist=["SCENARIOS"]).SCENARIOS))
def test_every_scenario_says_its_shortest_run_and_refuses_a_shorter_one(name: str) -> None:
    """The minimum comes from what the scenario measures (before, every scenario took any
    run over 1.5 s, and a 2 s squat judged NaN rows)."""
    from bench.scenarios.registry import SCENARIOS

    s = SCENARIOS[name]
    shortest = s.shortest.of(name, {o.name: o.default for o in s.options})
    assert shortest > 1.0 and s.shortest.why  # declared: the settling second and more
    helped = " ".join(bench("run", name, "--help").stdout.split())
    assert f"at least {shortest:.2f} s: {s.shortest.why}" in helped
    done = bench("run", name, "--duration", f"{shortest - 0.01:.2f}")
    assert done.returncode == 2 and done.stdout == "", done.stdout + done.stderr
    assert f"give at least {shortest:.2f} s" in done.stderr


@pytest.mark.parametrize("kind", ["file", "directory", "link"])
@pytest.mark.parametrize("command", [
    ["up", str(ROOT / "examples" / "two_boards" / "system.toml"), "--duration", "0.2"],
    ["bus", "--line", "a:1000000", "--until", "0.1"]])
def test_a_socket_path_that_is_not_a_socket_is_never_removed(tmp_path: Path, kind: str,
                                                             command: list[str]) -> None:
    """Before, a path that refused a connect was taken for a stale socket and unlinked: a
    regular file given to --socket was deleted."""
    tmp_path.chmod(0o700)
    path, precious = tmp_path / "k.sock", tmp_path / "precious"
    precious.write_text("keep me")
    if kind == "file":
        path.write_text("keep me")
    elif kind == "directory":
        path.mkdir()
    else:
        path.symlink_to(precious)
    done = bench(*command, "--socket", str(path))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert f"{path} is a {'symbolic link' if kind == 'link' else kind}, not a socket" \
        in done.stderr
    assert precious.read_text() == "keep me" and (path.is_dir() or path.read_text() == "keep me")


def test_a_socket_in_a_directory_others_can_open_is_one_line_before_anything_starts(
        tmp_path: Path) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    done = bench("run", "palexo-squat", "--socket", str(shared / "k.sock"))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "can be opened by other users (mode 777)" in done.stderr
    assert done.stderr.startswith(f"hil-bench run: error: --socket {shared / 'k.sock'}: ")


def test_a_stale_socket_left_by_a_killed_kernel_is_replaced(tmp_path: Path) -> None:
    import socket as sockets

    tmp_path.chmod(0o700)
    path = tmp_path / "k.sock"
    stale = sockets.socket(sockets.AF_UNIX, sockets.SOCK_SEQPACKET)
    stale.bind(str(path))
    stale.close()  # the file stays, nobody listens: what a SIGKILLed kernel leaves
    done = bench("bus", "--line", "a:1000000", "--until", "0.1", "--socket", str(path))
    assert done.returncode == 0, done.stderr
    assert not path.exists()  # and the new kernel's own socket is gone with it


@pytest.mark.parametrize("command", [
    ["list"], ["busload", "palexo_left.dbc"],
    ["up", str(ROOT / "examples" / "two_boards" / "system.toml"), "--duration", "0.2"],
    ["decode", "--dbc", "demo.dbc", str(ROOT / "hil_tests" / "decode" / "demo_sample.log")],
    ["run", "palexo-smc-sim"]])
def test_a_closed_pipe_is_exit_141_for_every_command(command: list[str],
                                                     tmp_path: Path) -> None:
    """One rule (before: ``up | head`` exited 1 like a failed verdict, ``decode | head`` 0): a
    reader that went away is 141, as a shell reports SIGPIPE, and no traceback."""
    if command[0] == "decode":
        log = tmp_path / "demo.log"
        from bench.demo import run_demo

        run_demo(4, 0.2, seed=2, log_path=log, workdir=tmp_path)
        command = [*command[:-1], str(log)]
    read, write = os.pipe()
    os.close(read)  # nobody will read: the first write fails with EPIPE
    try:
        done = subprocess.run([sys.executable, "-m", "bench", *command], stdout=write,
                              stderr=subprocess.PIPE, text=True, timeout=120,
                              env={**os.environ, "COLUMNS": "120"})
    finally:
        os.close(write)
    assert done.returncode == 141, done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
