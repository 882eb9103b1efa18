"""Message conversions both ways: what a node decodes is what the core encoded."""
from builtin_interfaces.msg import Time
import numpy as np
import pytest

from esc_common.signals import BrakeTargets, MasterRelative
from esc_ros.conversions import brakes_from_msg, brakes_to_msg, stamp_from_ns, stamp_ns, step_stamp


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
