"""Scenario files: all load, bad ones are refused with field and value, the paper
scenarios are frozen and reproduce the paper's no-ESC outcomes on this plant."""
import copy
import hashlib
import math

import numpy as np
import pytest
import yaml

from esc_common.metrics import EXCESSIVE_BETA, SPIN_OUT_BETA, peak_abs_beta
from esc_common.validation import ConfigError
from esc_plant_sim.driver import Pose, SineWithDwell
from esc_plant_sim.offline import make_plant, run
from esc_plant_sim.scenario import load_scenario, parse_scenario, scenario_dir, scenario_path

#: SHA-256 of the paper scenarios as frozen before any controller was tuned. A change
#: of these files needs a reason in the commit and a note in README (results move).
FROZEN = {
    'paper_high_mu_turn_brake': 'c2c24361c61a35280bc096aa275e919fb271e74cea0bd2e196bbb8d327d442cd',
    'paper_low_mu_slalom_brake': 'c3cf8642e13434be1223b1e980767c4a5bc1bcbd5681f6d88a522d4aca423805',
}


def all_scenarios():
    return sorted(p.stem for p in scenario_dir().glob('*.yaml'))


def test_required_scenarios_exist():
    assert {'paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake',
            'fmvss126_slowly_increasing_steer', 'fmvss126_sine_with_dwell',
            'iso3888_2_double_lane_change', 'steady_state_circle'} <= set(all_scenarios())


@pytest.mark.parametrize('name', all_scenarios())
def test_every_scenario_loads_and_runs_a_second(name):
    plant = make_plant(name)
    for _ in range(50):
        plant.sample()
        plant.advance()
    assert math.isfinite(plant.state.sum())


@pytest.mark.parametrize('name', sorted(FROZEN))
def test_paper_scenarios_are_frozen(name):
    digest = hashlib.sha256(scenario_path(name).read_bytes()).hexdigest()
    assert digest == FROZEN[name], f'{name}.yaml changed after it was frozen'
    assert load_scenario(name).paper_reference


def _raw(name):
    return yaml.safe_load(scenario_path(name).read_text())


@pytest.mark.parametrize('edit, message', [
    (lambda d: d.pop('duration'), r'duration: required field is missing'),
    (lambda d: d.__setitem__('initial_speed_kmh', -10), r'initial_speed_kmh: -10.0 is outside'),
    (lambda d: d['road'].__setitem__('mu', 3.0), r'road.mu: 3.0 is outside'),
    (lambda d: d['driver']['steering'].__setitem__('type', 'zigzag'),
     r"driver.steering.type: 'zigzag' is not one of"),
    (lambda d: d['driver']['steering'].__setitem__('amplitude', 3),
     r"unknown field\(s\) \['amplitude'\]"),
    (lambda d: d['driver']['brake'].__setitem__('pressure_bar', [0, 0, -5, 0]),
     r'pressure_bar\[2\]: -5 is not a number in'),
    (lambda d: d['driver']['brake'].__setitem__('time', [0.0, 4.0, 3.0, 8.0]),
     r'time must increase'),
    (lambda d: d['road'].__setitem__('mu_steps', [{'from_x': 10.0, 'mu': 0.3},
                                                  {'from_x': 5.0, 'mu': 0.5}]),
     r'mu_steps\[1\].from_x: 5.0 must increase'),
])
def test_bad_scenario_is_refused_with_field_and_value(edit, message):
    data = copy.deepcopy(_raw('paper_high_mu_turn_brake'))
    edit(data)
    with pytest.raises(ConfigError, match=message):
        parse_scenario(data)


def test_unknown_scenario_lists_known_ones():
    with pytest.raises(ConfigError, match='known: .*paper_high_mu_turn_brake'):
        load_scenario('nope')


def test_overrides_set_amplitude_and_direction():
    s = load_scenario('fmvss126_sine_with_dwell', {'driver.steering.amplitude_deg': 120.0,
                                                   'driver.steering.direction': 'right'})
    steering = make_plant(s).driver.steering
    assert isinstance(steering, SineWithDwell)
    assert steering.amplitude == pytest.approx(math.radians(120.0))
    assert steering.direction == -1.0
    with pytest.raises(ConfigError, match="override 'driver.nothing.x': no section 'nothing'"):
        load_scenario('fmvss126_sine_with_dwell', {'driver.nothing.x': 1})


def test_sine_with_dwell_shape():
    """0.7 Hz: first peak at 1/(4f), second (opposite) peak at 3/(4f) held 0.5 s, zero at
    1/f + 0.5 s (COS)."""
    s = SineWithDwell(amplitude=1.0, start=1.0, direction=1.0)
    f = 0.7
    pose = Pose(0.0, 0.0, 0.0, 22.0)
    assert s(1.0 + 0.25 / f, pose) == pytest.approx(1.0)
    assert s(1.0 + 0.75 / f, pose) == pytest.approx(-1.0)
    assert s(1.0 + 0.75 / f + 0.49, pose) == pytest.approx(-1.0)
    assert s(s.completion_time, pose) == pytest.approx(0.0, abs=1e-12)
    assert s(s.completion_time + 1.0, pose) == 0.0
    assert s.completion_time == pytest.approx(1.0 + 1.0 / f + 0.5)


def test_high_mu_paper_scenario_spins_out_without_esc():
    t = run(make_plant('paper_high_mu_turn_brake')).truth
    assert peak_abs_beta(t['beta'], t['vx'], t['vy']) > SPIN_OUT_BETA
    before_brake = t['time'] < 4.0
    assert peak_abs_beta(t['beta'][before_brake], t['vx'][before_brake],
                         t['vy'][before_brake]) < SPIN_OUT_BETA     # braking causes it


def test_low_mu_paper_scenario_shows_excessive_side_slip_without_esc():
    t = run(make_plant('paper_low_mu_slalom_brake')).truth
    peak = peak_abs_beta(t['beta'], t['vx'], t['vy'])
    assert peak > EXCESSIVE_BETA
    assert np.max(np.abs(t['ay'])) > 0.9 * 0.3 * 9.80665            # at the friction limit


def test_path_follower_holds_the_circle():
    t = run(make_plant('steady_state_circle')).truth
    settled = t['time'] > 8.0
    radius = np.hypot(t['x'][settled] - 30.0, t['y'][settled] - 100.0)
    assert np.all(np.abs(radius - 100.0) < 0.5)


def test_double_lane_change_steers_through_the_course():
    """70 km/h is at this car's limit: the driver reaches the side lane (its centre is
    3.59 m left) and comes back; the cone tolerance is the ESC's business, not asserted."""
    t = run(make_plant('iso3888_2_double_lane_change')).truth
    in_side_lane = (t['x'] > 20.0 + 25.5) & (t['x'] < 20.0 + 36.5)
    assert np.all(t['y'][in_side_lane] > 2.5)
    assert np.all(t['y'][t['x'] < 32.0] < 0.3)


def test_moderate_lane_change_is_followed_closely():
    t = run(make_plant('moderate_lane_change')).truth
    done = t['x'] > 30.0 + 50.0 + 40.0
    assert np.all(np.abs(t['y'][done] - 3.5) < 0.2)
    assert np.max(t["y"]) < 3.5 + 0.4             # driver overshoot, measured 0.32 m
    assert np.max(np.abs(t['ay'])) < 0.3 * 9.80665     # normal driving


def test_the_sweep_rises_in_frequency_and_must_end_on_a_whole_cycle():
    """The identification drive's steering: the half-cycles shrink steadily to about
    1 / (2 x 0.8 Hz) at the end; a duration ending mid-cycle is refused."""
    plant = make_plant('identification_sweep')
    steer = plant.driver.steering
    t = np.arange(1.0, 13.0, 0.001)
    angle = np.array([steer(x, None) for x in t])
    crossings = t[1:][np.diff(np.sign(angle)) != 0]
    gaps = np.diff(crossings)
    assert np.all(np.diff(gaps) < 0.0)
    assert gaps[0] > 1.5 and gaps[-1] == pytest.approx(1 / (2 * 0.8), rel=0.1)
    assert abs(steer(12.999, None)) < 0.01 * steer.amplitude      # ends near zero
    data = copy.deepcopy(_raw('identification_sweep'))
    data['driver']['steering']['duration_s'] = 11.5
    with pytest.raises(ConfigError, match='sweep ends after 5.750 cycles'):
        parse_scenario(data)
