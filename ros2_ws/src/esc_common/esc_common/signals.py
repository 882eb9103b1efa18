"""Data exchanged between the ESC blocks and with the plant (no ROS); most mirror an
esc_interfaces message.

The cores take and return these; the nodes convert them to and from messages. Every
one is built once, complete, by keyword (frozen, ``kw_only``): a later stage that changes
a field makes a new one with ``dataclasses.replace``.
"""
from dataclasses import dataclass, field
from enum import IntEnum, IntFlag

import numpy as np


@dataclass(frozen=True, kw_only=True)
class SensorSample:
    """SensorData: one 50 Hz sample of the production sensor set (SI)."""

    step: int
    time: float
    steering_wheel_angle: float
    wheel_speed: np.ndarray
    engine_torque: float
    master_cylinder_pressure: float
    brake_pressure: np.ndarray
    ax: float
    ay: float
    yaw_rate: float


SCALARS = ('steering_wheel_angle', 'engine_torque', 'master_cylinder_pressure', 'ax', 'ay',
           'yaw_rate')
#: every sensor signal the estimator monitors; its index is its bit in
#: StateEstimate.sensor_faults (VehicleState.sensor_faults)
SIGNALS = SCALARS + tuple(f'wheel_speed[{i}]' for i in range(4)) \
    + tuple(f'brake_pressure[{i}]' for i in range(4))
BIT = {name: 1 << i for i, name in enumerate(SIGNALS)}


class StateStatus(IntEnum):
    OK = 0
    DEGRADED = 1
    INVALID = 2


class Degraded(IntFlag):
    """Why a state is DEGRADED (VehicleState.degraded_causes)."""

    SENSOR = 1          # a sensor channel is substituted or held (sensor_faults)
    LOW_SPEED = 2       # v_x below the estimator's min_speed
    CONVERGING = 4      # the lateral observer has not converged since a (re)start
    REINITIALISED = 8   # a state left its bounds in this step and was re-initialised


#: sensor signals the lateral state (v_y, slip angles, axle forces) is built from: the
#: accelerometer and gyro, the steering, and the wheel pressures (F_x enters the axle
#: forces through the yaw balance; their substitute ignores the ESC's own pressure)
LATERAL_SIGNALS = BIT['ay'] | BIT['yaw_rate'] | BIT['steering_wheel_angle'] | sum(
    BIT[f'brake_pressure[{i}]'] for i in range(4))


@dataclass(frozen=True, kw_only=True)
class StateEstimate:
    """VehicleState: estimated vehicle state (SI, ISO 8855, wheels FL FR RL RR)."""

    step: int
    time: float
    status: StateStatus
    status_reason: str
    vx: float
    vy: float
    beta: float
    beta_dot: float
    yaw_rate: float
    yaw_acceleration: float
    ax: float
    ay: float
    steer_angle: float
    fx: np.ndarray
    fy_front: float
    fy_rear: float
    fz: np.ndarray
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    sensor_faults: int = 0                 # bit mask of sensor signals not believed
    sensor_faults_latched: int = 0         # bit mask of signals latched faulty
    sensor_faults_cross_check: int = 0     # of sensor_faults: flagged by a qualified cross-check
    degraded_causes: int = 0               # Degraded flags (0 when OK)
    master_cylinder_pressure: float = 0.0  # Pa, believed driver demand
    brake_pressure: np.ndarray = field(default_factory=lambda: np.zeros(4))  # Pa, believed


@dataclass(frozen=True, kw_only=True)
class TireEstimate:
    """TireParameters: axle cornering stiffness and road friction, with what the
    identifier knows of each (variance, excitation 0..1, held: this step's data did not
    update it, clamped: at a bound, or mu raised to what the forces prove)."""

    step: int
    c_front: float
    c_rear: float
    mu: float
    confidence: float
    excited: bool
    c_front_variance: float = 0.0     # N^2/rad^2 (0: not reported, the prior)
    c_rear_variance: float = 0.0
    mu_variance: float = 0.0
    excitation_front: float = 0.0
    excitation_rear: float = 0.0
    c_front_held: bool = True
    c_rear_held: bool = True
    mu_held: bool = True
    c_front_clamped: bool = False
    c_rear_clamped: bool = False
    mu_clamped: bool = False
    slip_offset: float = 0.0          # rad, learnt offset of delta - L r / v_x


class Mode(IntEnum):
    OFF = 0
    INACTIVE = 1
    UNDERSTEER = 2
    OVERSTEER = 3


class Saturation(IntEnum):
    NONE = 0
    MOMENT_LIMIT = 1
    FORCE_LIMIT = 2
    INVALID_INPUT = 3
    LOW_SPEED = 4


@dataclass(frozen=True, kw_only=True)
class YawMoment:
    """YawMomentCommand plus the supervisor's debug values."""

    step: int
    mz: float
    mz_desired: float
    yaw_rate_desired: float
    beta_desired: float
    mode: Mode
    saturation: Saturation
    reason: str = ''
    fy_front_max: float = 0.0
    fy_rear_max: float = 0.0
    c_front0: float = 0.0
    c_rear0: float = 0.0
    fy_front0: float = 0.0
    fy_rear0: float = 0.0
    tau: float = 0.0


@dataclass(frozen=True, kw_only=True)
class BrakeTargets:
    """BrakeCommand: wheel pressure targets (Pa), driver + ESC after slip limiting."""

    step: int
    pressure: np.ndarray
    esc_pressure: np.ndarray
    driver_pressure: float
    slip_limited: np.ndarray = field(default_factory=lambda: np.zeros(4, dtype=bool))
    safe_state: bool = False        # no usable input: no ESC, the plant applies the driver's
    reason: str = ''                # why the safe state
    master_relative: bool = False   # the hydraulics apply pressure + (true master-cylinder -
                                    # driver_pressure): conventional hydraulics, or a flagged
                                    # master-cylinder sensor (driver_pressure an estimate)
    allocation_saturated: bool = False  # the wheels could not deliver |M_z| (eq. 34-37)

    @property
    def esc_active(self) -> bool:
        return bool(np.any(self.esc_pressure > 0.0))

    def hydraulics_target(self) -> 'np.ndarray | MasterRelative | None':
        """What the plant's hydraulics get from this command: nothing in the safe state
        (the driver's master-cylinder pressure), pressures relative to the true master
        cylinder (conventional hydraulics, or a flagged reading), else the pressures."""
        if self.safe_state:
            return None
        if self.master_relative:
            return MasterRelative(pressure=self.pressure, assumed_master=self.driver_pressure)
        return self.pressure


def prior_tires(c_front: float, c_rear: float, mu: float) -> TireEstimate:
    """The tire parameters before any identification (step -1): the calibration's (esc.yaml) priors.
    The C, mu and confidence of TireIdentifier's initial estimate, so a node that has not
    heard from the identifier yet uses exactly what the offline pipeline uses."""
    return TireEstimate(step=-1, c_front=c_front, c_rear=c_rear, mu=mu, confidence=0.0,
                        excited=False)


@dataclass(frozen=True, kw_only=True)
class TruthSample:
    """Ground truth at the instant of the sensor sample (SI, ISO 8855)."""

    step: int
    time: float
    vx: float
    vy: float
    beta: float
    yaw_rate: float
    yaw_acceleration: float
    ax: float
    ay: float
    roll: float
    roll_rate: float
    steering_wheel_angle: float
    steer_angle: float
    wheel_speed: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fz: np.ndarray
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    mu: np.ndarray
    cornering_stiffness: np.ndarray   # N/rad, front and rear axle at the current loads
    brake_pressure: np.ndarray
    mz_tires: float
    engine_torque: float
    master_cylinder_pressure: float
    x: float
    y: float
    yaw: float
    lateral_displacement: float
    distance: float


@dataclass(frozen=True, kw_only=True)
class MasterRelative:
    """Brake targets relative to the master cylinder (conventional hydraulics, or a flagged
    master-cylinder sensor on a brake-by-wire car): the hydraulics apply ``pressure + (true
    master-cylinder pressure - assumed_master)``, so the driver's braking reaches the wheels
    whatever the ESC assumed (the pump builds on top of the master cylinder)."""

    pressure: np.ndarray
    assumed_master: float
