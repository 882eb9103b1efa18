"""Conversion between the cores' data (esc_common.signals) and esc_interfaces messages.

Imports message classes only (no rclpy), so bag tools can use it too.
"""

from builtin_interfaces.msg import Time
import numpy as np

from esc_common.signals import (
    BrakeTargets,
    Mode,
    Saturation,
    SensorSample,
    StateEstimate,
    StateStatus,
    TireEstimate,
    YawMoment,
)
from esc_interfaces.msg import (
    BrakeCommand,
    SensorData,
    SupervisorDebug,
    TireParameters,
    VehicleState,
    YawMomentCommand,
)

NS_PER_S = 1_000_000_000


def stamp_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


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
        degraded_causes=int(msg.degraded_causes),
        master_cylinder_pressure=msg.master_cylinder_pressure,
        brake_pressure=np.array(msg.brake_pressure, dtype=float))


def tires_to_msg(t: TireEstimate, stamp: Time) -> TireParameters:
    msg = TireParameters(version=TireParameters.VERSION, step=int(t.step),
                         c_front=float(t.c_front), c_rear=float(t.c_rear), mu=float(t.mu),
                         confidence=float(t.confidence), excited=bool(t.excited))
    msg.header.stamp = stamp
    return msg


def tires_from_msg(msg: TireParameters) -> TireEstimate:
    return TireEstimate(step=int(msg.step), c_front=msg.c_front, c_rear=msg.c_rear, mu=msg.mu,
                        confidence=msg.confidence, excited=msg.excited)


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


def brakes_to_msg(b: BrakeTargets, stamp: Time) -> BrakeCommand:
    msg = BrakeCommand(version=BrakeCommand.VERSION, step=int(b.step),
                       driver_pressure=float(b.driver_pressure), esc_active=b.esc_active,
                       safe_state=bool(b.safe_state), master_relative=bool(b.master_relative))
    msg.header.stamp = stamp
    msg.pressure = np.asarray(b.pressure, dtype=float)
    msg.esc_pressure = np.asarray(b.esc_pressure, dtype=float)
    msg.slip_limited = [bool(x) for x in b.slip_limited]
    return msg
