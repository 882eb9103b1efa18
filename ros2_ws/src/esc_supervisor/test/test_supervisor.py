"""Supervisor behaviour: desired states (eq. 22-23), the activation gates (on the
controller's output, on errors with hysteresis, none), the hydraulics' limit on the
one-step change of M_z, the safe output on invalid input, the ESC-off variant."""
from dataclasses import replace
import math

import numpy as np
import pytest

from esc_common import brush_tire
from esc_common.config import load_config
from esc_common.signals import BIT, Mode, Saturation, StateEstimate, StateStatus, TireEstimate
from esc_common.vehicle import load_vehicle
from esc_supervisor import desired_states as ds
from esc_supervisor.supervisor import Supervisor, SupervisorConfig, moment_capacity, moment_step

VEHICLE = load_vehicle('d_class_sedan')


def config(**changes):
    return load_config(SupervisorConfig, 'esc_supervisor', 'supervisor.yaml', 'supervisor', changes)


def state(**changes) -> StateEstimate:
    base = StateEstimate(
        step=0, time=0.0, status=StateStatus.OK, status_reason='', vx=20.0, vy=0.0, beta=0.0,
        beta_dot=0.0, yaw_rate=0.0, yaw_acceleration=0.0, ax=0.0, ay=0.0, steer_angle=0.0,
        fx=np.zeros(4), fy_front=0.0, fy_rear=0.0, fz=np.array([4500.0, 4500.0, 3000.0, 3000.0]),
        slip_ratio=np.zeros(4), slip_angle=np.zeros(4))
    return replace(base, **changes)


TIRES = TireEstimate(step=0, c_front=110000.0, c_rear=100000.0, mu=0.85, confidence=1.0,
                     excited=True)


def test_understeer_desired_states_follow_eq_22():
    front = ds.AxleState(force=7000.0, force_max=7200.0, c=110000.0, mu=0.85, fz=9000.0)
    rear = ds.AxleState(force=3000.0, force_max=5000.0, c=100000.0, mu=0.85, fz=6000.0)
    assert ds.saturation_case(front, rear, 0.9) is ds.Case.UNDERSTEER
    m, vx, r_d = 1530.0, 20.0, 0.3
    d = ds.desired(ds.Case.UNDERSTEER, np.array([r_d]), vx, 0.05, m, 1.11, 1.67,
                   front, rear, np.array([0.0]))
    f_rear = m * vx * r_d - 7200.0
    alpha_r, _ = brush_tire.slip_angle_for_force(f_rear, 100000.0, 0.85, 6000.0)
    assert d.beta[0] == pytest.approx(-alpha_r + 1.67 * r_d / vx)
    assert d.mz[0] == pytest.approx(-1.11 * 7200.0 + 1.67 * f_rear)


def test_oversteer_desired_states_follow_eq_23_and_clamp():
    front = ds.AxleState(force=3000.0, force_max=7000.0, c=110000.0, mu=0.85, fz=9000.0)
    rear = ds.AxleState(force=4900.0, force_max=5000.0, c=100000.0, mu=0.85, fz=6000.0)
    assert ds.saturation_case(front, rear, 0.9) is ds.Case.OVERSTEER
    m, vx, delta = 1530.0, 20.0, 0.04
    r_d = np.array([0.3, 0.9])           # the second asks more than the front can give
    d = ds.desired(ds.Case.OVERSTEER, r_d, vx, delta, m, 1.11, 1.67, front, rear,
                   np.zeros(2))
    f_front = m * vx * 0.3 - 5000.0
    alpha_f, _ = brush_tire.slip_angle_for_force(f_front, 110000.0, 0.85, 9000.0, 7000.0)
    assert d.beta[0] == pytest.approx(delta - alpha_f - 1.11 * 0.3 / vx)
    assert d.mz[0] == pytest.approx(-1.11 * f_front + 1.67 * 5000.0)
    assert d.clamped
    assert d.mz[1] == pytest.approx(-1.11 * 7000.0 + 1.67 * 5000.0)


def test_force_at_the_limit_is_not_clamped():
    """r_d on the eq. 21 limit asks the other axle for exactly its maximum: give or take
    rounding that is not a FORCE_LIMIT saturation (it used to flicker on +-9e-13 N)."""
    front = ds.AxleState(force=7000.0, force_max=7200.0, c=110000.0, mu=0.85, fz=9000.0)
    rear = ds.AxleState(force=3000.0, force_max=5000.0, c=100000.0, mu=0.85, fz=6000.0)
    m, vx = 1530.0, 20.0
    limit = (front.force_max + rear.force_max) / (m * vx)
    for r_d in (limit * (1.0 - 1e-15), limit, limit * (1.0 + 1e-15)):
        d = ds.desired(ds.Case.UNDERSTEER, np.array([r_d]), vx, 0.05, m, 1.11,
                       1.67, front, rear, np.array([0.0]))
        assert not d.clamped
    d = ds.desired(ds.Case.UNDERSTEER, np.array([1.01 * limit]), vx, 0.05, m,
                   1.11, 1.67, front, rear, np.array([0.0]))
    assert d.clamped


def test_neither_case_uses_the_reference_model():
    front = ds.AxleState(1000.0, 7000.0, 110000.0, 0.85, 9000.0)
    rear = ds.AxleState(1000.0, 5000.0, 100000.0, 0.85, 6000.0)
    assert ds.saturation_case(front, rear, 0.9) is ds.Case.NEITHER
    d = ds.desired(ds.Case.NEITHER, np.array([0.1]), 20.0, 0.01, 1530.0, 1.11, 1.67,
                   front, rear, np.array([-0.01]))
    assert d.beta[0] == -0.01 and d.mz[0] == 0.0


@pytest.mark.parametrize('bad, saturation, text', [
    (dict(vx=float('nan')), Saturation.INVALID_INPUT, 'non-finite'),
    (dict(status=StateStatus.INVALID, status_reason='non-finite sensor input: ay'),
     Saturation.INVALID_INPUT, 'sensor input: ay'),
    (dict(vx=0.2), Saturation.LOW_SPEED, 'below'),
    (dict(fz=np.array([np.nan, 4500.0, 3000.0, 3000.0])), Saturation.INVALID_INPUT, 'non-finite'),
])
def test_invalid_state_gives_zero_moment_with_reason(bad, saturation, text):
    sup = Supervisor(VEHICLE, config())
    out = sup.step(state(**bad), TIRES)
    assert out.mz == 0.0 and out.saturation == saturation and text in out.reason
    assert not sup.active


def test_tire_parameters_out_of_range_are_refused():
    sup = Supervisor(VEHICLE, config())
    out = sup.step(state(), replace(TIRES, mu=7.0))
    assert out.mz == 0.0 and out.saturation == Saturation.INVALID_INPUT and 'mu 7.000' in out.reason


def test_error_gate_has_hysteresis():
    cfg = config(gate='errors')
    sup = Supervisor(VEHICLE, cfg)
    calm = state()
    assert sup.step(calm, TIRES).mode == Mode.INACTIVE
    spinning = state(yaw_rate=0.5)                     # |r - r_d| = 0.5 > yaw_error_on
    out = sup.step(spinning, TIRES)
    assert sup.active and out.mode in (Mode.UNDERSTEER, Mode.OVERSTEER) and out.mz != 0.0
    between = state(yaw_rate=0.07)                     # between off (0.05) and on (0.1)
    for _ in range(50):
        sup.step(between, TIRES)
    assert sup.active                                  # not below the off threshold
    steps = int(math.ceil(cfg.hold_time / cfg.period))
    for k in range(steps):
        assert sup.active, k
        sup.step(calm, TIRES)
    assert not sup.active


def test_output_gate_acts_on_what_the_controller_asks():
    cfg = config(gate='output')
    sup = Supervisor(VEHICLE, cfg)
    assert sup.step(state(), TIRES).mz == 0.0 and not sup.active     # asks nothing
    out = sup.step(state(yaw_rate=0.5), TIRES)
    assert sup.active and abs(out.mz) >= cfg.gate_on * VEHICLE.yaw_inertia
    steps = int(math.ceil(cfg.hold_time / cfg.period))
    for k in range(steps):                       # asks less than gate_off: stops after hold_time
        assert sup.active, k
        sup.step(state(), TIRES)
    assert not sup.active


@pytest.mark.parametrize('gate', ['output', 'errors', 'none'])
def test_no_intervention_starts_on_a_held_hand_wheel_angle(gate):
    """A held (faulty) steering angle in a turn-in reads as oversteer: no gate starts on
    it, an intervention already running goes on."""
    held = BIT['steering_wheel_angle']
    sup = Supervisor(VEHICLE, config(gate=gate))
    out = sup.step(state(yaw_rate=0.5, sensor_faults=held), TIRES)
    assert out.mz == 0.0 and out.mode == Mode.INACTIVE and not sup.active
    assert 'hand-wheel angle held' in out.reason
    assert sup.step(state(yaw_rate=0.5, sensor_faults=BIT['ax']), TIRES).mz != 0.0
    assert sup.step(state(yaw_rate=0.5, sensor_faults=held), TIRES).mz != 0.0 and sup.active


def test_no_gate_is_the_mpc_as_computed():
    sup = Supervisor(VEHICLE, config(gate='none', rate_limited=False))
    out = sup.step(state(yaw_rate=0.02), TIRES)          # a small error: a small moment, at once
    assert sup.active and 0.0 < abs(out.mz) < config().gate_on * VEHICLE.yaw_inertia


@pytest.mark.parametrize('exponent, low, high', [(7.0, 100.0, 200.0), (8.0, 1000.0, 1100.0),
                                                 (9.0, 4200.0, 4350.0)])
def test_weight_exponent_sets_what_a_yaw_error_asks(exponent, low, high):
    """The documented design figure: straight at 22 m/s with a 0.1 rad/s yaw-rate error the
    first move asks 141 / 1063 / 4272 N m at 10^7 / 10^8 / 10^9 (10^7 stays below the
    gate, so it never acts on such an error)."""
    cfg = config(weight_exponent=exponent, gate='none', rate_limited=False)
    asked = abs(Supervisor(VEHICLE, cfg).step(state(vx=22.0, yaw_rate=0.1), TIRES).mz)
    assert low <= asked <= high
    assert (asked < config().gate_on * VEHICLE.yaw_inertia) == (exponent < 8.0)


def test_moment_step_follows_the_hydraulics():
    build, release = 200.0, 1500.0
    assert moment_step(0.0, 1000.0, build, release) == 200.0            # builds at most 200
    assert moment_step(-900.0, -2000.0, build, release) == -1100.0
    assert moment_step(1000.0, 100.0, build, release) == 100.0          # releases up to 1500
    assert moment_step(3000.0, 0.0, build, release) == 1500.0
    assert moment_step(3000.0, -3000.0, build, release) == 1500.0      # reversal: release first
    # 600 released in 0.4 of the period, 0.6 of the period left to build the other side
    assert moment_step(600.0, -3000.0, build, release) == pytest.approx(-120.0)
    assert moment_step(500.0, 500.0, build, release) == 500.0


def test_one_step_change_of_mz_is_what_the_hydraulics_realise():
    """After activation (whose first step may jump, like a pre-filled circuit) |Delta M_z|
    per step stays within the calibration's build and release rates, even at a reversal."""
    cfg = config()
    sup = Supervisor(VEHICLE, cfg)
    per_pa = VEHICLE.brake_gain_front * 0.5 * VEHICLE.track_front / VEHICLE.wheel_radius
    build = VEHICLE.brake_build_rate * cfg.period * per_pa
    release = VEHICLE.brake_release_rate * cfg.period * per_pa
    assert build == pytest.approx(214.6, abs=0.1)          # 150 bar/s on a front wheel
    out = [sup.step(state(yaw_rate=0.6), TIRES).mz]
    out += [sup.step(state(yaw_rate=0.6), TIRES).mz for _ in range(20)]
    out += [sup.step(state(yaw_rate=-0.6), TIRES).mz for _ in range(40)]
    steps = np.diff(out)
    assert out[0] != 0.0 and np.all(np.abs(steps) <= release + build + 1e-9)
    grows = np.abs(out[1:]) > np.abs(out[:-1])
    same_sign = np.sign(out[1:]) == np.sign(out[:-1])
    assert np.all(np.abs(steps[grows & same_sign]) <= build + 1e-9)
    assert np.sign(out[-1]) == -np.sign(out[0])            # it did reverse


def test_moment_is_saturated_at_the_brake_capacity_with_reason():
    """Both wheels of one side at the maximum pressure: 19.3 kN m on the sedan; a car with
    a hundredth of the pressure saturates at a hundredth of it."""
    assert moment_capacity(VEHICLE) == pytest.approx(
        VEHICLE.brake_max_pressure * 0.775 * (3e-4 + 1.5e-4) / 0.325)
    weak = replace(VEHICLE, brake_max_pressure=VEHICLE.brake_max_pressure / 100.0)
    sup = Supervisor(weak, config())
    out = sup.step(state(yaw_rate=0.8, beta=-0.2), TIRES)
    assert abs(out.mz) == pytest.approx(moment_capacity(weak))
    assert out.saturation == Saturation.MOMENT_LIMIT


def test_off_variant_never_intervenes():
    sup = Supervisor(VEHICLE, config(variant='off'))
    out = sup.step(state(yaw_rate=0.8, beta=-0.3), TIRES)
    assert out.mode == Mode.OFF and out.mz == 0.0
    sup.reconfigure(variant='proposed')
    assert sup.step(state(yaw_rate=0.8, beta=-0.3), TIRES).mz != 0.0


def test_bad_config_is_refused():
    from dataclasses import replace
    with pytest.raises(ValueError, match=r'yaw_error_off: 0.5 is not at most yaw_error_on \(0.1\)'):
        config(yaw_error_off=0.5)
    with pytest.raises(ValueError, match='off thresholds'):      # built without from_mapping
        Supervisor(VEHICLE, replace(config(), yaw_error_off=0.5))
    from esc_common.validation import ConfigError
    with pytest.raises(ConfigError, match="variant: 'fancy' is not one of"):
        config(variant='fancy')


def test_per_tire_linearisation_is_the_axle_curve_when_the_tires_are_alike():
    """Equal loads, no slip ratio: the per-tire eq. 18-19 sum is the axle curve's, so both
    variants ask the same moment; with load transfer and braking they differ."""
    alike = state(yaw_rate=0.5, beta=-0.08, slip_angle=np.array([0.05, 0.05, 0.06, 0.06]),
                  fy_front=6000.0, fy_rear=4500.0, fz=np.array([4500.0, 4500.0, 3000.0, 3000.0]))
    axle = Supervisor(VEHICLE, config(linearisation='axle')).step(alike, TIRES)
    tires = Supervisor(VEHICLE, config(linearisation='per_tire')).step(alike, TIRES)
    assert tires.mz == pytest.approx(axle.mz, rel=1e-3)
    braked = replace(alike, fz=np.array([2500.0, 6500.0, 1800.0, 4200.0]),
                     slip_ratio=np.array([0.0, -0.08, 0.0, 0.0]),
                     fx=np.array([0.0, -4000.0, 0.0, 0.0]))
    axle = Supervisor(VEHICLE, config(linearisation='axle')).step(braked, TIRES)
    tires = Supervisor(VEHICLE, config(linearisation='per_tire')).step(braked, TIRES)
    assert tires.mz != pytest.approx(axle.mz, rel=1e-3)
