"""Scenario files: vehicle, entry speed, road friction, driver steering/brake, duration.

A scenario is data (``scenarios/*.yaml``), validated on load: a bad file is refused with
the field and the value named. An optional ``faults:`` list (``faults.py``) corrupts what
the ESC receives. ``overrides`` ({'driver.steering.amplitude_deg': 180})
set parameters of a scenario family, e.g. the sine-with-dwell amplitude and direction.
"""
import copy
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any

import numpy as np

from esc_common.config import package_share_dir, shipped_file
from esc_common.validation import ConfigError, Fields, load_yaml
from esc_common.vehicle import CarData
from esc_plant_sim import driver as drv
from esc_plant_sim.faults import Fault, check_within, parse_faults

DEG = math.pi / 180.0
BAR = 1e5
KMH = 1.0 / 3.6

STEERING_TYPES = ('table', 'sine_with_dwell', 'ramp', 'sine', 'sweep', 'path')
PATH_KINDS = ('iso3888_2', 'lane_change', 'circle')


@dataclass(frozen=True)
class Road:
    """Friction segments: segment i holds from global X >= start[i] (start[0] = -inf)."""

    start: np.ndarray
    left: np.ndarray
    right: np.ndarray


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    vehicle: str
    duration: float
    initial_speed: float
    road: Road
    spec: dict[str, Any]          # validated driver section, to build fresh drivers
    path: Path | None
    paper_reference: bool
    faults: tuple[Fault, ...] = ()    # what the ESC receives, over sim-time windows

    def make_driver(self, vehicle: CarData) -> drv.Driver:
        """A new driver (closed-loop drivers hold state, so one per run)."""
        return _build_driver(Fields(self.spec, f'{self.name}: driver'), vehicle, self.initial_speed)


def scenario_dir() -> Path:
    """Installed scenario directory (ament share), else the source tree."""
    return package_share_dir('esc_plant_sim', 'scenarios')


def scenario_path(name_or_path: str | Path) -> Path:
    return shipped_file('esc_plant_sim', 'scenarios', name_or_path, 'scenario')


def _apply_overrides(data: dict[str, Any], overrides: dict[str, Any], where: str) -> None:
    for dotted, value in overrides.items():
        node = data
        keys = dotted.split('.')
        for key in keys[:-1]:
            if not isinstance(node.get(key), dict):
                raise ConfigError(f'{where}: override {dotted!r}: no section {key!r}')
            node = node[key]
        node[keys[-1]] = value


def load_scenario(name_or_path: str | Path, overrides: dict[str, Any] | None = None) -> Scenario:
    """Load and validate a scenario by name or path."""
    path = scenario_path(name_or_path)
    data = copy.deepcopy(load_yaml(path))
    if overrides:
        _apply_overrides(data, overrides, path.name)
    return parse_scenario(data, path)


def parse_scenario(data: dict[str, Any], path: Path | None = None) -> Scenario:
    where = f'{path.name if path else "scenario"}:'
    top = Fields(data, where)
    name = top.text('name')
    description = top.text('description', default='')
    vehicle = top.text('vehicle')
    duration = top.number('duration', 0.0, 3600.0, strict_low=True)
    speed = top.number('initial_speed_kmh', 0.0, 300.0) * KMH
    paper = top.flag('paper_reference', default=False)
    road = _parse_road(top.sub('road'))
    driver_fields = top.sub('driver')
    spec = copy.deepcopy(dict(data['driver']))
    faults = parse_faults(top.raw('faults', default=None), f'{where} faults')
    check_within(faults, duration, f'{where} faults')
    top.finish()
    # validate the driver section once now, so a bad file fails at load, not mid-run
    _validate_driver(driver_fields)
    return Scenario(name, description, vehicle, duration, speed, road, spec, path, paper, faults)


def _parse_road(road: Fields) -> Road:
    if road.has('split_mu'):
        split = road.sub('split_mu')
        left, right = split.number('left', 0.05, 1.5), split.number('right', 0.05, 1.5)
        split.finish()
        starts, lefts, rights = [-math.inf], [left], [right]
    else:
        mu = road.number('mu', 0.05, 1.5)
        starts, lefts, rights = [-math.inf], [mu], [mu]
    steps = road.raw('mu_steps', default=[])
    if not isinstance(steps, list):
        raise ConfigError(f'road.mu_steps: must be a list, got {steps!r}')
    for i, item in enumerate(steps):
        step = Fields(item, f'road.mu_steps[{i}]')
        x = step.number('from_x', -1e6, 1e6)
        if x <= starts[-1]:
            raise ConfigError(f'road.mu_steps[{i}].from_x: {x} must increase along the list')
        if step.has('mu'):
            left = right = step.number('mu', 0.05, 1.5)
        else:
            left, right = step.number('left', 0.05, 1.5), step.number('right', 0.05, 1.5)
        step.finish()
        starts.append(x)
        lefts.append(left)
        rights.append(right)
    road.finish()
    return Road(np.array(starts), np.array(lefts), np.array(rights))


def _direction(fields: Fields) -> float:
    return 1.0 if fields.text('direction', ('left', 'right'), default='left') == 'left' else -1.0


def _validate_driver(fields: Fields) -> None:
    """Build a driver against a placeholder geometry only to run every check."""
    _build_driver(fields, None, 20.0)


def _build_driver(fields: Fields, vehicle: CarData | None, initial_speed: float) -> drv.Driver:
    steer = fields.sub('steering')
    kind = steer.text('type', STEERING_TYPES)
    steering: drv.Steering
    if kind == 'table':
        time = steer.numbers('time', low=0.0)
        angle = steer.numbers('angle_deg', low=-1080.0, high=1080.0)
        if len(time) != len(angle) or np.any(np.diff(time) <= 0.0):
            raise ConfigError('driver.steering: time must increase and match angle_deg in length')
        steering = drv.TableSteering(np.array(time), np.array(angle) * DEG)
    elif kind == 'sine_with_dwell':
        steering = drv.SineWithDwell(
            amplitude=steer.number('amplitude_deg', 0.0, 1080.0) * DEG,
            start=steer.number('start_s', 0.0, 3600.0),
            direction=_direction(steer),
            frequency=steer.number('frequency_hz', 0.01, 10.0, default=0.7),
            dwell=steer.number('dwell_s', 0.0, 10.0, default=0.5))
    elif kind == 'ramp':
        steering = drv.RampSteering(
            rate=steer.number('rate_deg_s', 0.0, 1000.0, strict_low=True) * DEG,
            start=steer.number('start_s', 0.0, 3600.0),
            limit=steer.number('max_deg', 0.0, 1080.0) * DEG,
            direction=_direction(steer))
    elif kind == 'sine':
        steering = drv.SineSteering(
            amplitude=steer.number('amplitude_deg', 0.0, 1080.0) * DEG,
            frequency=steer.number('frequency_hz', 0.01, 10.0),
            start=steer.number('start_s', 0.0, 3600.0),
            cycles=steer.number('cycles', 0.0, 1000.0, strict_low=True),
            direction=_direction(steer))
    elif kind == 'sweep':
        steering = drv.SweepSteering(
            amplitude=steer.number('amplitude_deg', 0.0, 1080.0) * DEG,
            f_start=steer.number('frequency_start_hz', 0.01, 10.0),
            f_end=steer.number('frequency_end_hz', 0.01, 10.0),
            start=steer.number('start_s', 0.0, 3600.0),
            duration=steer.number('duration_s', 0.0, 3600.0, strict_low=True),
            direction=_direction(steer))
        cycles = 0.5 * (steering.f_start + steering.f_end) * steering.duration
        if abs(cycles - round(cycles)) > 1e-6:
            raise ConfigError(f'driver.steering: the sweep ends after {cycles:.3f} cycles, so the '
                              'steering would jump to 0; choose duration_s for a whole number '
                              '(cycles = (frequency_start_hz + frequency_end_hz) / 2 x duration_s)')
    else:
        steering = _build_path_follower(steer, vehicle)
    steer.finish()

    brake = fields.sub('brake', default={'time': [0.0], 'pressure_bar': [0.0]})
    b_time = brake.numbers('time', low=0.0)
    b_pressure = brake.numbers('pressure_bar', low=0.0, high=300.0)
    if len(b_time) != len(b_pressure) or np.any(np.diff(b_time) <= 0.0):
        raise ConfigError('driver.brake: time must increase and match pressure_bar in length')
    brake.finish()

    speed = fields.sub('speed', default={'mode': 'coast'})
    mode = speed.text('mode', ('coast', 'hold'))
    release = speed.number('release_s', 0.0, 3600.0) if speed.has('release_s') else math.inf
    control = drv.SpeedControl(hold=mode == 'hold', target=initial_speed, release_time=release)
    speed.finish()
    fields.finish()
    return drv.Driver(steering, np.array(b_time), np.array(b_pressure) * BAR, control)


def _build_path_follower(steer: Fields, vehicle: CarData | None) -> drv.PathFollower:
    path_fields = steer.sub('path')
    kind = path_fields.text('kind', PATH_KINDS)
    if kind == 'iso3888_2':
        points = drv.iso3888_2_path(path_fields.number('start_x', 0.0, 1e5),
                                    path_fields.number('vehicle_width', 1.0, 3.0))
    elif kind == 'lane_change':
        points = drv.lane_change_path(path_fields.number('start_x', 0.0, 1e5),
                                      path_fields.number('offset', -20.0, 20.0),
                                      path_fields.number('length', 1.0, 1000.0))
    else:
        points = drv.circle_path(path_fields.number('radius', 5.0, 1e4, ),
                                 _direction(path_fields))
    path_fields.finish()
    preview = steer.number('preview_s', 0.05, 5.0, default=0.8)
    min_preview = steer.number('min_preview_m', 0.5, 100.0, default=5.0)
    max_angle = steer.number('max_deg', 1.0, 1080.0, default=540.0) * DEG
    wheelbase = vehicle.wheelbase if vehicle else 2.8
    ratio = vehicle.steering_ratio if vehicle else 16.0
    return drv.PathFollower(points, wheelbase, ratio, preview, min_preview, max_angle)
