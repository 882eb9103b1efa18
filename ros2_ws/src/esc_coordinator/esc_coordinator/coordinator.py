"""The coordinator (paper Sec. VI): M_z -> minimum brake forces -> wheel pressures.

Per step: the driver-only slip of each wheel (from the master-cylinder pressure), the
optimal allocation of M_z (allocation.py, eq. 34-37), pressures by eq. 38 added on top of
the driver's with the ESC's share built and released at the hydraulic unit's rates (the
driver's pressure passes as the master cylinder gives it), the unit's pressure limit, then
slip limiting, which releases at the unit's release rate (all from the ESC calibration's
``brakes`` section, so no configured rate overrides the slip limiter). The output is never NaN,
never negative and never above the maximum pressure. On invalid input it is the safe
state: no ESC pressure, ``safe_state`` set with the reason, and the driver's pressure as
the targets (the plant's passive hydraulics apply the true master-cylinder pressure in
that state, so a faulty pressure reading cannot change the driver's braking). The
driver's and the measured pressures are the estimator's believed values.

With conventional hydraulics (the calibration's ``brakes.hydraulics``) every command is
relative to the true master-cylinder pressure (``master_relative``): the plant applies the
targets plus the difference between the true pressure and the reading they include, as a
unit whose valves and pump act on what the driver's pedal makes does. The master cylinder's
reading then shapes only the ESC's own share and the slip limiter, never the driver's
braking. With ``by_wire`` the targets are absolute unless the estimator flagged the sensor.
"""
from dataclasses import dataclass
import math

import numpy as np

from esc_common.config import spec
from esc_common.signals import BIT, BrakeTargets, StateEstimate, StateStatus, TireEstimate, YawMoment
from esc_common.vehicle import VehicleParams
from esc_common.vehicle_geometry import moment_arms, positions
from esc_coordinator.allocation import WheelModel, allocate, driver_slips, wheel_model
from esc_coordinator.pressure_maths import esc_pressures, finite_total, rate_limited
from esc_coordinator.slip_limiter import SlipLimiter


@dataclass(frozen=True)
class CoordinatorConfig:
    period: float = spec('control period, s', 0.001, 1.0)
    slip_limit: float = spec('largest braking slip the allocation may ask for', 0.01, 1.0)
    abs_slip_threshold: float = spec('slip beyond which the slip limiter releases', 0.01, 1.0)
    abs_recovery_rate: float = spec('slip limiter cap recovery, Pa/s', 0.0, 1e10)
    min_moment: float = spec('|M_z| below which no ESC pressure is built, N m', 0.0, 1e5)


class Coordinator:
    def __init__(self, vehicle: VehicleParams, config: CoordinatorConfig) -> None:
        self.v = vehicle
        self.cfg = config
        self.x, self.y = positions(vehicle)
        self.kb = np.array(vehicle.brake_gains)
        # the hydraulic unit's limits, from the ESC's calibration: the highest pressure, and
        # per period the largest build and release (the slip limiter releases at the latter)
        self.max_pressure = vehicle.brake_max_pressure
        self.build_step = vehicle.brake_build_rate * config.period
        self.release_step = vehicle.brake_release_rate * config.period
        self.limiter = SlipLimiter(config.abs_slip_threshold, vehicle.brake_release_rate,
                                   config.abs_recovery_rate, self.max_pressure, config.period)
        self.previous_esc: np.ndarray | None = None     # the ESC share sent last step
        self.last_allocation = None

    def master_relative(self, s: StateEstimate) -> bool:
        """Whether the targets are relative to the true master-cylinder pressure: always with
        conventional hydraulics (the driver's pressure reaches the wheels through the
        master cylinder whatever its sensor reads; the unit's valves and pump act on top of
        it), with brake-by-wire only while the sensor is flagged (its reading an estimate)."""
        return self.v.brake_hydraulics == 'conventional' \
            or bool(s.sensor_faults & BIT['master_cylinder_pressure'])

    def reset(self) -> None:
        self.limiter.reset()
        self.previous_esc = None

    def wheel_model(self, s: StateEstimate, t: TireEstimate, driver: float) -> WheelModel:
        a, b = moment_arms(s.steer_angle, self.x, self.y)
        c_alpha = np.array([t.c_front, t.c_front, t.c_rear, t.c_rear]) * 0.5
        tan_alpha = np.tan(s.slip_angle)
        c_x = self.v.longitudinal_stiffness
        kappa0 = driver_slips(self.kb, driver, self.v.wheel_radius, tan_alpha, c_x, c_alpha, t.mu,
                              s.fz, self.cfg.slip_limit)
        return wheel_model(a, b, tan_alpha, s.fz.copy(), c_alpha, c_x, t.mu, kappa0)

    @staticmethod
    def _invalid_input(command: YawMoment, s: StateEstimate, t: TireEstimate, driver: float,
                       measured: np.ndarray) -> str:
        """Why the inputs cannot be acted on ('' if they can)."""
        if not math.isfinite(driver):
            return f'driver pressure {driver} not finite'
        if s.status == StateStatus.INVALID:
            return f'vehicle state invalid: {s.status_reason}'
        if finite_total(command.mz + t.mu + t.c_front + t.c_rear + s.steer_angle, s.fz,
                        s.slip_angle, s.slip_ratio, np.asarray(measured, dtype=float)):
            return ''
        inputs = {'M_z': command.mz, 'mu': t.mu, 'C_f': t.c_front, 'C_r': t.c_rear,
                  'steer_angle': s.steer_angle}
        inputs.update({f'{name}[{i}]': x for name, xs in (
            ('fz', s.fz), ('slip_angle', s.slip_angle), ('slip_ratio', s.slip_ratio),
            ('brake_pressure', measured)) for i, x in enumerate(xs)})
        bad = [k for k, x in inputs.items() if not math.isfinite(x)]
        return f'non-finite input: {", ".join(bad)}' if bad else ''

    def step(self, command: YawMoment, s: StateEstimate, t: TireEstimate, driver: float,
             measured: np.ndarray) -> BrakeTargets:
        cfg = self.cfg
        reason = self._invalid_input(command, s, t, driver, measured)
        driver = min(max(float(driver), 0.0), self.max_pressure) if math.isfinite(driver) else 0.0
        base = np.full(4, driver)
        if reason:
            self.reset()
            return BrakeTargets(step=command.step, pressure=base, esc_pressure=np.zeros(4),
                                driver_pressure=driver, safe_state=True, reason=reason)
        esc = np.zeros(4)
        saturated = False
        if abs(command.mz) >= cfg.min_moment:
            model = self.wheel_model(s, t, driver)
            result = allocate(model, command.mz, cfg.slip_limit)
            self.last_allocation = result
            saturated = bool(result.saturated)
            used = np.array([i in result.wheels for i in range(4)])
            esc = esc_pressures(result.fx, used, self.v.wheel_radius, self.kb, driver)
        if self.previous_esc is not None:
            # the hydraulic unit builds and releases the ESC's share at its rates; the
            # driver's pressure reaches the wheels as the master cylinder gives it
            esc = rate_limited(esc, self.previous_esc, self.release_step, self.build_step)
        self.previous_esc = esc.copy()
        target = np.clip(base + esc, 0.0, self.max_pressure)
        target, limited = self.limiter.apply(target, s.slip_ratio, np.asarray(measured, float))
        return BrakeTargets(step=command.step, pressure=target, esc_pressure=esc,
                            driver_pressure=driver, slip_limited=limited,
                            master_relative=self.master_relative(s),
                            allocation_saturated=saturated)
