"""Offline runner: steps the plant core without ROS, optionally closing a brake loop.

The controller, if any, is called with the sensor sample of step k and returns the
four wheel pressure targets for step k (or None for "no command"), which is the bus's
timing contract; bus and offline runs of one scenario give identical ground truth.
With faults the controller is called for every delivered sample in order (none, two,
a late one, a wrong counter), and step k gets the first target returned for a sample
whose ``step`` is k; no such target means no command (the driver's pressure), as a
lockstep timeout on the bus.
"""
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from esc_common.signals import MasterRelative, SensorSample, TruthSample
from esc_plant_sim.faults import Fault
from esc_plant_sim.plant import Plant
from esc_plant_sim.plant_model import build_plant_model, load_plant_vehicle
from esc_plant_sim.scenario import Scenario, load_scenario
from esc_plant_sim.sensors import SensorNoise

BrakeController = Callable[[SensorSample], 'np.ndarray | MasterRelative | None']


@dataclass
class Recording:
    """Time series of one run: ``truth[name]`` and ``sensors[name]`` arrays, one row per step
    (the sensors as measured); ``delivered[name]``: the samples the controller received,
    one row per delivery in order (equal to ``sensors`` without faults)."""

    scenario: Scenario
    truth: dict[str, np.ndarray]
    sensors: dict[str, np.ndarray]
    commands: np.ndarray            # (steps, 4) brake targets applied, NaN where none
    delivered: dict[str, np.ndarray]

    @property
    def time(self) -> np.ndarray:
        return self.truth['time']


def _stack(samples: list, cls) -> dict[str, np.ndarray]:
    return {f.name: np.array([getattr(s, f.name) for s in samples]) for f in fields(cls)}


def make_plant(scenario: str | Path | Scenario, vehicle: str | Path | None = None,
               rate_hz: float = 1000.0, noise: SensorNoise | None = None,
               overrides: dict | None = None, faults: Sequence[Fault] = ()) -> Plant:
    """Plant for a scenario (name, path or object); ``vehicle`` (car name, car folder or
    ``plant.yaml`` path) defaults to the scenario's car; ``faults`` are added to the
    scenario's."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    model = build_plant_model(load_plant_vehicle(vehicle or scenario.vehicle))
    return Plant(model, scenario, rate_hz=rate_hz, noise=noise, faults=faults)


def control(controller: BrakeController, deliveries: list[SensorSample], step: int) -> np.ndarray | None:
    """Call ``controller`` for every delivered sample in order; the target of ``step`` is
    the first non-None one returned for a sample whose counter is ``step``."""
    target = None
    for sample in deliveries:
        out = controller(sample)
        if target is None and out is not None and sample.step == step:
            target = out
    return target


def run(plant: Plant, controller: BrakeController | None = None,
        progress: Callable[[float], None] | None = None) -> Recording:
    """Run the plant's scenario to its end."""
    truths: list[TruthSample] = []
    sensors: list[SensorSample] = []
    delivered: list[SensorSample] = []
    commands = []
    while True:
        sensor, truth = plant.sample()
        deliveries = plant.deliveries(sensor)
        sensors.append(sensor)
        truths.append(truth)
        delivered.extend(deliveries)
        if plant.done:
            break
        target = control(controller, deliveries, plant.step_index) if controller else None
        commands.append(np.full(4, np.nan) if target is None else np.asarray(
            target.pressure if isinstance(target, MasterRelative) else target, float))
        plant.advance(target)
        if progress and plant.step_index % 50 == 0:
            progress(plant.time / plant.scenario.duration)
    commands.append(np.full(4, np.nan))
    return Recording(plant.scenario, _stack(truths, TruthSample), _stack(sensors, SensorSample),
                     np.array(commands), _stack(delivered, SensorSample))
