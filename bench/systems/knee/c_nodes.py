"""The KNEE boards' C firmware (firmware_emulators/firmware/knee/c/): the sources, the line's
DBC (its generated C packs the frames), and the numbers each build takes from the plant's
params and the board's params, so that the firmware and the plant share one figure."""

from __future__ import annotations

from pathlib import Path

from bench.errors import ConfigError
from firmware_emulators.c_firmware import CFirmware, c_doubles, conversions_cycles
from firmware_emulators.firmware.knee import design, eha, fuzzy, profile
from firmware_emulators.firmware.knee import main as knee_main
from firmware_emulators.firmware.knee.network import CYCLE_NS, SUPERVISION_CYCLES, require_dbc
from firmware_emulators.firmware.sender import HEARTBEAT_ISR_CYCLES
from firmware_emulators.plant.knee import geometry
from firmware_emulators.plant.knee import params as P

SOURCES = Path(eha.__file__).resolve().parent / "c"
COMMON = SOURCES.parents[1] / "c"  # node.c: what every C node of the bench's networks does
# The EHA's timer ISR only starts its two conversions and ends as they do; the end of
# conversion's ISR has the rest of the 120 us (eha.ISR_CYCLES)
SAMPLE_WINDOW = 16  # SYSCLK cycles: a conversion takes 16 + 44 (400 ns at 150 MHz)
EHA_START_CYCLES = conversions_cycles(2, SAMPLE_WINDOW)


def _firmware(source: str, names: dict[str, str], defines: dict[str, float | str],
              cycles: dict[str, int], extra: tuple[str, ...] = ()) -> CFirmware:
    return CFirmware(
        (SOURCES / source, *(SOURCES / name for name in extra), COMMON / "node.c"),
        (SOURCES, COMMON),
        tuple(sorted({**names, **{k: v if isinstance(v, str) else repr(float(v))
                                  for k, v in defines.items()}}.items())),
        tuple(sorted({**cycles, "heartbeatISR": HEARTBEAT_ISR_CYCLES}.items())),
        dbc=(require_dbc(),))


def _names(node: str) -> dict[str, str]:
    """node.h's names of the node's heartbeat (Heartbeat_Eha), whole: the runtime's -Dmain
    would rename a NODE called main."""
    return {"HEARTBEAT_MSG(what)": f"knee_exo_heartbeat_{node}_##what",
            "HEARTBEAT_ID": f"KNEE_EXO_HEARTBEAT_{node.upper()}_FRAME_ID",
            "DBC_HEADER": '"knee_exo.h"'}


def eha_firmware(params: dict[str, str]) -> CFirmware:
    """The EHA node's firmware, its law's gains from the board's params (eha.law_gains)."""
    k_rpm, lam, phi = eha.law_gains(params)
    return _firmware("eha.c", _names("eha"), {
        "K_RPM": k_rpm, "LAMBDA": lam, "PHI": phi, "RPM_PER_MM_S": eha.RPM_PER_MM_S,
        "SPEED_LIMIT_RPM": P.MOTOR_SPEED_LIMIT_RPM, "LVDT_V_PER_MM": P.LVDT_V_PER_MM,
        "STROKE_MM": P.STROKE_MM, "PRESSURE_FULL_SCALE_BAR": P.PRESSURE_FULL_SCALE_BAR,
        "CYCLE_S": CYCLE_NS / 1e9, "SAMPLE_WINDOW": f"{SAMPLE_WINDOW}U",
        "SUPERVISION_CYCLES": str(SUPERVISION_CYCLES),
        "FAULT_STROKE_LIMIT": str(eha.FAULT["stroke_limit"]),
        "FAULT_REFERENCE_LOST": str(eha.FAULT["reference_lost"])}, {
        "startISR": EHA_START_CYCLES, "controlISR": eha.ISR_CYCLES - EHA_START_CYCLES})


EHA_ADC = {"A0": "Eha.lvdt", "A1": "Eha.pressure"}  # the LVDT and the pressure transducer


def _rules(rules: fuzzy.Rules) -> str:
    """A rule table as C: the output set's index per cell (rows the left hip's term), -1 NA."""
    cells = [fuzzy.OUTPUTS.index(rules[(left, right)]) if (left, right) in rules else -1
             for left in fuzzy.TERMS for right in fuzzy.TERMS]
    return "{" + ", ".join(map(str, cells)) + "}"


def _main_params(params: dict[str, str]) -> tuple[float, bool, int, int]:
    try:
        threshold, k = float(params.get("threshold_v", "0.3")), int(params.get("k", "20"))
        extra = int(params.get("extra_cycles", "0"))  # a slower firmware variant
    except ValueError as exc:
        raise ConfigError(f"board Main: params threshold_v, k and extra_cycles: {exc}") from None
    if extra < 0:
        raise ConfigError(f"board Main: param extra_cycles = {extra}: give 0 or more cycles")
    polarity = params.get("polarity", "above")
    if polarity not in ("above", "below"):
        raise ConfigError(f"polarity {polarity!r}: give above or below (which side of the "
                          "threshold is stance)")
    if not 1 <= k <= 255:
        raise ConfigError(f"board Main: param k = {k}: give 1..255 samples")
    return threshold, polarity == "above", k, extra


def main_firmware(params: dict[str, str]) -> CFirmware:
    """The main controller's firmware: the design's tables and the board's params."""
    threshold, above, k, extra = _main_params(params)
    sets = design.output_sets()
    zero = knee_main.ZERO_COUNTS
    return _firmware(
        "main.c", _names("main"), {
            "THRESHOLD_V": threshold, "POLARITY_ABOVE": str(int(above)), "FILTER_K": str(k),
            "EXTRA_CYCLES": f"{extra}U",
            "ZERO_HIP_LEFT": str(zero["hip_left"]), "ZERO_HIP_RIGHT": str(zero["hip_right"]),
            "ZERO_KNEE": str(zero["knee"]), "SUPERVISION_CYCLES": str(SUPERVISION_CYCLES),
            "TELEMETRY_EVERY": str(knee_main.TELEMETRY_EVERY),
            "COST_TELEMETRY": str(knee_main.COST_TELEMETRY),
            "COST_SCI_BYTE": str(knee_main.COST_SCI_BYTE),
            "TERM_CENTRES": c_doubles(fuzzy.CENTRES_DEG),
            "RULES_SWING": _rules(fuzzy.SWING), "RULES_STANCE": _rules(fuzzy.STANCE),
            "OUTPUT_GRID": c_doubles(tuple(sets.grid)),
            "OUTPUT_TABLE": "{" + ", ".join(c_doubles(tuple(sets.table[name]))
                                            for name in fuzzy.OUTPUTS) + "}",
            "SECTION_WEIGHTS": c_doubles(design.weights()),
            "SECTION_EDGES": c_doubles(design.WEIGHT_SECTIONS_DEG),
            "MIDDLE_MM": profile.MIDDLE_MM, "TABLE_TOP_DEG": design.TABLE_TOP_DEG,
            "L1_MM": P.L1_MM, "L4_MM": P.L4_MM, "ALPHA_DEG": P.ALPHA_DEG,
            "RETRACTED_MM": geometry.RETRACTED_MM},
        {"controlISR": knee_main.COST_BASE + knee_main.COST_FUZZY},
        extra=("fuzzy.c", "telemetry.c"))


def main_wiring(params: dict[str, str]) -> tuple[dict[str, str], dict[str, str], float]:
    """The main controller's three encoders (SPI-A, -B, -C: both hips and the knee, each at its
    zero count), its six load cells on ADCIN0..5, and its ADC's noise (V rms)."""
    zero = knee_main.ZERO_COUNTS
    spi = {module: f"Main.{name}@{zero[name]}"
           for module, name in zip("ABC", knee_main.ENCODERS, strict=True)}
    adc = {f"A{channel}": f"Main.{cell}" for channel, cell in enumerate(knee_main.CELLS)}
    try:
        noise = float(params.get("adc_noise_v", repr(P.LOAD_CELL_NOISE_V)))
    except ValueError:
        raise ConfigError(f"board Main: param adc_noise_v = {params['adc_noise_v']!r}: give a "
                          "number") from None
    return spi, adc, noise
