"""I/O signals between a plant and boards: exact sample-and-hold in bus time, deterministic."""

from __future__ import annotations

import math
from pathlib import Path

import can

from bench.bus.client.participant import Participant
from bench.procs import Child, ChildGroup
from firmware_emulators.plant.waves import phases
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread


def test_values_published_ahead_hold_from_their_instant(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=2, until_ns=10_000 * US)
    seen: list[tuple[int, float | None]] = []

    def plant(node: Participant) -> None:
        out = node.signal_out("knee.angle")
        # At each 2 ms step, publish the value valid 2 ms later (a plant one step ahead).
        node.call_every(2000 * US, lambda: out.publish(node.now / 1e6, at_ns=node.now + 2000 * US),
                        first_ns=0)

    def board(node: Participant) -> None:
        angle = node.signal_in("knee.angle")
        node.call_every(1000 * US, lambda: seen.append((node.now, angle.value)), first_ns=0)

    threads = [ParticipantThread("plant", kernel.socket_path, plant),
               ParticipantThread("board", kernel.socket_path, board)]
    for thread in threads:
        thread.join()
    # The value for 2k ms (published at 2(k-1) ms, equal to 2(k-1)) is there at 2k ms sharp,
    # and held through 2k+1 ms; nothing before the first one lands at 2 ms.
    expected = [(t * 1000 * US, None if t < 2 else float(2 * (t // 2) - 2)) for t in range(11)]
    assert seen == expected


def test_sixteen_boards_sample_the_plant_deterministically(start_kernel: KernelFactory,
                                                           tmp_path: Path) -> None:
    names = [f"node-{i:02d}" for i in range(16)]

    def run(tag: str) -> bytes:
        log = tmp_path / f"{tag}.log"
        kernel = start_kernel(participants=17, until_ns=200_000 * US, log_path=log)
        sock = str(kernel.socket_path)
        with ChildGroup() as group:
            group.add(Child.python("plant", ["-m", "firmware_emulators.plant.waves", "--boards",
                                             ",".join(names), "--seed", "5", "--socket", sock]))
            for i, name in enumerate(names):
                group.add(Child.python(name, [
                    "-m", "bench", "emulate", "--board", "f28335", "--firmware", "sampler",
                    "--can", "A=test.line", "--node-id", str(i + 1), "--name", name,
                    "--param", "stimulus=plant", "--socket", sock]))
            kernel.wait(120)
            assert [child.wait(30) for child in group.children] == [0] * 17
        return log.read_bytes()

    first = run("first")
    assert run("second") == first
    frames = [m for m in can.LogReader(tmp_path / "first.log") if m.arbitration_id == 0x181]
    phase = phases(names, 5)["node-00"]  # the seed's phase; the waves are written out here
    for k, msg in enumerate(frames):  # node-00 samples at 4 ms, 8 ms, ... (its ISR's start)
        t_s = (k + 1) * 0.004
        wave = math.sin(2 * math.pi * 0.5 * t_s + phase)
        # 1.5 +- 1.2 V on a 12-bit, 3.0 V ADC; +-40 deg on a 4096-count encoder
        assert int.from_bytes(msg.data[0:2], "little") == round((1.5 + 1.2 * wave) / 3.0 * 4095)
        assert int.from_bytes(msg.data[2:4], "little") == round(40.0 * wave / 360 * 4096) % 4096
    assert len(frames) == 49
