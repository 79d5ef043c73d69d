"""A TRANSP joint node on the kernel: it converts its sensors and sends them each cycle,
applies its leg's command at its next tick, and unpowers its motor 20 ms after the last valid
command (a host that stops leaves the exoskeleton free)."""

from __future__ import annotations

import can

from bench.bus.client.participant import Participant
from bench.contract.e2e import protect
from firmware_emulators.boards import F28335, Board
from firmware_emulators.firmware.transp.joint import setup as joint
from firmware_emulators.firmware.transp.network import LINE, database
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain

LAST_COMMAND_NS = 29_000 * US


def test_the_node_applies_commands_and_unpowers_its_motor_when_they_stop(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel(f"{LINE}:1000000", participants=3, until_ns=80_000 * US)
    db = database()
    boards: list[Board] = []

    def plant(node: Participant) -> None:
        volts = {"pot": 1.6, "torque": 1.6875, "current_monitor": 1.5,
                 "speed_monitor": 1.5}
        for pin, value in volts.items():
            node.signal_out(f"HipLeft.{pin}").publish(value, at_ns=0)

    def host(node: Participant) -> None:
        port = node.port(LINE)
        spec = db.get_message_by_name("CurrentCommand_Left")
        counter = iter(range(1000))

        def send() -> None:
            if node.now <= LAST_COMMAND_NS:
                port.send(can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                                      data=protect(spec, {"HipCurrent": 1.5, "KneeCurrent": 0,
                                                          "AnkleCurrent": 0, "Enable": 1},
                                                  next(counter))))

        node.call_every(2_000 * US, send, first_ns=1_000 * US)

    def board(node: Participant) -> None:
        hardware = Board(F28335, node, {"A": LINE}, params={"node_id": "1"})
        joint(hardware)
        boards.append(hardware)

    with can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path)) as observer:
        threads = [ParticipantThread("plant", kernel.socket_path, plant),
                   ParticipantThread("Host", kernel.socket_path, host),
                   ParticipantThread("HipLeft", kernel.socket_path, board)]
        for thread in threads:
            thread.join()
        frames = drain(observer)
    history = [(t, name, value) for t, name, value in boards[0].outputs.history]
    enable = [(t, v) for t, name, v in history if name == "enable"]
    on = [t for t, v in enable if v == 1.0]
    off_after = [t for t, v in enable if v == 0.0 and t > on[0]]
    assert on[0] < 6_000 * US  # the first command (sent at 1 ms) applied at a tick or two on
    # the last command arrives at ~29.1 ms, is read at the 30 ms tick; 20 ms later: off
    assert 50_000 * US <= off_after[0] <= 50_100 * US, off_after[0]
    current = [(t, v) for t, name, v in history if name == "current_set"]
    assert all(abs(v - 1.5) < 0.004 for t, v in current if on[0] <= t < off_after[0])
    assert all(v == 0.0 for t, v in current if t >= off_after[0])
    sensors = [db.decode_message(m.arbitration_id, m.data) for m in frames
               if m.arbitration_id == db.get_message_by_name("Joint_HipLeft").frame_id]
    assert len(sensors) >= 39  # every 2 ms from 2 ms
    assert abs(sensors[-1]["Angle"] - 11.33) < 0.1  # 1.6 V on a +-170 deg potentiometer
    assert abs(sensors[-1]["SensorTorque"] - 10.0) < 0.05  # 1.6875 V on the +-80 N m bridge


def test_the_plant_names_the_nodes_as_the_network_does() -> None:
    from firmware_emulators.firmware.transp.network import NODES
    from firmware_emulators.plant.transp.plant import TranspPlant, inputs

    assert [name.split(".")[0] for name in inputs()[::2]] == list(NODES)
    published = {name.split(".")[0] for name in TranspPlant("exo-off").sensors()}
    assert published == set(NODES)
