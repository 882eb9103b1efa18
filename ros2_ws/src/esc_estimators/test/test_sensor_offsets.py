"""Offset learning in straight driving (sensor_offsets.py)."""
import math

import pytest

from esc_common.vehicle import load_vehicle
from esc_estimators.sensor_offsets import OffsetLearner

GOOD = {'yaw_rate': True, 'ay': True, 'steering_wheel_angle': True, 'ax': True}


def learner():
    return OffsetLearner(load_vehicle('d_class_sedan'), 0.02, 0.5, 2.0, 0.01, 0.2)


def test_straight_driving_teaches_all_four_offsets():
    learn = learner()
    for _ in range(200):      # 4 s straight at 20 m/s, wheels say r = 0, braking at 0.3 m/s^2
        off = learn.update(0.008, 0.0, 0.09, 0.002, 20.0, GOOD, -0.25, -0.3)
    assert (off.yaw_rate, off.ay, off.steer_angle, off.ax) \
        == pytest.approx((0.008, 0.09, 0.002, 0.05), rel=1e-3)


def test_a_x_is_learnt_only_against_free_rolling_wheels_and_while_believed():
    learn = learner()
    for _ in range(200):
        learn.update(0.0, 0.0, 0.0, 0.0, 20.0, GOOD, 0.1, None)             # every wheel braked
        learn.update(0.0, 0.0, 0.0, 0.0, 20.0, {**GOOD, 'ax': False}, 0.1, 0.0)
    assert learn.offsets.ax == 0.0
    bounded = learner()
    for _ in range(300):
        bounded.update(0.0, 0.0, 0.0, 0.0, 20.0, GOOD, 3.0, 0.0)
    assert bounded.offsets.ax == pytest.approx(2.0 * load_vehicle('d_class_sedan')
                                               .sensor_noise.acceleration_offset)


@pytest.mark.parametrize(('why', 'sample'), [
    ('cornering', (0.3, 0.29, 4.0, 0.03, 20.0)),
    ('no free-rolling axle', (0.008, None, 0.09, 0.002, 20.0)),
    ('below min_speed', (0.008, 0.0, 0.09, 0.002, 1.0)),
    ('steering far from straight', (0.008, 0.0, 0.09, 0.05, 20.0)),
    ('a_y far from straight', (0.008, 0.0, 1.0, 0.002, 20.0))])
def test_nothing_is_learnt_without_straight_driving(why, sample):
    learn = learner()
    for _ in range(100):
        learn.update(*sample, GOOD)
    assert (learn.offsets.yaw_rate, learn.offsets.ay, learn.offsets.steer_angle) == (0.0, 0.0, 0.0), why


def test_a_flagged_channel_teaches_nothing_and_a_turn_in_is_not_straight():
    learn = learner()
    for _ in range(100):
        learn.update(0.008, 0.0, 0.09, 0.002, 20.0, {**GOOD, 'yaw_rate': False})
    assert learn.offsets.yaw_rate == 0.0 and learn.offsets.ay > 0.08
    turn_in = learner()     # 4 s straight, a turn-in that still passes for straight, a corner
    for _ in range(200):
        turn_in.update(0.008, 0.0, 0.09, 0.002, 20.0, GOOD)
    learnt = turn_in.offsets.ay
    for k in range(40):
        beginning = k < 8   # r below 0.01, a_y 0.45 (< 0.5): straight by the sample's own test
        turn_in.update(0.008, 0.005 if beginning else 0.2, 0.45 if beginning else 3.0,
                       0.002 if beginning else 0.03, 20.0, GOOD)
    assert learnt == pytest.approx(0.09, rel=1e-3)
    assert turn_in.offsets.ay < learnt + 0.01   # the turn-in's a_y was not taken for an offset


def test_offsets_are_bounded_by_twice_the_calibrations_largest():
    v = load_vehicle('d_class_sedan')
    learn = learner()
    for _ in range(300):
        learn.update(0.5, 0.0, 0.4, 0.009, 20.0, GOOD)
    assert learn.offsets.yaw_rate == pytest.approx(2.0 * v.sensor_noise.yaw_rate_offset)
    assert learn.offsets.ay == pytest.approx(2.0 * v.sensor_noise.acceleration_offset)
    assert learn.offsets.steer_angle == pytest.approx(2.0 * v.sensor_noise.steering_offset
                                                      / v.steering_ratio)
    assert math.isfinite(learn.offsets.steer_angle)
