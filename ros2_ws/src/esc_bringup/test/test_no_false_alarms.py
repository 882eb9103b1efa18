"""No false alarms: in fault-free driving the sensor monitor flags nothing and the state
is never DEGRADED or passive, for every shipped scenario and both cars, with and without
production-grade sensor noise (Gaussian on every channel, and the production set with its
offsets, quantisation and tooth-edge wheel speeds; offline closed loop, the bus's cores)."""
import math
from pathlib import Path

import numpy as np
import pytest

from esc_common.metrics import SPIN_OUT_BETA
from esc_common.signals import StateStatus
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.offline import make_plant, run
from esc_plant_sim.sensors import SensorNoise, noise_profile

SCENARIOS = sorted(p.stem for p in (Path(__file__).resolve().parents[2] / 'esc_plant_sim'
                                    / 'scenarios').glob('*.yaml'))
VEHICLES = ('d_class_sedan', 'mid_size_suv')
#: 1 sigma of production ESC sensors: 0.3 deg/s gyro, 0.05 m/s^2 accelerometers,
#: 0.1 deg steering wheel, 0.05 rad/s wheel speed, 0.2 bar pressures, 2 N m torque
NOISE = {'steering_wheel_angle': 0.002, 'wheel_speed': 0.05, 'engine_torque': 2.0,
         'master_cylinder_pressure': 2e4, 'brake_pressure': 2e4, 'ax': 0.05, 'ay': 0.05,
         'yaw_rate': 0.0052}
#: split-mu straight braking spins the car with every ESC variant (also before the
#: monitor existed); it is checked up to the spin-out only
SPINS = {'split_mu_straight_brake'}
NOISY_IN_CI = {'paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake', 'mu_step_turn'}
#: the production sensor set the ESC is designed for (offsets of both signs), in CI on one scenario
PRODUCTION_IN_CI = {'moderate_lane_change'}
NOISES = ('clean', 'noisy', 'production_plus', 'production_minus')


def sensor_noise(kind: str):
    if kind == 'clean':
        return None
    return SensorNoise(NOISE, {}, 7) if kind == 'noisy' else noise_profile(kind, 7)


def flagged_steps(scenario: str, vehicle: str, noise: str,
                  overrides: dict | None = None) -> list[tuple[float, str]]:
    plant = make_plant(scenario, vehicle, noise=sensor_noise(noise), overrides=overrides)
    pipeline = EscPipeline.from_config(vehicle, 'proposed')
    bad: list[tuple[float, str]] = []

    def controller(sample):
        out = pipeline.step(sample)
        if out.state.status != StateStatus.OK or out.state.sensor_faults:
            bad.append((out.state.time, out.state.status_reason))
        return None if out.brakes.safe_state else out.brakes.pressure
    rec = run(plant, controller)
    if scenario in SPINS:
        spin = np.flatnonzero(np.abs(rec.truth['beta']) > SPIN_OUT_BETA)
        cut = rec.truth['time'][spin[0]] if len(spin) else math.inf
        bad = [b for b in bad if b[0] < cut]
    return bad


def in_ci(scenario: str, noise: str) -> bool:
    return noise == 'clean' or (noise == 'noisy' and scenario in NOISY_IN_CI) \
        or (noise.startswith('production') and scenario in PRODUCTION_IN_CI)


CASES = [pytest.param(s, v, n, id=f'{s}-{v}-{n}', marks=() if in_ci(s, n) else pytest.mark.slow)
         for s in SCENARIOS for v in VEHICLES for n in NOISES]


@pytest.mark.parametrize(('scenario', 'vehicle', 'noise'), CASES)
def test_fault_free_driving_flags_nothing(scenario, vehicle, noise):
    assert flagged_steps(scenario, vehicle, noise) == []


#: the sine-with-dwell series' largest amplitudes (deg; 6.5 A is 154-161 deg, the series
#: goes on to 270): the SUV's slide being caught after the dwell (beta decaying from 10 deg
#: with the hand wheel still) once read as an a_y fault from 235 deg on
SWD = [pytest.param(v, a, d, n, id=f'{v}-{a}-{d}-{n}',
                    marks=() if (v, a, d, n) == ('mid_size_suv', 235.0, 'left', 'clean')
                    else pytest.mark.slow)
       for v in VEHICLES for a in (235.0, 270.0) for d in ('left', 'right') for n in ('clean', 'noisy')]


@pytest.mark.parametrize(('vehicle', 'amplitude', 'direction', 'noise'), SWD)
def test_the_sine_with_dwell_at_its_largest_amplitudes_flags_nothing(vehicle, amplitude,
                                                                   direction, noise):
    assert flagged_steps('fmvss126_sine_with_dwell', vehicle, noise, {
        'driver.steering.amplitude_deg': amplitude, 'driver.steering.direction': direction}) == []
