"""Conversion of the plant core's samples to esc_interfaces messages (no rclpy)."""
from builtin_interfaces.msg import Time

from esc_common.signals import SensorSample
from esc_interfaces.msg import PlantTruth, SensorData
from esc_plant_sim.plant import TruthSample

NS_PER_S = 1_000_000_000


def stamp(step: int, period_ns: int) -> Time:
    """Sim time of control step ``step`` (exact integer arithmetic, no float drift)."""
    ns = step * period_ns
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def sensor_message(s: SensorSample, period_ns: int) -> SensorData:
    """The stamp is the sample's sim time; ``step`` its counter (a counter fault changes
    only the counter)."""
    msg = SensorData()
    msg.header.stamp = stamp(round(s.time * NS_PER_S / period_ns), period_ns)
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
                 'fz', 'slip_ratio', 'slip_angle', 'mu', 'brake_pressure', 'mz_tires',
                 'engine_torque', 'master_cylinder_pressure', 'x', 'y', 'yaw',
                 'lateral_displacement', 'distance')


def truth_message(t: TruthSample, period_ns: int) -> PlantTruth:
    msg = PlantTruth()
    msg.header.stamp = stamp(int(t.step), period_ns)
    msg.header.frame_id = 'map'
    msg.version = PlantTruth.VERSION
    msg.step = int(t.step)
    for name in _TRUTH_FIELDS:
        setattr(msg, name, getattr(t, name))
    return msg
