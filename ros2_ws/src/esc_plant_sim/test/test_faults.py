"""The fault API: each kind on a sample, window edges, validation, scenario ``faults:``,
and the offline runner's delivery order and target rule."""
from dataclasses import replace
import math

from conftest import make_scenario
import numpy as np
import pytest

from esc_common.signals import SensorSample
from esc_common.validation import ConfigError
from esc_plant_sim.faults import Fault, FaultInjector, describe, faults_from_text, parse_faults
from esc_plant_sim.offline import make_plant, run
from esc_plant_sim.scenario import parse_scenario

PERIOD = 0.02


def sample(step: int, yaw_rate: float = 0.1) -> SensorSample:
    return SensorSample(step=step, time=step * PERIOD, steering_wheel_angle=0.2,
                        wheel_speed=np.array([70.0, 71.0, 72.0, 73.0]), engine_torque=50.0,
                        master_cylinder_pressure=1e5, brake_pressure=np.array([1e5, 2e5, 3e5, 4e5]),
                        ax=-1.0, ay=2.0, yaw_rate=yaw_rate)


def deliver(faults: list[Fault], steps: range, seed: int = 0) -> list[list[SensorSample]]:
    """Deliveries of steps whose yaw rate is 0.01 k and wheel speeds k + (0, 1, 2, 3)."""
    injector = FaultInjector(faults, seed)
    return [injector.deliveries(replace(sample(k, yaw_rate=0.01 * k), wheel_speed=k + np.arange(4.0)))
            for k in steps]


@pytest.mark.parametrize(('kind', 'magnitude', 'expected'), [
    ('spike', 1e6, 1e6), ('bias', 0.5, 0.6), ('scale', -2.0, -0.2), ('dropout', 0.0, math.nan)])
def test_sensor_fault_kinds_on_a_scalar_channel(kind, magnitude, expected):
    original = sample(50)
    [out] = FaultInjector([Fault('yaw_rate', kind, magnitude, 1.0, 1.2)]).deliveries(original)
    np.testing.assert_equal(out.yaw_rate, expected)
    assert out.ax == original.ax and out.step == 50
    assert original.yaw_rate == 0.1                                 # the input is not changed


def test_wheel_selects_one_element_and_the_truth_arrays_stay():
    original = sample(50)
    speeds = original.wheel_speed.copy()
    [out] = FaultInjector([Fault('wheel_speed', 'dropout', 0.0, 1.0, 1.2, wheel=2)]).deliveries(original)
    assert np.isnan(out.wheel_speed[2]) and np.array_equal(np.delete(out.wheel_speed, 2), [70, 71, 73])
    assert np.array_equal(original.wheel_speed, speeds)             # shared with the truth in the plant
    [out] = FaultInjector([Fault('brake_pressure', 'bias', -1e5, 1.0, 1.2)]).deliveries(original)
    assert np.array_equal(out.brake_pressure, [0.0, 1e5, 2e5, 3e5])


def test_stuck_holds_the_value_at_the_window_start():
    out = deliver([Fault('yaw_rate', 'stuck', 0.0, 0.1, 0.2),
                   Fault('wheel_speed', 'stuck', 0.0, 0.1, 0.2, wheel=1)], range(3, 12))
    assert [d[0].yaw_rate for d in out] == pytest.approx([0.03, 0.04, *[0.05] * 5, 0.10, 0.11])
    assert [d[0].wheel_speed[1] for d in out] == [4, 5, 6, 6, 6, 6, 6, 11, 12]
    assert [d[0].wheel_speed[0] for d in out] == list(range(3, 12))


def test_noise_is_seeded_and_only_in_the_window():
    fault = Fault('ay', 'noise', 0.5, 0.1, 0.3)
    a = [d[0].ay for d in deliver([fault], range(20))]
    b = [d[0].ay for d in deliver([fault], range(20))]
    c = [d[0].ay for d in deliver([fault], range(20), seed=1)]
    assert a == b and a != c
    assert a[:5] == [2.0] * 5 and a[15:] == [2.0] * 5 and 2.0 not in a[5:15]
    assert 0.1 < np.std(np.array(c[5:15]) - 2.0) < 1.5


def test_window_includes_start_excludes_end():
    """1.0-1.2 s is steps 50-59 (k x 0.02 in floats, no off-by-one at either edge)."""
    out = deliver([Fault('yaw_rate', 'spike', 9.0, 1.0, 1.2)], range(45, 65))
    hit = [d[0].step for d in out if d[0].yaw_rate == 9.0]
    assert hit == list(range(50, 60))
    out = deliver([Fault('yaw_rate', 'spike', 9.0, 0.06, 0.08)], range(10))   # 3 x 0.02 != 0.06
    assert [d[0].step for d in out if d[0].yaw_rate == 9.0] == [3]


def test_counter_faults_delivery_order():
    steps = lambda faults: [[s.step for s in d] for d in deliver(faults, range(6))]   # noqa: E731
    window = (0.04, 0.08)                                                   # steps 2 and 3
    assert steps([Fault('step', 'ahead', 5, *window)]) == [[0], [1], [7], [8], [4], [5]]
    assert steps([Fault('step', 'behind', 3, *window)]) == [[0], [1], [0], [0], [4], [5]]
    assert steps([Fault('step', 'duplicate', 0, *window)]) == [[0], [1], [2, 2], [3, 3], [4], [5]]
    assert steps([Fault('step', 'reorder', 0, *window)]) == [[0], [1], [2, 1], [3, 2], [4], [5]]
    assert steps([Fault('step', 'drop', 0, *window)]) == [[0], [1], [], [], [4], [5]]
    assert steps([Fault('step', 'reorder', 0, 0.0, 0.02)]) == [[0], [1], [2], [3], [4], [5]]


def test_reorder_delivers_the_previous_faulted_sample():
    out = deliver([Fault('yaw_rate', 'spike', 7.0, 0.04, 0.06), Fault('step', 'reorder', 0, 0.06, 0.08)],
                  range(5))
    late = out[3][1]
    assert late.step == 2 and late.yaw_rate == 7.0 and out[3][0].yaw_rate == pytest.approx(0.03)


@pytest.mark.parametrize(('fields', 'message'), [
    ({'channel': 'yaw'}, "x: faults[0].channel: 'yaw' is not one of"),
    ({'kind': 'ahead'}, "x: faults[0].kind: 'ahead' is not one of ['spike'"),
    ({'channel': 'step'}, "x: faults[0].kind: 'spike' is not one of ['ahead'"),
    ({'magnitude': 'big'}, "x: faults[0].magnitude: 'big' is not a finite number"),
    ({'magnitude': float('inf')}, 'x: faults[0].magnitude: inf is not a finite number'),
    ({'magnitude': '1.0e6'}, "x: faults[0].magnitude: '1.0e6' is not a finite number (YAML reads"),
    ({'kind': 'dropout', 'magnitude': 3}, "x: faults[0].magnitude: 3 is not used by kind 'dropout'"),
    ({'kind': 'noise', 'magnitude': -1}, 'x: faults[0].magnitude: -1 is negative'),
    ({'channel': 'step', 'kind': 'ahead', 'magnitude': 1.5}, 'x: faults[0].magnitude: 1.5 is not a whole'),
    ({'start_s': -0.1}, 'x: faults[0].start_s: -0.1 is negative'),
    ({'end_s': 1.0}, 'x: faults[0].end_s: 1.0 is not after start_s 1.0'),
    ({'wheel': 1}, "x: faults[0].wheel: 1 given, but only ['wheel_speed', 'brake_pressure'] have"),
    ({'channel': 'wheel_speed', 'wheel': 4}, 'x: faults[0].wheel: 4 is not 0-3'),
    ({'channel': 'wheel_speed', 'wheel': 'XX'}, "x: faults[0].wheel: 'XX' is not 0-3"),
    ({'at': 1.0}, "x: faults[0]: unknown field(s) ['at']"),
])
def test_validation_names_the_field_and_the_value(fields, message):
    data = {'channel': 'yaw_rate', 'kind': 'spike', 'magnitude': 1.0, 'start_s': 1.0, 'end_s': 1.5,
            **fields}
    with pytest.raises(ConfigError) as err:
        parse_faults([data], 'x: faults')
    assert str(err.value).startswith(message), str(err.value)
    assert '\n' not in str(err.value)


def test_direct_construction_is_validated_and_missing_fields_are_named():
    with pytest.raises(ConfigError, match=r"^fault.kind: 'stick' is not one of"):
        Fault('yaw_rate', 'stick', 0.0, 1.0, 2.0)
    with pytest.raises(ConfigError, match=r'^x\[0\].end_s: required field is missing'):
        parse_faults([{'channel': 'ax', 'kind': 'dropout', 'start_s': 1.0}], 'x')


def test_text_and_labels():
    faults = faults_from_text('[{channel: yaw_rate, kind: spike, magnitude: 1.0e+6, start_s: 1, end_s: 1.2},'
                              ' {channel: wheel_speed, wheel: RL, kind: dropout, start_s: 2.25, end_s: 3}]',
                              'parameter faults')
    assert faults[1].wheel == 2
    assert describe(faults) == 'yaw_rate spike 1e+06 @ 1.0-1.2 s; wheel_speed[RL] dropout @ 2.25-3.0 s'
    assert describe([]) == 'none' and faults_from_text('  ', 'p') == ()
    with pytest.raises(ConfigError, match=r'^parameter faults: must be a list of fault mappings'):
        faults_from_text('{channel: ax}', 'parameter faults')
    with pytest.raises(ConfigError, match=r'^parameter faults: not valid YAML: '):
        faults_from_text('[{channel: ax', 'parameter faults')


def _scenario_data(faults) -> dict:
    return {'name': 'f', 'vehicle': 'd_class_sedan', 'duration': 2.0, 'initial_speed_kmh': 60.0,
            'road': {'mu': 0.9}, 'driver': {'steering': {'type': 'table', 'time': [0.0], 'angle_deg': [0.0]}},
            'faults': faults}


def test_scenario_faults_are_parsed_and_validated():
    s = parse_scenario(_scenario_data([{'channel': 'ax', 'kind': 'bias', 'magnitude': 0.3,
                                        'start_s': 0.5, 'end_s': 1.0}]))
    assert s.faults == (Fault('ax', 'bias', 0.3, 0.5, 1.0),)
    assert parse_scenario({k: v for k, v in _scenario_data(None).items() if k != 'faults'}).faults == ()
    with pytest.raises(ConfigError, match=r"^scenario: faults\[0\].kind: 'jam' is not one of"):
        parse_scenario(_scenario_data([{'channel': 'ax', 'kind': 'jam', 'start_s': 0.5, 'end_s': 1.0}]))
    with pytest.raises(ConfigError, match=r'^scenario: faults\[0\].start_s: 2.0 is not before the end'):
        parse_scenario(_scenario_data([{'channel': 'ax', 'kind': 'dropout', 'start_s': 2.0, 'end_s': 3.0}]))


def test_faults_change_what_the_esc_sees_never_the_truth():
    scenario = make_scenario(duration=0.4)
    clean = run(make_plant(scenario))
    faulty = run(make_plant(replace(scenario, faults=(Fault('yaw_rate', 'spike', 1e6, 0.1, 0.2),)),
                            faults=[Fault('step', 'duplicate', 0, 0.3, 0.34)]))
    for name, values in clean.truth.items():
        assert np.array_equal(values, faulty.truth[name]), name
    assert np.array_equal(faulty.sensors['yaw_rate'], clean.sensors['yaw_rate'])   # as measured
    assert list(faulty.delivered['step']) == [*range(15), 15, 15, 16, 16, *range(17, 21)]
    assert np.count_nonzero(faulty.delivered['yaw_rate'] == 1e6) == 5
    assert np.array_equal(clean.delivered['yaw_rate'], clean.sensors['yaw_rate'])


def test_offline_run_calls_the_controller_per_delivery_and_applies_the_first_target_of_the_step():
    """Steps 5-6 duplicated, 8 ahead by 2, 10-11 reordered, 13 dropped: each step gets the
    first target returned for a sample of its own counter, else none (the driver's)."""
    faults = [Fault('step', 'duplicate', 0, 0.10, 0.14), Fault('step', 'ahead', 2, 0.16, 0.18),
              Fault('step', 'reorder', 0, 0.20, 0.24), Fault('step', 'drop', 0, 0.26, 0.28)]
    calls = []

    def controller(s: SensorSample):
        calls.append(s.step)
        n = calls.count(s.step)
        return None if s.step == 3 else np.full(4, 1e4 * s.step + n)      # none for step 3
    rec = run(make_plant(make_scenario(duration=0.32), faults=faults), controller)
    assert calls == [0, 1, 2, 3, 4, 5, 5, 6, 6, 7, 10, 9, 10, 9, 11, 10, 12, 14, 15]
    applied = rec.commands[:, 0]
    expected = [1e4 * k + 1 for k in range(17)]
    expected[10] += 1                           # counter 10 was seen before (the ahead sample of step 8)
    for missing in (3, 8, 13, 16):              # None, ahead (answered as 10), dropped, the end
        expected[missing] = math.nan
    np.testing.assert_array_equal(applied, expected)
