"""Faults inside a C board: the board model injects them (model_e2e.c) on the frames the
firmware hands to its CAN module, whatever E2E code the firmware has, so a C node under the
same faults sends what the Python HAL's node sends (hil_tests/faults/test_board_faults.py
asserts the same windows for a Python board); a fault the C boards cannot take yet is one
error."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from bench.bus.fault_spec import parse_fault
from bench.contract.dbc import shipped_dbc
from bench.errors import ConfigError
from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import HEAD, frames
from hil_tests.c_firmware.firmware_snippets import LISTENER
from hil_tests.faults.test_board_faults import ANGLE, decoded

# Angle_AngleL1 every 4 ms from 4 ms, 1 deg up each time, with the node's own E2E code
ANGLE_NODE = HEAD + r'''
static uint16_t counter, deg;
static uint8_t crc8(const uint8_t *data, int n)
{
    uint8_t crc = 0xFF;
    for (int i = 0; i < n; i++) {
        crc ^= data[i];
        for (int bit = 0; bit < 8; bit++) crc = crc & 0x80 ? (uint8_t)(crc << 1) ^ 0x1D : crc << 1;
    }
    return crc ^ 0xFF;
}
__interrupt void sendISR(void)
{
    deg++;
    int16_t raw = (int16_t)(deg * 100);
    uint8_t p[4] = {(uint8_t)raw, (uint8_t)(raw >> 8), (uint8_t)((counter++ & 0xF) << 4), 0};
    uint8_t covered[4] = {0x20, p[0], p[1], p[2]};
    p[3] = crc8(covered, 4);
    uint16_t words[4] = {p[0], p[1], p[2], p[3]};
    CAN_sendMessage(CANA_BASE, 1, 4, words);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}
void main(void)
{
    CAN_initModule(CANA_BASE);
    CAN_setBitRate(CANA_BASE, DEVICE_SYSCLK_FREQ, 1000000, 20);
    CAN_setupMessageObject(CANA_BASE, 1, 0x120, CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_TX, 0,
                           CAN_MSG_OBJ_NO_FLAGS, 4);
    CAN_startModule(CANA_BASE);
    Interrupt_register(INT_TIMER0, &sendISR);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 250U - 1U);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    for (;;) {
    }
}
'''


def system(directory: Path) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "angle.c").write_text(ANGLE_NODE)
    (directory / "listener.c").write_text(LISTENER.replace("500000", "1000000"))
    path = directory / "system.toml"
    path.write_text(
        f'name = "c-faults"\nduration = 0.06\n\n[[line]]\nname = "bus"\nbitrate = 1000000\n'
        f'dbc = "{shipped_dbc("palexo_left.dbc")}"\n\n'
        '[[board]]\nname = "AngleL1"\nmodel = "f28335"\ncan = { A = "bus" }\n'
        'firmware = { c = ["angle.c"] }\n\n'
        '[[board]]\nname = "Listener"\nmodel = "f28379d"\ncan = { A = "bus" }\n'
        'firmware = { c = ["listener.c"] }\n')
    return path


def ends(directory: Path, faults: list[str]) -> list[tuple[int, bytes]]:
    """(end in ns, data) of each of the angle node's frames."""
    done = run_system(load_system(system(directory)), directory,
                      faults=[parse_fault(text) for text in faults])
    return [(t, d) for t, i, d, error in frames(done.log_path) if i == ANGLE.frame_id
            and not error]


def run(directory: Path, faults: list[str]) -> list[tuple[int, bool, int, float]]:
    return decoded([can.Message(timestamp=t / 1e9, arbitration_id=ANGLE.frame_id, data=d)
                    for t, d in ends(directory, faults)])


def test_a_c_nodes_protected_frames_go_bad_exactly_while_the_faults_last(
        tmp_path: Path) -> None:
    clean = run(tmp_path / "clean", [])
    assert all(ok for _, ok, _, _ in clean) and [c for c, *_ in clean] == list(range(1, 15))
    by_cycle = {cycle: rest for cycle, *rest in run(tmp_path / "faulty", [
        "bad-crc:AngleL1@0.012+0.008", "bad-counter:AngleL1@0.028+0.012",
        "stale:AngleL1@0.044+0.008"])}
    # the same windows as the Python HAL's node (test_board_faults.py)
    assert [c for c, (ok, _, _) in by_cycle.items() if not ok] == [3, 4]  # 12..20 ms
    assert [by_cycle[c][1] for c in range(6, 12)] == [5, 6, 6, 6, 6, 7]  # frozen, then on
    assert [by_cycle[c][2] for c in range(10, 14)] == [10.0, 11.0, 11.0, 13.0]
    assert all(by_cycle[c][0] for c in range(10, 14))  # stale frames pass E2E: unseen


def test_a_c_node_silenced_and_delayed(tmp_path: Path) -> None:
    cycles = [c for c, *_ in run(tmp_path / "silent", ["silent:AngleL1@0.012+0.008"])]
    assert cycles == [1, 2, 5, *range(6, 15)]  # 12 and 16 ms: requests that went nowhere
    clean = [t for t, _ in ends(tmp_path / "clean", [])]
    late = [t for t, _ in ends(tmp_path / "late", ["delay:AngleL1@0.012+0.008,us=300"])]
    assert [b - a for a, b in zip(clean, late, strict=True)] == [0, 0, 300_000, 300_000,
                                                                 *[0] * 10]


def test_a_fault_a_c_board_cannot_take_is_one_error(tmp_path: Path) -> None:
    # (ADC input faults themselves: test_adc.py)
    with pytest.raises(ConfigError, match=r"board AngleL1: adc:AngleL1@0\.01,channel=16,mode=open"
                                          r": a C board's ADC input is channel = 16 x module \+ "
                                          r"input \(A0 = 0, B3 = 19; the f28335 has ADC-A\)"):
        run(tmp_path / "adc", ["adc:AngleL1@0.01,channel=16,mode=open"])
    with pytest.raises(ConfigError, match=r"encoder:AngleL1@0\.01,mode=parity: it has no SPI "
                                          r"encoder"):
        run(tmp_path / "encoder", ["encoder:AngleL1@0.01,mode=parity"])
