"""A plant that computes a control cycle's steps in one wake gives the network exactly what one
wake per step gives it, and stops with one clear error when its inputs change inside a window
it had already computed."""

from __future__ import annotations

import filecmp
from pathlib import Path

import numpy as np
import pytest

from bench.bus.client.participant import Participant
from bench.errors import ConfigError, LookaheadError
from bench.systems.palexo.system import Setup, run_network
from firmware_emulators.plant.stepping import WindowedStepper
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread

MS = 1000 * US


def test_windowed_plant_gives_the_same_bus_log_and_truth_as_one_wake_per_step(
    tmp_path: Path,
) -> None:
    runs = {}
    for windowed in (False, True):
        workdir = tmp_path / str(windowed)
        workdir.mkdir()
        runs[windowed] = run_network(Setup("squat", "squat", load=25.0, duration_s=1.0,
                                           plant_windowed=windowed), workdir)
    per_step, windowed_run = runs[False], runs[True]
    assert filecmp.cmp(per_step.log_path, windowed_run.log_path, shallow=False)
    assert per_step.truth.keys() == windowed_run.truth.keys()
    for key, values in per_step.truth.items():
        assert np.array_equal(values, windowed_run.truth[key]), key
    assert len(per_step.truth["t"]) == 1000


class Integrator:
    """A plant of one state: x += u per step; its sensor shows x."""

    def __init__(self) -> None:
        self.x = 0.0

    def advance(self, inputs: list[float]) -> None:
        self.x += inputs[0]

    def sensors(self) -> dict[str, float]:
        return {"x": self.x}


def run_stepper(start_kernel: KernelFactory, command_at_ms: list[int], cycle: int,
                wakes: tuple[int, ...]) -> tuple[list[tuple[int, float]], WindowedStepper]:
    """The integrator stepped each ms for 12 ms; a driver writes u = k at the given instants;
    returns what a subscriber sampled each ms and the stepper."""
    kernel = start_kernel(participants=3, until_ns=12 * MS)
    plant = Integrator()
    steppers: list[WindowedStepper] = []
    seen: list[tuple[int, float]] = []

    def plant_node(node: Participant) -> None:
        steppers.append(WindowedStepper(node, ["u"], plant.advance, plant.sensors, MS,
                                        cycle, wakes))
        steppers[0].start()

    def driver(node: Participant) -> None:
        out = node.signal_out("u")
        for k, at in enumerate(command_at_ms, start=1):
            node.call_at(at * MS + 60 * US, lambda k=k: out.publish(float(k)))

    def sampler(node: Participant) -> None:
        x = node.signal_in("x")
        node.call_every(MS, lambda: seen.append((node.now // MS, x.value or 0.0)), first_ns=0)

    threads = [ParticipantThread(name, kernel.socket_path, setup)
               for name, setup in (("plant", plant_node), ("driver", driver),
                                   ("sampler", sampler))]
    try:
        for thread in threads:
            thread.join()
    finally:
        kernel.wait(30)
    return seen, steppers[0]


@pytest.mark.parametrize(("wakes", "expected_wakes"), [((3,), 4), ((0, 3), 7)])
def test_waking_at_chosen_steps_of_a_cycle_samples_like_one_wake_per_step(
    start_kernel: KernelFactory, wakes: tuple[int, ...], expected_wakes: int,
) -> None:
    commands = [2, 6, 10]  # once per 4 ms, written at +2.06 ms: in effect from step 3 of 4
    per_step, one = run_stepper(start_kernel, commands, cycle=1, wakes=(0,))
    fewer, stepper = run_stepper(start_kernel, commands, cycle=4, wakes=wakes)
    assert fewer == per_step
    assert [x for _, x in per_step[:12]] == [0, 0, 0, 0, 1, 2, 3, 4, 6, 8, 10, 12]
    # every ms from 0 to the end (12 ms), against wakes at 0, 3, 7, 11 (and 4, 8 with step 0)
    assert one.wake_count == 13 and stepper.wake_count == expected_wakes


def test_an_input_that_changes_inside_a_computed_window_stops_the_plant_by_name(
    start_kernel: KernelFactory,
) -> None:
    with pytest.raises(LookaheadError, match=r"input u changed 1 time\(s\) up to 4\.060 ms"):
        run_stepper(start_kernel, [2, 4], cycle=4, wakes=(3,))


@pytest.mark.parametrize("wakes", [(4,), (), (1, 1), (-1,)])
def test_wake_steps_outside_the_cycle_are_a_config_error(
    start_kernel: KernelFactory, wakes: tuple[int, ...],
) -> None:
    kernel = start_kernel(participants=1, until_ns=MS)
    with Participant("plant", kernel.socket_path) as node, pytest.raises(
            ConfigError, match="give distinct steps inside the cycle"):
        WindowedStepper(node, [], lambda _: None, dict, MS, cycle=4, wakes=wakes)
    kernel.stop()
