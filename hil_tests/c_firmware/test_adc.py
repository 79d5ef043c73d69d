"""A C board's ADC (hil/adc.h, c_board/src/model_adc.c): a CPU timer starts a conversion of
an input the board's wiring gives (a plant's I/O signal in volts), the end of conversion
interrupts the CPU through ADCINT1, and the code is what the Python HAL's ADC gives for that
voltage; a software start converts too; a wiring or an argument the board does not have is
one error; an input fault (the fault language's adc kind) acts on the model's input exactly
while it lasts."""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from bench.bus.fault_spec import parse_fault
from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.c_firmware.c_systems import HEAD, frames, up
from hil_tests.c_firmware.firmware_snippets import TX_SETUP, level_plant
from hil_tests.reference_wire import reference_frame_bits


# CPU timer 0 every 1 ms starts SOC0 (ADCIN0); its end of conversion interrupts (ADCINT1); the
# ISR sends the code. Every 2nd interrupt the ISR also forces SOC1 (ADCIN0 too) by software,
# and the next interrupt sends that one's result as well.
def expected_code(volts: float) -> int:
    """What a 12-bit conversion over 0..3.0 V gives (the datasheet's transfer function),
    rounded half to even as Python rounds."""
    return max(0, min(4095, round(volts / 3.0 * 4095)))


ADC_NODE = HEAD + r'''
static uint16_t n;
__interrupt void adcISR(void)
{
    uint16_t code = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER0);
    uint16_t forced = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER1);
    uint16_t d[4] = {code & 0xFF, code >> 8, forced & 0xFF, forced >> 8};
    CAN_sendMessage(CANA_BASE, 1, 4, d);
    if (n++ % 2 == 0) ADC_forceSOC(ADCA_BASE, ADC_SOC_NUMBER1);
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_clearACKGroup(INTERRUPT_ACK_GROUP1);
}
void main(void)
{
    Device_init();
''' + TX_SETUP.format(tx_id=0x100, length=4) + r'''    CAN_startModule(CANA_BASE);
    ADC_setPrescaler(ADCA_BASE, ADC_CLK_DIV_4_0);
    ADC_setMode(ADCA_BASE, ADC_RESOLUTION_12BIT, ADC_MODE_SINGLE_ENDED);
    ADC_setInterruptPulseMode(ADCA_BASE, ADC_PULSE_END_OF_CONV);
    ADC_enableConverter(ADCA_BASE);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER0, ADC_TRIGGER_CPU1_TINT0, ADC_CH_ADCIN0, 15);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER1, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN0, 15);
    ADC_setInterruptSource(ADCA_BASE, ADC_INT_NUMBER1, ADC_SOC_NUMBER0);
    ADC_enableInterrupt(ADCA_BASE, ADC_INT_NUMBER1);
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    Interrupt_register(INT_ADCA1, &adcISR);
    Interrupt_enable(INT_ADCA1);
    CPUTimer_setPeriod(CPUTIMER0_BASE, DEVICE_SYSCLK_FREQ / 1000U - 1U);
    CPUTimer_startTimer(CPUTIMER0_BASE);
    EINT;
    for (;;) {
    }
}
'''


def system(directory: Path, source: str = ADC_NODE, wiring: str = 'adc = { A0 = "Plant.level" }',
           cycles: str = "isr_cycles = { adcISR = 2000 }") -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "plant_fw.py").write_text(level_plant())
    (directory / "node.c").write_text(source)
    path = directory / "system.toml"
    path.write_text(
        'name = "adc"\nduration = 0.01\npythonpath = ["."]\n\n[[line]]\nname = "bus"\n'
        'bitrate = 500000\n\n[[board]]\nname = "Plant"\nmodel = "f28335"\n'
        'firmware = "plant_fw:plant"\ncan = { A = "bus" }\n\n'
        '[[board]]\nname = "Node"\nmodel = "f28379d"\ncan = { A = "bus" }\n'
        f'firmware = {{ c = ["node.c"], {cycles} }}\n{wiring}\n')
    return path


def on_adcint(number: int) -> str:
    """ADC_NODE with its ISR on ADCINT ``number`` (1: PIE group 1; 2-4: group 10)."""
    if number == 1:
        return ADC_NODE
    return (ADC_NODE.replace("ADC_INT_NUMBER1", f"ADC_INT_NUMBER{number}")
            .replace("INT_ADCA1", f"INT_ADCA{number}")
            .replace("INTERRUPT_ACK_GROUP1)", "INTERRUPT_ACK_GROUP10)"))


@pytest.mark.parametrize("number", [1, 2, 4])
def test_a_timer_started_conversion_interrupts_at_its_end_with_the_inputs_code(
        tmp_path: Path, number: int) -> None:
    assert on_adcint(number).count(f"ADC_INT_NUMBER{number}") == 4
    done = run_system(load_system(system(tmp_path, on_adcint(number))), tmp_path)
    sent = [(t, int.from_bytes(d[:2], "little"), int.from_bytes(d[2:], "little"))
            for t, i, d, _ in frames(done.log_path) if i == 0x100]
    bits = [reference_frame_bits(m) for m in can.LogReader(str(done.log_path))
            if m.arbitration_id == 0x100]
    # at k ms (k = 1..9) SOC0 samples the level published at k - 0.5 ms: 0.1 (k - 1) V
    assert [code for _, code, _ in sent] == [expected_code(0.1 * (k - 1)) for k in range(1, 10)]
    # the odd ISRs' software start samples the level of their instant, 0.1 (k - 1) V; the
    # later ISRs read it (a SOC's result stays until it converts again)
    forced = [expected_code(0.1 * (max(k for k in range(1, j, 2)) - 1)) if j > 1 else 0
              for j in range(1, 10)]
    assert [code for _, _, code in sent] == forced
    assert done.boards["Node"]["cpu"]["isrs"]["adcISR"]["runs"] == 9
    # ten timer starts (the last at the run's end, 10 ms: its interrupt would come after it)
    # and the five software ones of the odd ISRs
    assert done.boards["Node"]["adc_conversions"] == 10 + 5
    # the conversion ends 15 + 44 cycles (295 ns at 200 MHz) after the timer; the ISR's
    # 2,000 cycles (10 us) later its frame starts (2 us a bit on the wire)
    starts = [t - n * 2_000 - k * 1_000_000 for k, ((t, _, _), n) in
              enumerate(zip(sent, bits, strict=True), start=1)]
    assert all(abs(start - 10_295) <= 1 for start in starts), starts  # (the log's ns)


def soc0_codes(tmp_path: Path, faults: list[str]) -> list[int]:
    done = run_system(load_system(system(tmp_path)), tmp_path,
                      faults=[parse_fault(text) for text in faults])
    return [int.from_bytes(d[:2], "little") for _, i, d, _ in frames(done.log_path) if i == 0x100]


def test_an_input_fault_changes_the_codes_exactly_while_it_lasts(tmp_path: Path) -> None:
    level = [0.1 * (k - 1) for k in range(1, 10)]  # what SOC0 samples at k ms
    # shorted from 3.5 to 6.5 ms, open (the reference) from 7.5 ms on
    codes = soc0_codes(tmp_path / "short", ["adc:Node@0.0035+0.003,channel=0,mode=short",
                                            "adc:Node@0.0075,channel=0,mode=open"])
    assert codes == [0 if 4 <= k <= 6 else 4095 if k >= 8 else expected_code(level[k - 1])
                     for k in range(1, 10)]
    # drifting up 20 V/s from its first conversion in the fault (2 ms): 0.02 V a ms
    codes = soc0_codes(tmp_path / "drift", ["adc:Node@0.0015,channel=0,mode=drift,rate=20"])
    assert codes == [expected_code(level[k - 1] + (0.02 * (k - 2) if k >= 2 else 0.0))
                     for k in range(1, 10)]
    # stuck from 4.5 ms: the code of 4 ms stays
    codes = soc0_codes(tmp_path / "stuck", ["adc:Node@0.0045,channel=0,mode=stuck"])
    assert codes == [expected_code(level[min(k, 4) - 1]) for k in range(1, 10)]


def test_an_adc_the_part_does_not_have_is_one_error(tmp_path: Path) -> None:
    result = up(system(tmp_path, wiring='adc = { E0 = "Plant.level" }'))
    assert result.returncode == 2
    assert "ADC inputs are A0..D15" in result.stderr and "Traceback" not in result.stderr
    bad = ADC_NODE.replace("ADC_TRIGGER_SW_ONLY", "ADC_TRIGGER_EPWM1_SOCA")
    result = up(system(tmp_path / "epwm", source=bad))
    assert result.returncode != 0
    assert ("ADC_setupSOC: trigger 5: the bench starts conversions by software and CPU timers "
            "only") in result.stderr


# driverlib's adc_ex1_soc_software in the style of its loop: set-up waits 1 ms (the converter's
# power-up), then main() starts a conversion, polls its flag, sends the code, waits 1 ms
POLLING_NODE = HEAD + r'''
void main(void)
{
    Device_init();
''' + TX_SETUP.format(tx_id=0x100, length=2) + r'''    CAN_startModule(CANA_BASE);
    ADC_enableConverter(ADCA_BASE);
    DEVICE_DELAY_US(1000);
    ADC_setupSOC(ADCA_BASE, ADC_SOC_NUMBER0, ADC_TRIGGER_SW_ONLY, ADC_CH_ADCIN0, 15);
    ADC_setInterruptSource(ADCA_BASE, ADC_INT_NUMBER1, ADC_SOC_NUMBER0);
    ADC_enableInterrupt(ADCA_BASE, ADC_INT_NUMBER1);
    ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
    EINT;
    while (1) {
        ADC_forceMultipleSOC(ADCA_BASE, ADC_FORCE_SOC0);
        while (ADC_getInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1) == false) {
        }
        ADC_clearInterruptStatus(ADCA_BASE, ADC_INT_NUMBER1);
        uint16_t code = ADC_readResult(ADCARESULT_BASE, ADC_SOC_NUMBER0);
        uint16_t d[2] = {code & 0xFF, code >> 8};
        CAN_sendMessage(CANA_BASE, 1, 2, d);
        DEVICE_DELAY_US(1000);
    }
}
'''


def test_a_background_loop_that_polls_a_conversion_sees_its_end(tmp_path: Path) -> None:
    """main() reaches its EINT after a set-up wait and goes on at once; its poll of the flag
    gets a turn at the conversion's end (a wake without an ISR), so each round's frame leaves
    at its conversion's end: 1 ms after the last, plus 59 cycles (295 ns at 200 MHz)."""
    done = run_system(load_system(system(tmp_path, source=POLLING_NODE, cycles="hang_s = 10")),
                      tmp_path)
    sent = [(t, int.from_bytes(d[:2], "little")) for t, i, d, _ in frames(done.log_path)
            if i == 0x100]
    bits = [reference_frame_bits(m) for m in can.LogReader(str(done.log_path))
            if m.arbitration_id == 0x100]
    starts = [t - n * 2_000 for (t, _), n in zip(sent, bits, strict=True)]
    # round r starts its conversion at 1 ms + r (1 ms + 295 ns): the level of that instant
    expected = [1_000_000 + r * 1_000_295 + 295 for r in range(len(starts))]
    assert len(starts) == 9 and all(abs(a - b) <= 1 for a, b in zip(starts, expected,
                                                                      strict=True))
    # (the plant's level at s: 0.1 V for each ms since 0.5 ms)
    assert [code for _, code in sent] == [expected_code(0.1 * ((s - 500_000) // 1_000_000))
                                          for s in starts]


def test_a_noisy_input_draws_the_noise_a_python_board_of_its_name_draws(tmp_path: Path) -> None:
    """``adc_noise_v``: each conversion adds Gaussian noise from the board's seeded stream,
    the one ``random.Random(f"{seed}:{name}")`` gives (hal/noise.py), in the order the
    conversions sample: a node's noise stays when its firmware moves from Python to C."""
    import dataclasses
    import random

    path = system(tmp_path, wiring='adc = { A0 = "Plant.level" }\nadc_noise_v = 0.02')
    done = run_system(dataclasses.replace(load_system(path), seed=7), tmp_path)
    codes = [(int.from_bytes(d[:2], "little"), int.from_bytes(d[2:], "little"))
             for _, i, d, _ in frames(done.log_path) if i == 0x100]
    stream = random.Random("7:Node")
    timer, forced, last_forced = [], [], 0
    for k in range(1, 10):  # the conversions in the order they sample: SOC0 at k ms, then
        timer.append(expected_code(0.1 * (k - 1) + stream.gauss(0.0, 0.02)))  # SOC1 forced
        forced.append(last_forced)  # (the ISR reads SOC1's result of the ISR before)
        if k % 2:
            last_forced = expected_code(0.1 * (k - 1) + stream.gauss(0.0, 0.02))
    assert codes == list(zip(timer, forced, strict=True))
    quiet = run_system(dataclasses.replace(load_system(system(tmp_path / "quiet")), seed=7),
                       tmp_path / "quiet")
    assert [int.from_bytes(d[:2], "little") for _, i, d, _ in frames(quiet.log_path)
            if i == 0x100] != [code for code, _ in codes]  # (the noise shows in the codes)


def test_adc_noise_is_a_c_boards_and_in_volts(tmp_path: Path) -> None:
    from bench.errors import ConfigError

    for wiring, says in (('adc = { A0 = "Plant.level" }\nadc_noise_v = 2', "0 <= V < 1"),
                         ('adc = { A0 = "Plant.level" }\nadc_noise_v = "x"', "must be")):
        with pytest.raises(ConfigError, match=says):
            load_system(system(tmp_path / str(len(says)), wiring=wiring))


def test_a_seed_too_long_for_a_c_boards_key_is_one_line(tmp_path: Path) -> None:
    """The run's seed and the board's name seed its noise (at most 128 words of key): a seed
    of 600 digits is refused by the board with what makes its key, not a silent other seed."""
    import dataclasses

    from bench.errors import BenchError

    system_ = dataclasses.replace(load_system(system(tmp_path)), seed=10**600)
    with pytest.raises(BenchError, match=r"^board Node \(TMS320F28379D\): --seed-key: a key "
                                         r"of \d+ words; the run's seed and the board's name "
                                         r"make at most 128$"):
        run_system(system_, tmp_path)
