"""Coordinator (paper Sec. VI): wheel choice against a brute-force search, the moment the
plant really gets, saturation without oscillation, output always valid, slip limiting."""
from dataclasses import replace

import numpy as np
import pytest

from esc_common import brush_tire
from esc_common.config import load_config
from esc_common.signals import (
    BIT,
    MasterRelative,
    Mode,
    Saturation,
    StateEstimate,
    StateStatus,
    TireEstimate,
    YawMoment,
)
from esc_common.vehicle import load_vehicle
from esc_common.vehicle_geometry import moment_arms, positions
from esc_coordinator.allocation import allocate, wheel_model
from esc_coordinator.coordinator import Coordinator, CoordinatorConfig
from esc_plant_sim import vehicle_dynamics as vd
from esc_plant_sim.offline import make_plant

VEHICLE = load_vehicle('d_class_sedan')
CFG = load_config(CoordinatorConfig, 'esc_coordinator', 'coordinator.yaml', 'coordinator')
TIRES = TireEstimate(step=0, c_front=VEHICLE.cornering_stiffness_front,
                     c_rear=VEHICLE.cornering_stiffness_rear, mu=0.85, confidence=1.0, excited=True)


def command(mz: float, step: int = 0) -> YawMoment:
    return YawMoment(step=step, mz=mz, mz_desired=0.0, yaw_rate_desired=0.0, beta_desired=0.0,
                     mode=Mode.OVERSTEER, saturation=Saturation.NONE)


def turning_state(alpha=(0.04, 0.04, 0.03, 0.03), delta=0.05, fz=(3000, 6000, 2000, 4000)):
    return StateEstimate(
        step=0, time=0.0, status=StateStatus.OK, status_reason='', vx=20.0, vy=0.0, beta=0.0,
        beta_dot=0.0, yaw_rate=0.3, yaw_acceleration=0.0, ax=0.0, ay=6.0, steer_angle=delta,
        fx=np.zeros(4), fy_front=0.0, fy_rear=0.0, fz=np.array(fz, float), slip_ratio=np.zeros(4),
        slip_angle=np.array(alpha))


def random_model(rng):
    x, y = positions(VEHICLE)
    delta = rng.uniform(-0.1, 0.1)
    a, b = moment_arms(delta, x, y)
    alpha = rng.uniform(-0.08, 0.08, 4)
    fz = rng.uniform(1500, 7000, 4)
    c_alpha = np.array([55000.0, 55000.0, 50000.0, 50000.0])
    return wheel_model(a, b, np.tan(alpha), fz, c_alpha, VEHICLE.longitudinal_stiffness,
                       rng.uniform(0.3, 1.0), np.zeros(4))


def brute_force(model, mz, slip_limit):
    """Smallest |dF_x| of any single wheel and slip reaching mz (None if none can)."""
    best = None
    grid = np.linspace(0.0, -slip_limit, 20001)
    for i in range(4):
        fx, fy = brush_tire.forces_array(grid, model.tan_alpha[i], model.c_x, model.c_alpha[i],
                                         model.mu, model.fz[i])
        moment = model.a[i] * (fx - model.fx0[i]) + model.b[i] * (fy - model.fy0[i])
        reach = np.nonzero(np.sign(mz) * moment >= abs(mz))[0]
        if reach.size:
            cost = abs(fx[reach[0]] - model.fx0[i])
            if best is None or cost < best[1]:
                best = (i, cost)
    return best


@pytest.mark.parametrize('seed', range(30))
def test_wheel_choice_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    model = random_model(rng)
    mz = rng.choice([-1.0, 1.0]) * rng.uniform(100.0, 1500.0)
    expected = brute_force(model, mz, CFG.slip_limit)
    result = allocate(model, mz, CFG.slip_limit)
    if expected is None:
        assert result.saturated or len(result.wheels) > 1
        return
    wheel, cost = expected
    assert result.wheels == [wheel]
    assert abs(result.fx[wheel] - model.fx0[wheel]) == pytest.approx(cost, rel=0.01, abs=2.0)
    assert result.moment == pytest.approx(mz, rel=1e-3)


def _settled_yaw_moment(plant, pressures):
    """Plant yaw moment of its tire forces once the wheels settled under ``pressures``,
    with the body motion held (the plant's own MF forces and force balance)."""
    x = plant.state.copy()
    body = x.copy()
    x[vd.PRESSURE:vd.PRESSURE + 4] = pressures
    m, road = plant.model, plant.scenario.road
    aux = np.zeros(vd.N_AUX)
    delta = plant._steer(plant._driver_command().steering_wheel_angle)
    for _ in range(600):                               # 0.6 s at 1 kHz
        vd.advance(x, m.params, m.lateral, m.longitudinal, delta, delta, 0.0, pressures,
                   road.start, road.left, road.right, 0.001, 1, aux)
        wheels = x[vd.OMEGA:vd.TAN_ALPHA + 4].copy()
        x[:] = body
        x[vd.PRESSURE:vd.PRESSURE + 4] = pressures
        x[vd.OMEGA:vd.TAN_ALPHA + 4] = wheels
    dx, mu = np.zeros(vd.N_STATE), np.zeros(4)
    vd.evaluate(x, m.params, m.lateral, m.longitudinal, delta, 0.0, road.start, road.left,
                road.right, dx, aux, mu)
    return aux[vd.A_MZ]


@pytest.mark.parametrize('request_mz', [-1500.0, -600.0, 600.0, 1500.0])
def test_delivered_moment_matches_the_plant_force_balance(request_mz):
    """The coordinator works on its brush model; the plant's Magic Formula tires and
    force balance must still deliver the request within 5 % when it is feasible."""
    plant = make_plant('steady_state_circle', overrides={'initial_speed_kmh': 80.0})
    for _ in range(400):                               # settle on the circle (8 s)
        plant.sample()
        plant.advance()
    sensor, truth = plant.sample()
    state = turning_state(alpha=tuple(truth.slip_angle), delta=truth.steer_angle,
                          fz=tuple(truth.fz))
    state = replace(state, slip_ratio=truth.slip_ratio.copy(), fx=truth.fx.copy())
    tires = replace(TIRES, c_front=2 * 60500.0, c_rear=2 * 52400.0, mu=0.85)
    coordinator = Coordinator(replace(VEHICLE, brake_build_rate=1e12, brake_release_rate=1e12), CFG)
    out = coordinator.step(command(request_mz), state, tires, 0.0, np.zeros(4))
    assert not coordinator.last_allocation.saturated
    baseline = _settled_yaw_moment(plant, np.zeros(4))
    delivered = _settled_yaw_moment(plant, out.pressure) - baseline
    assert delivered == pytest.approx(request_mz, rel=0.05)


def test_saturates_without_oscillation():
    coordinator = Coordinator(VEHICLE, CFG)
    state = turning_state()
    targets = [coordinator.step(command(60000.0, k), state, TIRES, 0.0, np.zeros(4))
               for k in range(40)]
    outputs = [t.pressure for t in targets]
    assert coordinator.last_allocation.saturated
    assert all(t.allocation_saturated for t in targets)          # and BrakeCommand says so
    small = coordinator.step(command(500.0, 40), state, TIRES, 0.0, np.zeros(4))
    assert not small.allocation_saturated
    final = outputs[-1]
    for p in outputs[-15:]:
        assert np.array_equal(p, final)
    for a, b in zip(outputs, outputs[1:], strict=False):
        assert np.all(b >= a - 1e-9)                   # builds up monotonically, no chatter
    assert np.count_nonzero(final) == 2                # both wheels of one side


def test_output_is_never_nan_negative_or_over_the_limit():
    rng = np.random.default_rng(3)
    coordinator = Coordinator(VEHICLE, CFG)
    specials = [np.nan, np.inf, -np.inf, -1e9, 1e9, 0.0]
    for k in range(300):
        state = turning_state(alpha=tuple(rng.uniform(-0.5, 0.5, 4)),
                              delta=float(rng.uniform(-0.5, 0.5)),
                              fz=tuple(rng.uniform(-100, 9000, 4)))
        state = replace(state, slip_ratio=rng.uniform(-1.0, 0.2, 4))
        mz = float(rng.choice(specials)) if k % 7 == 0 else float(rng.uniform(-2e4, 2e4))
        driver = float(rng.choice(specials)) if k % 11 == 0 else float(rng.uniform(0, 2e7))
        tires = replace(TIRES, mu=float(rng.uniform(0.05, 1.5)))
        out = coordinator.step(command(mz, k), state, tires, driver, rng.uniform(0, 2e7, 4))
        assert np.all(np.isfinite(out.pressure))
        assert np.all(out.pressure >= 0.0) and np.all(out.pressure <= VEHICLE.brake_max_pressure)


def test_limits_are_the_calibrations_hydraulics():
    """The pressure limit and the build / release rates are the ESC calibration's: the
    ESC's share builds and releases at them, the driver's pressure passes as the master
    cylinder gives it, and the slip limiter releases at the release rate, which no
    build-rate limit overrides (it used to: 100 bar, the limiter asking 70, 94 bar sent)."""
    coordinator = Coordinator(VEHICLE, CFG)
    build = VEHICLE.brake_build_rate * CFG.period
    release = VEHICLE.brake_release_rate * CFG.period
    rolling = turning_state()
    driver = 100e5
    out = coordinator.step(command(0.0), rolling, TIRES, driver, np.full(4, driver))
    assert np.all(out.pressure == driver)
    locking = replace(rolling, slip_ratio=np.array([-0.3, 0.0, 0.0, 0.0]))
    out = coordinator.step(command(0.0, 1), locking, TIRES, driver, np.full(4, driver))
    assert out.slip_limited[0] and out.pressure[0] == pytest.approx(driver - release)
    assert np.all(out.pressure[1:] == driver)
    out = coordinator.step(command(0.0, 2), rolling, TIRES, 150e5, np.full(4, driver))
    assert np.all(out.pressure[1:] == 150e5)                 # the driver's step passes at once
    shares = [coordinator.step(command(-4000.0, k), rolling, TIRES, 0.0, np.zeros(4)).esc_pressure
              for k in range(3, 40)]
    growth = np.diff(np.array(shares), axis=0)
    assert np.max(shares) > 0.0 and np.all(growth <= build + 1e-6)
    out = coordinator.step(command(0.0, 40), rolling, TIRES, 1e9, np.full(4, 2e7))
    assert np.all(out.pressure <= VEHICLE.brake_max_pressure)
    assert out.pressure[1] == VEHICLE.brake_max_pressure


def test_invalid_input_gives_the_drivers_pressure():
    coordinator = Coordinator(VEHICLE, CFG)
    state = replace(turning_state(), status=StateStatus.INVALID)
    out = coordinator.step(command(2000.0), state, TIRES, 3e6, np.zeros(4))
    assert np.array_equal(out.pressure, np.full(4, 3e6)) and not out.esc_active
    out = coordinator.step(command(float('nan')), turning_state(), TIRES, 3e6, np.zeros(4))
    assert np.array_equal(out.pressure, np.full(4, 3e6))


@pytest.mark.parametrize(('hydraulics', 'flagged', 'relative'), [
    ('conventional', False, True), ('conventional', True, True),
    ('by_wire', False, False), ('by_wire', True, True)])
def test_commands_are_relative_to_the_master_cylinder_where_the_hydraulics_are(
        hydraulics, flagged, relative):
    """Conventional hydraulics: every command is relative to the true master-cylinder
    pressure, so a wrong reading cannot change what the driver's pedal applies (the plant
    adds the difference); brake-by-wire: only while the estimator flags the sensor."""
    coordinator = Coordinator(replace(VEHICLE, brake_hydraulics=hydraulics), CFG)
    faults = BIT['master_cylinder_pressure'] if flagged else 0
    state = replace(turning_state(), sensor_faults=faults)
    out = coordinator.step(command(2000.0), state, TIRES, 3e6, np.zeros(4))
    assert out.master_relative is relative
    applied = out.hydraulics_target()
    if relative:                      # the plant adds (true master - the 30 bar assumed)
        assert isinstance(applied, MasterRelative) and applied.assumed_master == 3e6
        assert np.array_equal(applied.pressure, out.pressure)
    else:
        assert np.array_equal(applied, out.pressure)
