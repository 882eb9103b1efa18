import numpy as np
import pytest

from esc_common.vehicle import GRAVITY
from esc_plant_sim.offline import make_plant, run
from esc_plant_sim.sensors import SensorNoise, ToothEncoder, noise_profile, production_noise


def test_clean_sensors_equal_truth_with_roll_in_the_accelerometer():
    rec = run(make_plant('steady_state_circle'))
    s, t = rec.sensors, rec.truth
    assert np.array_equal(s['yaw_rate'], t['yaw_rate'])
    assert np.array_equal(s['wheel_speed'], t['wheel_speed'])
    assert np.array_equal(s['brake_pressure'], t['brake_pressure'])
    expected_ay = t['ay'] * np.cos(t['roll']) + GRAVITY * np.sin(t['roll'])
    assert np.allclose(s['ay'], expected_ay, rtol=0, atol=1e-12)
    assert np.abs(t['roll']).max() > 0.005            # the body does roll in the turn


def test_noise_is_seeded_and_bias_applied():
    noise = SensorNoise(std={'yaw_rate': 0.01, 'ay': 0.1}, bias={'ax': 0.2}, seed=7)
    a = run(make_plant('moderate_lane_change', noise=noise)).sensors
    b = run(make_plant('moderate_lane_change', noise=noise)).sensors
    c = run(make_plant('moderate_lane_change')).sensors
    assert np.array_equal(a['yaw_rate'], b['yaw_rate'])
    assert np.std(a['yaw_rate'] - c['yaw_rate']) == pytest.approx(0.01, rel=0.15)
    assert np.mean(a['ax'] - c['ax']) == pytest.approx(0.2)


def test_bad_noise_config_is_refused():
    with pytest.raises(ValueError, match="unknown channel 'yaw'"):
        SensorNoise(std={'yaw': 0.1})
    with pytest.raises(ValueError, match='std of ay = -1.0 is negative'):
        SensorNoise(std={'ay': -1.0})


def test_quantised_channels_are_whole_steps_and_offsets_have_their_sign():
    step = np.radians(0.1)
    noise = SensorNoise(bias={'steering_wheel_angle': np.radians(2.0)},
                        resolution={'steering_wheel_angle': step})
    s = run(make_plant('moderate_lane_change', noise=noise)).sensors
    t = run(make_plant('moderate_lane_change')).sensors
    steps = s['steering_wheel_angle'] / step
    assert np.allclose(steps, np.round(steps), rtol=0, atol=1e-9)
    error = s['steering_wheel_angle'] - t['steering_wheel_angle'] - np.radians(2.0)
    assert np.abs(error).max() <= 0.5 * step + 1e-12
    for sign in (1.0, -1.0):
        p = production_noise(sign)
        assert all(np.sign(b) == sign for b in p.bias.values())
        assert p.encoder_teeth == 48 and p.resolution['steering_wheel_angle'] == pytest.approx(step)


def test_tooth_encoder_averages_over_the_period_and_reads_a_stopped_wheel_as_falling():
    enc = ToothEncoder(48)
    assert np.array_equal(enc.measure(0.0, np.full(4, 60.0)), np.full(4, 60.0))
    for k in range(1, 10):                    # constant speed: the edges give it exactly
        got = enc.measure(0.02 * k, np.array([60.0, 30.0, -45.0, 60.0]))
    assert np.allclose(got, [60.0, 30.0, -45.0, 60.0], rtol=1e-9)
    ramp = ToothEncoder(48)                   # accelerating wheel: the period's mean speed
    ramp.measure(0.0, np.full(4, 50.0))
    got = ramp.measure(0.02, np.full(4, 52.0))
    assert np.all((got > 50.0) & (got < 52.0))
    stop = ToothEncoder(48)                   # a wheel that stops: no edges, falling reading
    stop.measure(0.0, np.full(4, 10.0))
    readings = [stop.measure(0.02 * k, np.zeros(4))[0] for k in range(1, 30)]
    assert readings[-1] < 0.5 and all(b <= a + 1e-12 for a, b in zip(readings, readings[1:], strict=False))


def test_encoder_wheel_speeds_follow_the_truth_in_a_run():
    s = run(make_plant('paper_high_mu_turn_brake', noise=SensorNoise(encoder_teeth=48))).sensors
    t = run(make_plant('paper_high_mu_turn_brake')).sensors
    moving = t['wheel_speed'] > 10.0
    error = np.abs(s['wheel_speed'] - t['wheel_speed'])[moving] / t['wheel_speed'][moving]
    assert 0.0 < error.max() < 0.05 and np.median(error) < 0.005


def test_bad_quantisation_and_encoder_are_refused():
    with pytest.raises(ValueError, match='resolution of ax = -0.1 is negative'):
        SensorNoise(resolution={'ax': -0.1})
    with pytest.raises(ValueError, match='encoder_teeth = -1 is negative'):
        SensorNoise(encoder_teeth=-1)
    with pytest.raises(ValueError, match="profile 'production' is not one of"):
        noise_profile('production')
