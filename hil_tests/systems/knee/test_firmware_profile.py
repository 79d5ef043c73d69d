"""The main controller's C profile (firmware_emulators/firmware/knee/c/fuzzy.c), compiled with
the defines its board build takes (bench/systems/knee/c_nodes.py), against the design's model
of it (profile.infer, fuzzy.py), and Eq. 7's moving average against its definition.

The C sums the grid's moment in firmware order where numpy's dot product uses its BLAS's:
the two agree to rounding, not to the bit (the board's frames were the same as the Python
firmware's, frame for frame, when it moved to C: docs/knee.md)."""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

import pytest

from bench.systems.knee.c_nodes import main_firmware
from firmware_emulators.c_firmware import C_BOARD, FLAGS, compiler
from firmware_emulators.firmware.knee import profile

HARNESS = r'''
#include <stdio.h>
#include "knee.h"
int main(void)
{
    double left, right;
    int stance, k;
    char what;
    MovingAverage average;
    while (scanf(" %c", &what) == 1) {
        if (what == 'p' && scanf("%lf %lf %d", &left, &right, &stance) == 3) {
            Profile p = profile_infer(left, right, stance != 0);
            printf("%.17g %.17g %.17g %.17g %.17g\n", p.stroke_mm, p.strength[0],
                   p.strength[1], p.strength[2], p.strength[3]);
        } else if (what == 'k' && scanf("%d", &k) == 1) {
            average_reset(&average, (uint16_t)k);
        } else if (what == 'x' && scanf("%lf", &left) == 1) {
            printf("%.17g\n", average_update(&average, left));
        }
    }
    return 0;
}
'''


@pytest.fixture(scope="module")
def firmware(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The profile and the average, as the board's build compiles them, behind a stdin loop."""
    folder = tmp_path_factory.mktemp("knee_profile")
    (folder / "harness.c").write_text(HARNESS)
    build = main_firmware({})
    sources = [s for s in build.sources if s.name == "fuzzy.c"]
    defines = [f"-D{name}={value}" for name, value in build.defines]
    # (the DBC's generated header is not needed: a stand-in satisfies node.h's include)
    (folder / "dbc.h").write_text("")
    defines = [d for d in defines if not d.startswith("-DDBC_HEADER=")] + ['-DDBC_HEADER="dbc.h"']
    subprocess.run([compiler(), *FLAGS, f"-I{C_BOARD / 'include'}", f"-I{folder}",
                    *(f"-I{path}" for path in build.include), *defines,
                    "-DHIL_SYSCLK_HZ=200000000", str(folder / "harness.c"), *map(str, sources),
                    "-lm", "-o", str(folder / "profile")], check=True, capture_output=True)
    return folder / "profile"


def ask(program: Path, lines: list[str]) -> list[list[float]]:
    done = subprocess.run([str(program)], input="\n".join(lines) + "\n", capture_output=True,
                          text=True, check=True, timeout=60)
    return [[float(v) for v in line.split()] for line in done.stdout.splitlines()]


def test_the_firmwares_profile_is_the_designs_over_the_hips_range(firmware: Path) -> None:
    rng = random.Random(7)
    cases = [(rng.uniform(-25, 75), rng.uniform(-25, 60), rng.random() < 0.5)
             for _ in range(3000)]
    cases += [(left * 360 / 4096, right * 360 / 4096, stance)  # (encoder steps, term edges)
              for left in range(-150, 800, 37) for right in range(-150, 700, 41)
              for stance in (False, True)]
    cases += [(float(left), float(right), stance)  # (the terms' centres, the sections' edges)
              for left in range(-20, 60, 5) for right in range(-20, 60, 5)
              for stance in (False, True)]
    got = ask(firmware, [f"p {left!r} {right!r} {int(stance)}" for left, right, stance in cases])
    assert len(got) == len(cases)
    for (left, right, stance), (stroke, *strengths) in zip(cases, got, strict=True):
        want = profile.infer(left, right, "stance" if stance else "swing")
        assert stroke == pytest.approx(want.stroke_mm, abs=1e-9), (left, right, stance)
        fired = [f.strength for f in want.firings]
        assert strengths == fired + [0.0] * (4 - len(fired)), (left, right, stance)


def test_the_firmwares_moving_average_is_eq7_and_restarts_with_a_new_k(firmware: Path) -> None:
    xs = [4.0, 8.0, 0.0, 4.0, 20.0, 0.0]
    got = ask(firmware, ["k 4", *(f"x {x}" for x in xs), "k 2", "x 10", "x 2", "x 6"])
    assert [v[0] for v in got] == pytest.approx([4.0, 6.0, 4.0, 4.0, 8.0, 6.0, 10.0, 6.0, 4.0])
    window = [float(v) for v in range(300)]  # (past the ring buffer's end: k of 255)
    got = ask(firmware, ["k 255", *(f"x {x}" for x in window)])
    assert got[-1][0] == pytest.approx(sum(window[-255:]) / 255)
