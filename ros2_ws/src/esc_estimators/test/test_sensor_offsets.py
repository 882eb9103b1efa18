"""Offset learning in straight driving (sensor_offsets.py)."""
import math

import pytest

from esc_common.vehicle import load_vehicle
from esc_estimators.sensor_offsets import OffsetLearner

GOOD = {'yaw_rate': True, 'ay': True, 'steering_wheel_angle': True}


def learner():
    return OffsetLearner(load_vehicle('d_class_sedan'), 0.02, 0.5, 2.0, 0.01, 0.2)


def test_straight_driving_teaches_all_three_offsets():
    learn = learner()
    for _ in range(200):                        # 4 s straight at 20 m/s, wheels say r = 0
        off = learn.update(0.008, 0.0, 0.09, 0.002, 20.0, GOOD)
    assert (off.yaw_rate, off.ay, off.steer_angle) == pytest.approx((0.008, 0.09, 0.002), rel=1e-3)


def test_nothing_is_learnt_in_a_turn_without_a_wheel_reference_or_from_a_flagged_channel():
    learn = learner()
    for _ in range(100):
        learn.update(0.3, 0.29, 4.0, 0.03, 20.0, GOOD)        # cornering
        learn.update(0.008, None, 0.09, 0.002, 20.0, GOOD)    # no free-rolling axle
        learn.update(0.008, 0.0, 0.09, 0.002, 1.0, GOOD)      # below min_speed
    assert (learn.offsets.yaw_rate, learn.offsets.ay, learn.offsets.steer_angle) == (0.0, 0.0, 0.0)
    flagged = {**GOOD, 'yaw_rate': False}
    for _ in range(100):
        learn.update(0.008, 0.0, 0.09, 0.002, 20.0, flagged)
    assert learn.offsets.yaw_rate == 0.0 and learn.offsets.ay > 0.08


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
