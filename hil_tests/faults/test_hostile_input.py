"""Hostile input on the kernel's socket: random and mutated protocol packets from one more
connection, in the middle of a run. The kernel never dies or hangs, it drops that connection
alone (with a log line) or answers it, and the bus log of the others is the same, byte for
byte, as without it."""

from __future__ import annotations

import socket
import struct
import threading
from collections.abc import Callable
from pathlib import Path

import hypothesis.strategies as st
from hypothesis import HealthCheck, event, given, settings

from bench.bus import protocol as p
from bench.bus.config import KernelConfig, LineSpec
from bench.bus.server.launcher import KernelProcess
from hil_tests.helpers import US, ParticipantThread, periodic_sender

UNTIL_NS = 4_000 * US
AT_NS = 1_000 * US  # bus time at which the hostile packets arrive
GREETING = bytes((p.HELLO,)) + p.HELLO_BODY.pack(p.VERSION, 0) + b"hostile"


def valid_packets() -> st.SearchStrategy[bytes]:
    """Packets a client could send, each well formed in itself."""
    text = st.text(max_size=12).map(str.encode)
    return st.one_of(
        st.builds(lambda v, timed, name: bytes((p.HELLO,)) + p.HELLO_BODY.pack(v, timed) + name,
                  st.sampled_from([p.VERSION, 0, 2]), st.integers(0, 1), text),
        st.builds(lambda name, opt: bytes((p.OPEN,)) + p.OPEN_BODY.pack(opt) + name,
                  st.sampled_from([b"hostile.line", b"nope", b""]), st.integers(0, 255)),
        st.builds(lambda line, every, n: bytes((p.FILTER,)) + p.FILTER_HEAD.pack(line, every)
                  + p.FILTER_ENTRY.pack(0x100, 0x7FF, 0) * n,
                  st.integers(0, 3), st.integers(0, 1), st.integers(0, 3)),
        st.builds(lambda line, t, can_id, flags, dlc: bytes((p.SEND,)) + p.pack_record(
                  line, t, can_id, flags, dlc, b"\x00" * 8),
                  st.integers(0, 3), st.sampled_from([p.NOW, 0, 10**12]),
                  st.integers(0, 0x1FFFFFFF), st.integers(0, 255), st.integers(0, 15)),
        st.builds(lambda t: p.timed_packet(p.YIELD, t), st.integers(-2, 10**10)),
        st.builds(lambda what: bytes((p.QUERY,)) + what,
                  st.sampled_from([b'{"what": "lines"}', b'{"what": "stats"}', b"{", b"[]",
                                   b'{"what": "inject", "line": 7}', b"\xff\xfe"])),
        st.builds(lambda name, mode: bytes((p.OPEN_SIGNAL,)) + p.OPEN_SIGNAL_BODY.pack(mode)
                  + name, text, st.integers(0, 255)),
    )


def bundled() -> st.SearchStrategy[bytes]:
    """BUNDLE packets (one connection for several participants), of packets as above."""
    entry = st.tuples(st.integers(0, 3), valid_packets() | st.just(b""))
    return st.lists(entry, min_size=1, max_size=3).map(
        lambda entries: bytes((p.BUNDLE,)) + b"".join(
            p.BUNDLE_ENTRY.pack(channel, len(packet)) + packet for channel, packet in entries))


@st.composite
def hostile(draw: st.DrawFn) -> list[bytes]:
    """One to four packets: valid ones, mutated ones (bytes flipped, cut, grown), noise;
    mostly after a proper greeting, so that they reach the handlers past HELLO."""
    packets = [GREETING] if draw(st.integers(0, 3)) else []
    for _ in range(draw(st.integers(1, 3))):
        base = draw(valid_packets() | bundled() | st.binary(min_size=1, max_size=64))
        mutate = draw(st.sampled_from(["none", "flip", "cut", "grow"]))
        if mutate == "flip":
            at = draw(st.integers(0, len(base) - 1))
            base = base[:at] + bytes((base[at] ^ draw(st.integers(1, 255)),)) + base[at + 1:]
        elif mutate == "cut":
            base = base[:draw(st.integers(1, len(base)))]
        elif mutate == "grow":
            base += draw(st.binary(min_size=1, max_size=32))
        packets.append(base)
    return packets


def run_gated(workdir: Path, at_gate: Callable[[KernelProcess], None]
              ) -> tuple[bytes, dict[str, object], KernelProcess]:
    """The two-sender run, and a third timed participant woken at AT_NS that calls
    ``at_gate(kernel)``: while it has not yielded, bus time stands still there, and whatever
    it does to the kernel happens at that instant. The bus log, the report, the kernel."""
    workdir.mkdir(exist_ok=True)
    workdir.chmod(0o700)  # the kernel's socket lives only where only we can open it
    config = KernelConfig([LineSpec("hostile.line")], socket_path=workdir / "k.sock",
                          participants=3, until_ns=UNTIL_NS, log_path=workdir / "run.blf",
                          stats_path=workdir / "stats.json")
    kernel = KernelProcess(config)
    try:
        threads = [ParticipantThread("a", config.socket_path, periodic_sender(
                       "hostile.line", 0x100, 250 * US, b"\x01\x02")),
                   ParticipantThread("b", config.socket_path, periodic_sender(
                       "hostile.line", 0x200, 400 * US, b"\x03", first_ns=50 * US)),
                   ParticipantThread("gate", config.socket_path, lambda node: node.call_at(
                       AT_NS, lambda: at_gate(kernel)))]
        for thread in threads:
            thread.join(60)
        assert kernel.wait(60) == 0
    finally:
        kernel.stop()
    return (workdir / "run.blf").read_bytes(), kernel.report(), kernel


def run_with(workdir: Path, packets: list[bytes] | None) -> tuple[bytes, dict[str, object],
                                                                str]:
    """The two-sender run, with ``packets`` sent on one more connection at AT_NS."""
    answered: list[str] = []
    log, report, _ = run_gated(workdir, lambda kernel: answered.append(
        speak(kernel.socket_path, packets)))
    return log, report, answered[0]


def speak(path: Path, packets: list[bytes] | None) -> str:
    """Send the packets on a fresh connection; what became of it."""
    if packets is None:
        return "none"
    with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as sock:
        sock.connect(str(path))
        sock.settimeout(2.0)
        try:
            for packet in packets:
                sock.send(packet)
            sock.send(bytes((p.QUERY,)) + b'{"what": "lines"}')  # still heard?
            while (reply := sock.recv(65536)) and reply[0] != p.REPLY:
                pass
            return "answered" if reply else "dropped"
        except (ConnectionError, BrokenPipeError):
            return "dropped"
        except TimeoutError:
            return "silent"


_reference: dict[str, bytes] = {}


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(packets=hostile())
def test_hostile_packets_lose_the_others_nothing(tmp_path_factory: object,
                                                 packets: list[bytes]) -> None:
    base = tmp_path_factory.mktemp("hostile")  # type: ignore[attr-defined]
    if "log" not in _reference:
        _reference["log"], _, _ = run_with(base / "reference", None)
    log, report, outcome = run_with(base / "run", packets)
    event(outcome)  # answered or dropped: pytest --hypothesis-show-statistics shows the mix
    assert outcome in ("answered", "dropped")  # never left hanging
    assert report["ended"] == "end time reached" and report["bus_time_s"] == UNTIL_NS / 1e9
    assert log == _reference["log"]
    early = [d for d in report["departures"]  # type: ignore[attr-defined]
             if d["name"] in ("a", "b", "gate") and d["bus_time_s"] < UNTIL_NS / 1e9]
    assert not early  # nobody else was dropped for it


def test_a_struct_of_the_wrong_size_is_dropped_with_a_log_line(tmp_path: Path) -> None:
    bad = [bytes((p.HELLO,)) + struct.pack("<H", p.VERSION)]  # HELLO without its timed byte
    log, report, outcome = run_with(tmp_path / "run", bad)
    reference, _, _ = run_with(tmp_path / "reference", None)
    assert log == reference and outcome == "dropped"
    assert report["ended"] == "end time reached"


def test_threads_are_cleaned_up() -> None:
    assert not [t for t in threading.enumerate() if t.name in ("a", "b", "gate")]


def test_a_query_nested_too_deep_is_dropped_and_the_run_goes_on(tmp_path: Path) -> None:
    """A JSON body 90,000 levels deep raised RecursionError in the kernel, which died."""
    deep = [GREETING, bytes((p.QUERY,)) + b"[" * 90_000]
    log, report, outcome = run_with(tmp_path / "run", deep)
    reference, _, _ = run_with(tmp_path / "reference", None)
    assert log == reference and outcome == "dropped"
    assert report["ended"] == "end time reached"


def test_a_kernel_out_of_file_descriptors_refuses_one_connection_and_goes_on(
        tmp_path: Path) -> None:
    """With no descriptor left, ``accept`` raised EMFILE and the kernel died: now the
    connection is refused with one log line, the next one too, and the run ends as it would."""
    import resource

    refused: list[bool] = []

    def starve(kernel: KernelProcess) -> None:
        in_use = len(list(Path(f"/proc/{kernel.pid}/fd").iterdir()))
        limits = resource.prlimit(kernel.pid, resource.RLIMIT_NOFILE)
        resource.prlimit(kernel.pid, resource.RLIMIT_NOFILE, (in_use, limits[1]))
        try:
            for _ in range(3):
                with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as sock:
                    sock.settimeout(5.0)
                    sock.connect(str(kernel.socket_path))
                    try:
                        sock.send(GREETING)
                        refused.append(sock.recv(100) == b"")
                    except (ConnectionError, BrokenPipeError):
                        refused.append(True)
        finally:
            resource.prlimit(kernel.pid, resource.RLIMIT_NOFILE, limits)

    log, report, kernel = run_gated(tmp_path / "run", starve)
    reference, _, _ = run_with(tmp_path / "reference", None)
    assert refused == [True, True, True]
    assert report["ended"] == "end time reached" and log == reference
    assert kernel.output.count("a connection was refused at bus time 0.001000 s: Too many "
                               "open files") == 3
