"""Message conversions both ways: what a node decodes is what the core encoded."""
from dataclasses import fields

from builtin_interfaces.msg import Time
import numpy as np
import pytest

from esc_common.signals import BrakeTargets, MasterRelative, StateEstimate, StateStatus, TireEstimate
from esc_ros.conversions import (
    brakes_from_msg,
    brakes_to_msg,
    stamp_from_ns,
    stamp_ns,
    state_from_msg,
    state_to_msg,
    step_stamp,
    tires_from_msg,
    tires_to_msg,
)


@pytest.mark.parametrize(('safe', 'relative'), [(False, False), (False, True), (True, False)])
def test_a_brake_command_decodes_to_the_targets_and_the_hydraulics_target(safe, relative):
    sent = BrakeTargets(step=7, pressure=np.array([1e6, 2e6, 0.0, 5e5]),
                        esc_pressure=np.array([0.0, 1e6, 0.0, 0.0]), driver_pressure=5e5,
                        slip_limited=np.array([False, True, False, False]), safe_state=safe,
                        master_relative=relative)
    got = brakes_from_msg(brakes_to_msg(sent, Time(sec=0, nanosec=140_000_000)))
    for name in ('step', 'driver_pressure', 'safe_state', 'master_relative'):
        assert getattr(got, name) == getattr(sent, name), name
    for name in ('pressure', 'esc_pressure', 'slip_limited'):
        assert np.array_equal(getattr(got, name), getattr(sent, name)), name
    target = got.hydraulics_target()
    if safe:
        assert target is None
    elif relative:
        assert isinstance(target, MasterRelative) and target.assumed_master == 5e5
        assert np.array_equal(target.pressure, sent.pressure)
    else:
        assert np.array_equal(target, sent.pressure)


def test_stamps_are_exact_integers_of_the_step():
    assert stamp_ns(step_stamp(123_456, 20_000_000)) == 123_456 * 20_000_000
    assert stamp_ns(stamp_from_ns(3_000_000_001)) == 3_000_000_001


def test_tire_parameters_carry_every_field_both_ways():
    sent = TireEstimate(step=9, c_front=121e3, c_rear=99e3, mu=0.83, confidence=0.7, excited=True,
                        c_front_variance=4e6, c_rear_variance=9e6, mu_variance=1e-3,
                        excitation_front=0.9, excitation_rear=0.8, c_front_held=False,
                        c_rear_held=True, mu_held=False, c_front_clamped=True,
                        c_rear_clamped=False, mu_clamped=True, slip_offset=-0.0012)
    got = tires_from_msg(tires_to_msg(sent, Time(sec=0, nanosec=180_000_000)))
    assert got == sent


def test_vehicle_state_carries_the_cross_check_faults():
    sent = StateEstimate(
        step=3, time=0.06, status=StateStatus.DEGRADED, status_reason='a_y', vx=20.0, vy=0.1,
        beta=0.005, beta_dot=0.0, yaw_rate=0.2, yaw_acceleration=0.1, ax=0.0, ay=4.0,
        steer_angle=0.02, fx=np.zeros(4), fy_front=3e3, fy_rear=2e3, fz=np.full(4, 3e3),
        slip_ratio=np.zeros(4), slip_angle=np.full(4, 0.01), sensor_faults=16,
        sensor_faults_cross_check=16, degraded_causes=1)
    got = state_from_msg(state_to_msg(sent, Time(sec=0, nanosec=60_000_000)))
    assert got.time == pytest.approx(sent.time, abs=1e-9)         # through the stamp
    for f in fields(StateEstimate):
        if f.name != 'time':
            assert np.array_equal(getattr(got, f.name), getattr(sent, f.name)), f.name
