"""A C board runs its own events ahead of their wakes while nothing can reach it before them
(the kernel's horizon, bench/bus/server/lookahead.py; board.c): an ADC's conversions and their
end-of-conversion ISR cost one round trip, not three, and the bus log is what lock-step gives.
Each firmware's lock-step twin is the same firmware with ``lock_step = true``: no horizon, each
of its events a wake of its own."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import HEAD, frames
from hil_tests.c_firmware.firmware_snippets import TX_SETUP, level_plant

SENDER = '''
def sender(board):
    """A 0x200 frame with j in it (LENGTH bytes of it) at j ms + COUNT (j = 1, 2, ...); it
    publishes nothing."""
    can = board.can_module("A")
    can.configure_tx(0, 0x200)
    j = [1]

    def send():
        can.transmit(0, bytes([j[0] & 0xFF])[:LENGTH])
        j[0] += 1

    board.timer("count", 1_000_000, send, 100, first_ns=1_000_000 + COUNT)
'''

# CPU timer 0 every 1 ms: its ISR (startISR) starts SOC0 and SOC1; SOC1's end interrupts
# (ADCINT1) and that ISR sends both codes, the first byte of the last 0x200 it holds, the
# level it reads as a signal (tenths of a volt) and whether that 0x200 was new
NODE = HEAD + r'''
static uint16_t level_in;
__interrupt void startISR(void)
{
    ADC_forceMultipleSOC(ADCA_BASE, 0x3U);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}
__interrupt void adcISR(void)
{
    uint16_t seen[8] = {0};
    uint16_t fresh = CAN_readMessage(CANA_BASE, 2, seen);
    uint16_t a = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER0);
    uint16_t b = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER1);
    uint16_t level = (uint16_t)(HIL_readInput(level_in) * 10 + 0.5);
    uint16_t d[7] = {a & 0xFF, a >> 8, b & 0xFF, b >> 8, seen[0], level, fresh};
    CAN_sendMessage(CANA_BASE, 1, 7, d);
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}
void main(void)
{
    Device_init();
    level_in = HIL_openInput("Plant.level");
''' + TX_SETUP.format(tx_id=0x100, length=7) + r'''    CAN_setupMessageObject(CANA_BASE, 2, 0x200,
        CAN_MSG_FRAME_STD, CAN_MSG_OBJ_TYPE_RX, 0, CAN_MSG_OBJ_NO_FLAGS, 1);
    CAN_startModule(CANA_BASE);
    ADC_enableConverter(ADCA_BASE);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER0, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN0, 15);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER1, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN1, 15);
    ADC_setInterruptSource(ADCA_BASE, ADC_INT_NUMBER1, ADC_SOC_NUMBER1);
    ADC_enableInterrupt(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_register(INT_ADCA1, &adcISR);
    Interrupt_enable(INT_ADCA1);
    Interrupt_register(INT_TIMER0, &startISR);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000U - 1U);
    CPUTimer_enableInterrupt(CPUTIMER0_BASE);
    Interrupt_enable(INT_TIMER0);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    for (;;) {
    }
}
'''
# the node writes a signal output in its ADC ISR too: with it, the board still runs ahead
WRITER = NODE.replace("static uint16_t level_in;", "static uint16_t level_in, echo_out;").replace(
    "    CAN_sendMessage(CANA_BASE, 1, 7, d);", "    HIL_writeOutput(echo_out, level);\n"
    "    CAN_sendMessage(CANA_BASE, 1, 7, d);").replace(
    '    level_in = HIL_openInput("Plant.level");',
    '    level_in = HIL_openInput("Plant.level");\n    echo_out = HIL_openOutput("echo");')


def run(directory: Path, source: str, start_cycles: int, phase_ns: int = 500_000,
        count_ns: int | None = 0, length: int = 1,
        lock_step: bool = False) -> tuple[list[Any], dict[str, Any]]:
    """The frames of a run of the node beside the plant board (publishing at ``phase_ns``
    into each millisecond, sending its count at ``count_ns``: None, never), and the node's
    report."""
    directory.mkdir(parents=True)
    (directory / "ahead_fw.py").write_text(level_plant(phase_ns) + SENDER.replace(
        "COUNT", str(count_ns or 0)).replace("LENGTH", str(length)))
    sender = ('[[board]]\nname = "Sender"\nmodel = "f28335"\nfirmware = "ahead_fw:sender"\n'
              'can = { A = "bus" }\n\n') if count_ns is not None else ""
    (directory / "node.c").write_text('#include "hil/signals.h"\n' + source)
    (directory / "system.toml").write_text(
        'name = "ahead"\nduration = 0.02\npythonpath = ["."]\n\n[[line]]\nname = "bus"\n'
        'bitrate = 500000\n\n[[board]]\nname = "Plant"\nmodel = "f28335"\n'
        'firmware = "ahead_fw:plant"\ncan = { A = "bus" }\n\n' + sender +
        '[[board]]\nname = "Node"\nmodel = "f28379d"\ncan = { A = "bus" }\n'
        f'firmware = {{ c = ["node.c"], lock_step = {str(lock_step).lower()}, '
        f'isr_cycles = {{ startISR = {start_cycles}, adcISR = 2000 }} }}\n'
        'adc = { A0 = "Plant.level", A1 = "Plant.level" }\n')
    done = run_system(load_system(directory / "system.toml"), directory)
    return frames(done.log_path), done.boards["Node"]


def test_conversions_and_their_isr_cost_one_wake_and_give_the_lock_step_log(
        tmp_path: Path) -> None:
    ahead_log, ahead = run(tmp_path / "ahead", NODE, 150)
    step_log, step = run(tmp_path / "step", NODE, 150, lock_step=True)
    assert ahead_log == step_log
    sent = [data for _, can_id, data, _ in ahead_log if can_id == 0x100]
    assert len(sent) == 19 and sent[5][:2] != sent[6][:2]  # (codes of a level that moves)
    # each event run ahead is a round trip less; the conversions' ends and the ISR after them
    assert ahead["events_ahead"] > 0 and step["events_ahead"] == 0
    assert ahead["wakes"] + ahead["events_ahead"] == step["wakes"]


def test_a_board_that_writes_signals_runs_ahead_too(tmp_path: Path) -> None:
    """Its values carry their bus times, so a value it writes ahead of a wake holds from
    when it would have in lock-step; its first output ends the wake (KNEE's EHA node writes
    its pump's speed command in its ADC ISR)."""
    ahead_log, ahead = run(tmp_path / "ahead", WRITER, 150)
    step_log, step = run(tmp_path / "step", WRITER, 150, lock_step=True)
    assert ahead_log == step_log
    assert ahead["events_ahead"] > 0 and step["events_ahead"] == 0
    assert ahead["wakes"] + ahead["events_ahead"] == step["wakes"]


def test_a_frame_that_ends_before_an_event_stops_the_board_there(tmp_path: Path) -> None:
    """A 40,000-cycle timer ISR (200 us) holds the end of conversion's ISR until after the
    plant board's 0x200 of the same millisecond has ended (about 110 us into it): that ISR must
    see it, as at a wake of its own, so the board cannot run ahead to it."""
    ahead_log, _ = run(tmp_path / "ahead", NODE, 40_000)
    step_log, _ = run(tmp_path / "step", NODE, 40_000, lock_step=True)
    assert ahead_log == step_log
    counts = [data[4] for _, can_id, data, _ in ahead_log if can_id == 0x100]
    assert counts == list(range(1, 20))  # the 0x200 of its own millisecond, each time


def test_the_shortest_frame_begun_at_the_wake_stops_the_board_at_its_end(
        tmp_path: Path) -> None:
    """A 0x200 without data, sent as the node's timer wakes it, ends some 47 bit times later
    (94 us at 500 kbit/s); the end of conversion's ISR at 105 us (a 21,000-cycle timer ISR)
    must find it new: no frame begun at the wake or later ends sooner than 36 bit times."""
    ahead_log, _ = run(tmp_path / "ahead", NODE, 21_000, length=0)
    step_log, _ = run(tmp_path / "step", NODE, 21_000, length=0, lock_step=True)
    assert ahead_log == step_log
    ends = [t % 1_000_000 for t, can_id, _, _ in ahead_log if can_id == 0x200]
    assert all(80_000 < t < 105_000 for t in ends)
    assert [data[6] for _, can_id, data, _ in ahead_log if can_id == 0x100] == [1] * 19


def test_a_value_published_at_its_wake_stops_the_board_there(tmp_path: Path) -> None:
    """The plant board publishes the level (0.1 k V) at the very instant, k ms, the node's
    timer wakes it: in lock-step that value reaches the node at its next wake (the end of
    conversion's), so a board whose publisher is woken with it does not run ahead."""
    ahead_log, _ = run(tmp_path / "ahead", NODE, 150, phase_ns=0)
    step_log, _ = run(tmp_path / "step", NODE, 150, phase_ns=0, lock_step=True)
    assert ahead_log == step_log
    levels = [data[5] for _, can_id, data, _ in ahead_log if can_id == 0x100]
    assert levels == list(range(1, 20))  # the value published at its own millisecond


def test_a_frame_on_the_wire_at_the_wake_stops_the_board_at_its_end(tmp_path: Path) -> None:
    """The plant board's 0x200 starts 60 us before the node's timer and ends about 55 us after
    it, sooner than any frame not yet begun could; the end of conversion's ISR, 65 us after
    the timer (a 13,000-cycle timer ISR), must hold it."""
    ahead_log, _ = run(tmp_path / "ahead", NODE, 13_000, count_ns=-60_000)
    step_log, _ = run(tmp_path / "step", NODE, 13_000, count_ns=-60_000, lock_step=True)
    assert ahead_log == step_log
    ends = [t for t, can_id, _, _ in ahead_log if can_id == 0x200]
    assert all(0 < t % 1_000_000 < 65_000 for t in ends)  # (it ends before that ISR)
    counts = [data[4] for _, can_id, data, _ in ahead_log if can_id == 0x100]
    assert counts == list(range(1, 20))


def test_a_publishers_wake_stops_the_board_there(tmp_path: Path) -> None:
    """With no frame about, the plant board's next wake (publishing the level 400 ns after
    the node's timer) is what bounds the node's horizon: its end of conversion's ISR, after
    that wake, reads the value published there."""
    ahead_log, ahead = run(tmp_path / "ahead", NODE, 150, phase_ns=400, count_ns=None)
    step_log, step = run(tmp_path / "step", NODE, 150, phase_ns=400, count_ns=None,
                         lock_step=True)
    assert ahead_log == step_log
    levels = [data[5] for _, can_id, data, _ in ahead_log if can_id == 0x100]
    assert levels == list(range(1, 20))
    assert ahead["wakes"] + ahead["events_ahead"] == step["wakes"]
