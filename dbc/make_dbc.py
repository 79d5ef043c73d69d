"""Write the networks' DBC files from one description, so that every file follows the same
conventions (``docs/dbc-conventions.md``). Run ``python dbc/make_dbc.py``; a test checks that
the committed files are what this script writes.

Conventions applied here: Intel byte order; every node in BU_; the line's bitrate as the
database attribute Baudrate; every cyclic message with GenMsgCycleTime; units, factor/offset
and physical minimum/maximum on every signal; value tables for states, modes and faults;
every cyclic control or sensor message ends with a 4-bit ``AliveCounter`` and a whole-byte
``Checksum`` (CRC-8/SAE-J1850 over the ID's low byte and the other payload bytes, see
``bench/contract/e2e.py``); each node also sends a 100 ms heartbeat with its state at
0x700 + node id.
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path

from cantools.database import Database, Message, Signal
from cantools.database.can.node import Node
from cantools.database.conversion import BaseConversion

HERE = Path(__file__).resolve().parent
NODE_STATES = {0: "boot", 1: "pre_operational", 2: "operational", 3: "fault"}
MOTOR_FAULTS = {0: "none", 1: "overcurrent", 2: "overtemperature", 3: "encoder", 4: "undervoltage",
                5: "position_limit"}
SENSOR_STATUS = {0: "ok", 1: "parity_error", 2: "magnet_out_of_range", 3: "stuck"}


def sig(name: str, start: int, length: int, scale: float = 1, offset: float = 0,
        lo: float | None = None, hi: float | None = None, unit: str | None = None,
        signed: bool = False, choices: dict[int, str] | None = None,
        comment: str | None = None, mux: str | None = None, mux_id: int | None = None,
        is_mux: bool = False) -> Signal:
    if lo is None or hi is None:  # the raw range, scaled
        raw_lo, raw_hi = (-(1 << (length - 1)), (1 << (length - 1)) - 1) if signed else (
            0, (1 << length) - 1)
        lo = raw_lo * scale + offset if lo is None else lo
        hi = raw_hi * scale + offset if hi is None else hi
    conversion = BaseConversion.factory(
        scale=scale, offset=offset,
        choices=OrderedDict(sorted(choices.items())) if choices else None)  # type: ignore[arg-type]
    return Signal(name, start, length, is_signed=signed, conversion=conversion, minimum=lo,
                  maximum=hi, unit=unit, comment=comment, is_multiplexer=is_mux,
                  multiplexer_ids=None if mux_id is None else [mux_id],
                  multiplexer_signal=mux)


def protected(length: int) -> list[Signal]:
    """AliveCounter in the 4 bits before the last byte, Checksum in the last byte."""
    return [
        sig("AliveCounter", 8 * length - 12, 4, comment="+1 modulo 16 per frame"),
        sig("Checksum", 8 * length - 8, 8, comment="CRC-8/SAE-J1850 over ID low byte + payload"),
    ]


def msg(frame_id: int, name: str, length: int, sender: str, cycle_ms: int | None,
        signals: list[Signal], comment: str, protect: bool = True) -> Message:
    return Message(frame_id=frame_id, name=name, length=length, senders=[sender],
                   cycle_time=cycle_ms, comment=comment,
                   signals=signals + (protected(length) if protect else []))


def heartbeat(node: str, node_id: int) -> Message:
    return msg(0x700 + node_id, f"Heartbeat_{node}", 1, node, 100,
               [sig("NodeState", 0, 8, lo=0, hi=3, choices=NODE_STATES)],
               f"{node}: NMT-style heartbeat with its state", protect=False)


def angle_sensor(frame_id: int, node: str, joint: str) -> Message:
    return msg(frame_id, f"Angle_{node}", 4, node, 4, [
        sig("Angle", 0, 16, scale=0.01, lo=-180, hi=180, unit="deg", signed=True,
            comment=f"{joint}, 0 deg at standing, counter-clockwise positive"),
        sig("Status", 16, 4, lo=0, hi=3, choices=SENSOR_STATUS),
    ], f"{node}: SPI absolute encoder of the {joint}, 250 Hz")


def motor(frame_id: int, node: str, cylinder: str) -> list[Message]:
    return [
        msg(frame_id, f"MotorCommand_{node}", 4, "Master", 4, [
            sig("CurrentCommand", 0, 16, scale=0.001, lo=-20, hi=20, unit="A", signed=True,
                mux="ControlMode", mux_id=0),
            sig("SpeedCommand", 0, 16, scale=0.1, lo=-1000, hi=1000, unit="mm/s", signed=True,
                mux="ControlMode", mux_id=1,
                comment="the driver's velocity loop follows it (PALEXO Fig. 17)"),
            sig("Enable", 16, 1, lo=0, hi=1, choices={0: "off", 1: "on"}),
            sig("ControlMode", 17, 1, lo=0, hi=1, choices={0: "current", 1: "speed"},
                is_mux=True),
        ], f"Master -> {node}: current (torque) or speed command for the {cylinder}"),
        msg(frame_id + 0x10, f"MotorStatus_{node}", 8, node, 4, [
            sig("Position", 0, 16, scale=0.01, lo=0, hi=200, unit="mm",
                comment="cylinder stroke from its retracted end"),
            sig("Speed", 16, 16, scale=0.1, lo=-1000, hi=1000, unit="mm/s", signed=True),
            sig("Current", 32, 12, scale=0.01, lo=-20, hi=20, unit="A", signed=True),
            sig("Fault", 44, 4, lo=0, hi=5, choices=MOTOR_FAULTS),
        ], f"{node} -> Master: state of the {cylinder}"),
    ]


def info_board(frame_id: int, node: str, leg: str) -> Message:
    return msg(frame_id, f"Info_{node}", 8, node, 4, [
        sig("SemForceFront", 0, 16, scale=0.1, lo=-1000, hi=1000, unit="N", signed=True,
            comment="front chain's series elastic module force from its slide rheostat "
                    "(12-bit ADC), positive compressed"),
        sig("SemForceRear", 16, 16, scale=0.1, lo=-1000, hi=1000, unit="N", signed=True,
            comment="rear chain's series elastic module force, positive compressed"),
        sig("WearerOnShoe", 32, 1, lo=0, hi=1, choices={0: "open", 1: "closed"}),
        sig("ShoeOnGround", 33, 1, lo=0, hi=1, choices={0: "open", 1: "closed"}),
    ], f"{node}: {leg} foot contact switches and the SEM forces of both chains")


def palexo(side: str) -> Database:
    """One leg's line. Both lines run at 1 Mbit/s on the F28335 master (eCAN-A left, eCAN-B
    right). Per leg: two electric cylinders with their motor drivers, four angle sensors (hip
    flexion and abduction of the universal joint, knee, ankle) and one information board; the
    back hinge's sensor (the ninth) and the host are on the left line."""
    s = side[0].upper()
    nodes = ["Master", f"Motor{s}1", f"Motor{s}2", *(f"Angle{s}{i}" for i in range(1, 5)),
             f"Info{s}"]
    base = 0 if s == "L" else 1
    messages: list[Message] = []
    for i, cylinder in enumerate(("front cylinder", "rear cylinder")):
        messages += motor(0x100 + 2 * i + base, f"Motor{s}{i + 1}", f"{side} leg {cylinder}")
    joints = ("hip flexion", "hip abduction", "knee", "ankle")
    for i, joint in enumerate(joints):
        messages.append(angle_sensor(0x120 + 2 * i + base, f"Angle{s}{i + 1}",
                                     f"{side} {joint}"))
    messages.append(info_board(0x130 + base, f"Info{s}", side))
    if s == "L":
        nodes += ["AngleBack", "Host"]
        messages.append(angle_sensor(0x128, "AngleBack", "back hinge"))
        messages += host_and_master()
    node_ids = {name: n for n, name in enumerate(nodes, start=1) if name not in ("Host",)}
    if s == "R":
        node_ids = {name: n + 16 for name, n in node_ids.items()}
    messages += [heartbeat(name, n) for name, n in node_ids.items()]
    return Database(messages=messages, nodes=[Node(n) for n in nodes], version="1.0")


def host_and_master() -> list[Message]:
    modes = {0: "idle", 1: "swing_following", 2: "friction_test", 3: "squat", 4: "walk",
             5: "safe", 6: "identify"}
    controllers = {0: "pid", 1: "smc", 2: "smc_dob"}
    friction = {0: "none", 1: "constant", 2: "identified"}
    return [
        msg(0x200, "HostCommand", 8, "Host", 20, [
            sig("Mode", 0, 4, lo=0, hi=6, choices=modes),
            sig("Controller", 4, 2, lo=0, hi=2, choices=controllers),
            sig("FrictionCompensation", 6, 2, lo=0, hi=2, choices=friction),
            sig("LoadMass", 8, 8, scale=0.5, lo=0, hi=100, unit="kg"),
        ], "Host -> Master: operating mode and controller selection"),
        msg(0x201, "MasterStatus", 8, "Master", 20, [
            sig("Mode", 0, 4, lo=0, hi=6, choices=modes),
            sig("Controller", 4, 2, lo=0, hi=2, choices=controllers),
            sig("SafeState", 6, 1, lo=0, hi=1, choices={0: "no", 1: "yes"}),
            sig("FaultNode", 8, 8, lo=0, hi=255, comment="node id that caused the safe state"),
            sig("LoopOverruns", 16, 16, lo=0, hi=65535),
            sig("CpuLoad", 32, 8, scale=0.5, lo=0, hi=100, unit="%"),
        ], "Master -> Host: state, loop overruns and CPU load"),
        msg(0x202, "HostParameter", 8, "Host", None, [
            sig("ParameterId", 0, 8, lo=0, hi=255, choices={0: "smc_c", 1: "smc_eta",
                                                            2: "smc_k", 3: "dob_k1",
                                                            4: "dob_k2", 5: "boundary_delta"}),
            sig("Value", 8, 32, scale=0.0001, lo=-200000, hi=200000, signed=True),
        ], "Host -> Master: one controller parameter (event-driven)", protect=False),
    ]


def knee() -> Database:
    """The KNEE exoskeleton: F28379D main controller, EHA low-level node (TMS320F28335), host;
    1 Mbit/s (the paper gives no bitrate). The profile and the EHA loop run at 1 kHz; the
    status to the host at 100 Hz (docs/knee.md)."""
    faults = {0: "none", 1: "overpressure", 2: "motor_overcurrent", 3: "lvdt_fault",
              4: "stroke_limit", 5: "reference_lost"}
    messages = [
        msg(0x100, "EhaCommand", 4, "Main", 1, [
            sig("StrokeReference", 0, 16, scale=0.01, lo=0, hi=120, unit="mm"),
            sig("Enable", 16, 1, lo=0, hi=1, choices={0: "off", 1: "on"}),
            sig("Phase", 17, 1, lo=0, hi=1, choices={0: "swing", 1: "stance"},
                comment="the gait phase the reference was inferred in"),
        ], "Main -> EHA: knee cylinder stroke reference from the fuzzy profile"),
        msg(0x110, "EhaStatus", 8, "Eha", 1, [
            sig("LvdtPosition", 0, 16, scale=0.01, lo=0, hi=120, unit="mm"),
            sig("MotorSpeed", 16, 16, lo=-4000, hi=4000, unit="rpm", signed=True),
            sig("Pressure", 32, 12, scale=0.1, lo=0, hi=400, unit="bar"),
            sig("Fault", 44, 4, lo=0, hi=5, choices=faults,
                comment="reference_lost: no valid EhaCommand for 20 ms, the rod holds"),
        ], "EHA -> Main: cylinder position, pump motor speed, faults"),
        msg(0x200, "KneeHostCommand", 4, "Host", 10, [
            sig("Mode", 0, 4, lo=0, hi=3, choices={0: "idle", 1: "walk", 2: "sit_to_stand",
                                                   3: "safe"}),
            sig("FilterLength", 4, 8, lo=1, hi=64, comment="moving-average samples k"),
        ], "Host -> Main: mode"),
        msg(0x201, "KneeStatus", 8, "Main", 10, [
            sig("HipLeft", 0, 12, scale=0.1, lo=-30, hi=120, unit="deg", signed=True),
            sig("HipRight", 12, 12, scale=0.1, lo=-30, hi=120, unit="deg", signed=True),
            sig("Phase", 24, 1, lo=0, hi=1, choices={0: "swing", 1: "stance"}),
            sig("Profile", 25, 16, scale=0.01, lo=0, hi=120, unit="mm"),
            sig("KneeAngle", 41, 10, scale=0.125, lo=0, hi=120, unit="deg",
                comment="the knee encoder, flexion positive"),
            sig("EhaLost", 51, 1, lo=0, hi=1, choices={0: "ok", 1: "lost"},
                comment="no valid EhaStatus for 20 ms"),
        ], "Main -> Host: hip angles, gait phase, the profile, the knee, EHA supervision"),
        heartbeat("Main", 1), heartbeat("Eha", 2),
    ]
    return Database(messages=messages, nodes=[Node(n) for n in ("Main", "Eha", "Host")],
                    version="1.0")


def transparent() -> Database:
    """The transparent exoskeleton (ExoRoboWalker): six joint nodes (hip, knee, ankle per leg)
    and the host, whose PC closes the loop at 500 Hz (2 ms), 1 Mbit/s (the paper gives neither
    the bitrate nor the control rate; docs/transparent.md). Each joint node sends its
    potentiometer angle and strain-gauge torque every cycle (the ankle nodes their insole's two
    FSRs with them) and its motor driver's current and speed monitors every 10 ms; the host
    sends one current command frame per leg every cycle. Worst-case load stays under 60 %."""
    nodes, messages = ["Host"], []
    joints = [(leg, j) for leg in ("Left", "Right") for j in ("Hip", "Knee", "Ankle")]
    for n, (leg, joint) in enumerate(joints):
        node = f"{joint}{leg}"
        nodes.append(node)
        sensed = [
            sig("Angle", 0, 13, scale=0.05, lo=-180, hi=180, unit="deg", signed=True,
                comment="potentiometer, 0 deg standing, flexion (ankle: dorsiflexion) positive"),
            sig("SensorTorque", 13, 13, scale=0.02, lo=-80, hi=80, unit="Nm", signed=True,
                comment="strain gauges at the actuator's output: the torque it applies to the "
                        "link, i.e. the link's dynamics plus the interaction (tau_sensor)"),
        ]
        if joint == "Ankle":
            sensed += [sig("FsrHeel", 26, 10, scale=0.1, lo=0, hi=100, unit="kgf"),
                       sig("FsrToe", 36, 10, scale=0.1, lo=0, hi=100, unit="kgf")]
        length = 8 if joint == "Ankle" else 5
        what = "angle, torque and the insole's FSRs" if joint == "Ankle" else "angle and torque"
        messages.append(msg(0x110 + n, f"Joint_{node}", length, node, 2, sensed,
                            f"{node}: {what}, sampled each cycle"))
        messages.append(msg(0x120 + n, f"Drive_{node}", 5, node, 10, [
            sig("MotorCurrent", 0, 12, scale=0.004, lo=-8, hi=8, unit="A", signed=True,
                comment="the driver's current monitor"),
            sig("MotorSpeed", 12, 14, lo=-8000, hi=8000, unit="rpm", signed=True,
                comment="the driver's speed monitor (the joint's speed x 160)"),
        ], f"{node}: its motor driver's monitors"))
        messages.append(heartbeat(node, n + 1))
    for k, leg in enumerate(("Left", "Right")):
        messages.append(msg(0x100 + k, f"CurrentCommand_{leg}", 7, "Host", 2, [
            *(sig(f"{joint}Current", 12 * i, 12, scale=0.004, lo=-8, hi=8, unit="A",
                  signed=True) for i, joint in enumerate(("Hip", "Knee", "Ankle"))),
            sig("Enable", 36, 1, lo=0, hi=1, choices={0: "off", 1: "on"},
                comment="off: the drivers leave the motors unpowered (exo-off)"),
        ], f"Host -> {leg} joints: motor current commands"))
    return Database(messages=messages, nodes=[Node(n) for n in nodes], version="1.0")


NETWORKS = {
    "palexo_left.dbc": lambda: palexo("left"),
    "palexo_right.dbc": lambda: palexo("right"),
    "knee_exo.dbc": knee,
    "transparent_exo.dbc": transparent,
}


BITRATE = 1_000_000  # every network's lines: bit/s


def with_bitrate(text: str, bitrate: int = BITRATE) -> str:
    """The DBC text with Vector's database attribute ``Baudrate`` (bit/s), which tools read the
    line's bitrate from (``hil-bench timing`` does); cantools' writer drops database
    attributes, so it is written in here, beside ``GenMsgCycleTime``'s definition."""
    eol = "\r\n"  # cantools' line ending
    definition = f'BA_DEF_ BO_  "GenMsgCycleTime" INT 0 65535;{eol}'
    default = f'BA_DEF_DEF_  "GenMsgCycleTime" 0;{eol}'
    assert definition in text and default in text, "cantools' attribute section moved"
    text = text.replace(definition, f'BA_DEF_  "Baudrate" INT 1 1000000;{eol}{definition}', 1)
    return text.replace(default, f'{default}BA_DEF_DEF_  "Baudrate" {bitrate};{eol}'
                                 f'BA_ "Baudrate" {bitrate};{eol}', 1)


def main(out: Path = HERE) -> None:
    for name, build in NETWORKS.items():
        (out / name).write_text(with_bitrate(build().as_dbc_string()))


if __name__ == "__main__":
    main()
