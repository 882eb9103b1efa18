"""Every conversion between the cores' data (esc_common.signals) and esc_interfaces
messages, both directions, and of stamps (sim time of a step, seconds, nanoseconds).

Imports message classes only (no rclpy), so bag tools and the offline bag writer use the
same code as the nodes.
"""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
import numpy as np

from esc_common.signals import (
    BrakeTargets,
    Mode,
    Saturation,
    SensorSample,
    StateEstimate,
    StateStatus,
    TireEstimate,
    TruthSample,
    YawMoment,
)
from esc_interfaces.msg import (
    BrakeCommand,
    PlantTruth,
    SensorData,
    SupervisorDebug,
    TireParameters,
    VehicleState,
    YawMomentCommand,
)

NS_PER_S = 1_000_000_000


def stamp_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_from_ns(ns: int) -> Time:
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def step_stamp(step: int, period_ns: int) -> Time:
    """Sim time of control step ``step`` (exact integer arithmetic, no float drift)."""
    return stamp_from_ns(step * period_ns)


def sensor_message(s: SensorSample, period_ns: int) -> SensorData:
    """The stamp is the sample's sim time; ``step`` its counter (a counter fault changes
    only the counter)."""
    msg = SensorData()
    msg.header.stamp = step_stamp(round(s.time * NS_PER_S / period_ns), period_ns)
    msg.header.frame_id = 'base_link'
    msg.version = SensorData.VERSION
    msg.step = int(s.step)
    msg.steering_wheel_angle = s.steering_wheel_angle
    msg.wheel_speed = s.wheel_speed
    msg.engine_torque = s.engine_torque
    msg.master_cylinder_pressure = s.master_cylinder_pressure
    msg.brake_pressure = s.brake_pressure
    msg.ax = s.ax
    msg.ay = s.ay
    msg.yaw_rate = s.yaw_rate
    return msg


_TRUTH_FIELDS = ('vx', 'vy', 'beta', 'yaw_rate', 'yaw_acceleration', 'ax', 'ay', 'roll',
                 'roll_rate', 'steering_wheel_angle', 'steer_angle', 'wheel_speed', 'fx', 'fy',
                 'fz', 'slip_ratio', 'slip_angle', 'mu', 'cornering_stiffness', 'brake_pressure',
                 'mz_tires', 'engine_torque', 'master_cylinder_pressure', 'x', 'y', 'yaw',
                 'lateral_displacement', 'distance')


def truth_message(t: TruthSample, period_ns: int) -> PlantTruth:
    msg = PlantTruth()
    msg.header.stamp = step_stamp(int(t.step), period_ns)
    msg.header.frame_id = 'map'
    msg.version = PlantTruth.VERSION
    msg.step = int(t.step)
    for name in _TRUTH_FIELDS:
        setattr(msg, name, getattr(t, name))
    return msg


def pose_message(t: TruthSample, period_ns: int) -> PoseStamped:
    """The car's true pose in 'map' (x, y of the C.G. on the ground plane, orientation
    from heading psi and roll phi, ISO 8855: q = q_z(psi) q_x(phi)), stamped as the truth."""
    msg = PoseStamped()
    msg.header.stamp = step_stamp(int(t.step), period_ns)
    msg.header.frame_id = 'map'
    msg.pose.position.x, msg.pose.position.y = float(t.x), float(t.y)
    cy, sy = math.cos(0.5 * t.yaw), math.sin(0.5 * t.yaw)
    cr, sr = math.cos(0.5 * t.roll), math.sin(0.5 * t.roll)
    q = msg.pose.orientation
    q.w, q.x, q.y, q.z = cy * cr, cy * sr, sy * sr, sy * cr
    return msg


def sensors_from_msg(msg: SensorData) -> SensorSample:
    return SensorSample(
        step=int(msg.step), time=stamp_seconds(msg.header.stamp),
        steering_wheel_angle=msg.steering_wheel_angle,
        wheel_speed=np.array(msg.wheel_speed, dtype=float), engine_torque=msg.engine_torque,
        master_cylinder_pressure=msg.master_cylinder_pressure,
        brake_pressure=np.array(msg.brake_pressure, dtype=float), ax=msg.ax, ay=msg.ay,
        yaw_rate=msg.yaw_rate)


def state_to_msg(s: StateEstimate, stamp: Time) -> VehicleState:
    msg = VehicleState(version=VehicleState.VERSION, step=int(s.step), status=int(s.status),
                       status_reason=s.status_reason, sensor_faults=int(s.sensor_faults),
                       sensor_faults_latched=int(s.sensor_faults_latched),
                       sensor_faults_cross_check=int(s.sensor_faults_cross_check),
                       degraded_causes=int(s.degraded_causes),
                       master_cylinder_pressure=float(s.master_cylinder_pressure))
    msg.header.stamp = stamp
    msg.header.frame_id = 'base_link'
    for name in ('vx', 'vy', 'beta', 'beta_dot', 'ax', 'ay', 'fy_front', 'fy_rear'):
        setattr(msg, name, float(getattr(s, name)))
    msg.yaw_rate = float(s.yaw_rate)
    msg.yaw_acceleration = float(s.yaw_acceleration)
    msg.steer_angle = float(s.steer_angle)
    msg.fx, msg.fz = s.fx, s.fz
    msg.slip_ratio, msg.slip_angle = s.slip_ratio, s.slip_angle
    msg.brake_pressure = np.asarray(s.brake_pressure, dtype=float)
    return msg


def state_from_msg(msg: VehicleState) -> StateEstimate:
    return StateEstimate(
        step=int(msg.step), time=stamp_seconds(msg.header.stamp), status=StateStatus(msg.status),
        status_reason=msg.status_reason, vx=msg.vx, vy=msg.vy, beta=msg.beta,
        beta_dot=msg.beta_dot, yaw_rate=msg.yaw_rate, yaw_acceleration=msg.yaw_acceleration,
        ax=msg.ax, ay=msg.ay, steer_angle=msg.steer_angle, fx=np.array(msg.fx, dtype=float),
        fy_front=msg.fy_front, fy_rear=msg.fy_rear, fz=np.array(msg.fz, dtype=float),
        slip_ratio=np.array(msg.slip_ratio, dtype=float),
        slip_angle=np.array(msg.slip_angle, dtype=float), sensor_faults=int(msg.sensor_faults),
        sensor_faults_latched=int(msg.sensor_faults_latched),
        sensor_faults_cross_check=int(msg.sensor_faults_cross_check),
        degraded_causes=int(msg.degraded_causes),
        master_cylinder_pressure=msg.master_cylinder_pressure,
        brake_pressure=np.array(msg.brake_pressure, dtype=float))


_TIRE_FLOATS = ('c_front', 'c_rear', 'mu', 'confidence', 'c_front_variance', 'c_rear_variance',
                'mu_variance', 'excitation_front', 'excitation_rear', 'slip_offset')
_TIRE_FLAGS = ('excited', 'c_front_held', 'c_rear_held', 'mu_held', 'c_front_clamped',
               'c_rear_clamped', 'mu_clamped')


def tires_to_msg(t: TireEstimate, stamp: Time) -> TireParameters:
    msg = TireParameters(version=TireParameters.VERSION, step=int(t.step),
                         **{n: float(getattr(t, n)) for n in _TIRE_FLOATS},
                         **{n: bool(getattr(t, n)) for n in _TIRE_FLAGS})
    msg.header.stamp = stamp
    return msg


def tires_from_msg(msg: TireParameters) -> TireEstimate:
    return TireEstimate(step=int(msg.step), **{n: getattr(msg, n) for n in _TIRE_FLOATS},
                        **{n: bool(getattr(msg, n)) for n in _TIRE_FLAGS})


def command_to_msgs(c: YawMoment, stamp: Time, solve_time: float
                    ) -> tuple[YawMomentCommand, SupervisorDebug]:
    cmd = YawMomentCommand(version=YawMomentCommand.VERSION, step=int(c.step), mz=float(c.mz),
                           mz_desired=float(c.mz_desired),
                           yaw_rate_desired=float(c.yaw_rate_desired),
                           beta_desired=float(c.beta_desired), mode=int(c.mode),
                           saturation_reason=int(c.saturation), reason=c.reason)
    cmd.header.stamp = stamp
    dbg = SupervisorDebug(version=SupervisorDebug.VERSION, step=int(c.step),
                          yaw_rate_desired=float(c.yaw_rate_desired),
                          beta_desired=float(c.beta_desired), mz_desired=float(c.mz_desired),
                          fy_front_max=float(c.fy_front_max), fy_rear_max=float(c.fy_rear_max),
                          c_front0=float(c.c_front0), c_rear0=float(c.c_rear0),
                          fy_front0=float(c.fy_front0), fy_rear0=float(c.fy_rear0),
                          tau=float(c.tau), mode=int(c.mode), solve_time=float(solve_time))
    dbg.header.stamp = stamp
    return cmd, dbg


def command_from_msg(msg: YawMomentCommand) -> YawMoment:
    return YawMoment(step=int(msg.step), mz=msg.mz, mz_desired=msg.mz_desired,
                     yaw_rate_desired=msg.yaw_rate_desired, beta_desired=msg.beta_desired,
                     mode=Mode(msg.mode), saturation=Saturation(msg.saturation_reason),
                     reason=msg.reason)


def brakes_from_msg(msg: BrakeCommand) -> BrakeTargets:
    return BrakeTargets(step=int(msg.step), pressure=np.array(msg.pressure, dtype=float),
                        esc_pressure=np.array(msg.esc_pressure, dtype=float),
                        driver_pressure=float(msg.driver_pressure),
                        slip_limited=np.array(msg.slip_limited, dtype=bool),
                        safe_state=bool(msg.safe_state), master_relative=bool(msg.master_relative),
                        allocation_saturated=bool(msg.allocation_saturated))


def brakes_to_msg(b: BrakeTargets, stamp: Time) -> BrakeCommand:
    msg = BrakeCommand(version=BrakeCommand.VERSION, step=int(b.step),
                       driver_pressure=float(b.driver_pressure), esc_active=b.esc_active,
                       safe_state=bool(b.safe_state), master_relative=bool(b.master_relative),
                       allocation_saturated=bool(b.allocation_saturated))
    msg.header.stamp = stamp
    msg.pressure = np.asarray(b.pressure, dtype=float)
    msg.esc_pressure = np.asarray(b.esc_pressure, dtype=float)
    msg.slip_limited = [bool(x) for x in b.slip_limited]
    return msg
