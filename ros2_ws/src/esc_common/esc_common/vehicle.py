"""Vehicle parameters shared by the plant and every ESC block, loaded from one YAML file.

A second car is a second file in ``config/vehicles/``; nothing in code names a car.
"""
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from esc_common.validation import ConfigError, Fields, load_yaml

GRAVITY = 9.80665  # m/s^2


@dataclass(frozen=True)
class SensorLimits:
    """Plausibility limits of the production sensors (the vehicle file's ``sensors``)."""

    steering_wheel_angle_max: float    # rad
    steering_rate_max: float           # rad/s
    wheel_speed_max: float             # rad/s
    wheel_speed_min: float             # rad/s (negative: reversing)
    wheel_acceleration_max: float      # rad/s^2
    acceleration_max: float            # m/s^2
    jerk_max: float                    # m/s^3
    yaw_rate_max: float                # rad/s
    yaw_acceleration_max: float        # rad/s^2
    pressure_max: float                # Pa
    pressure_rate_max: float           # Pa/s
    engine_torque_min: float           # N m
    engine_torque_max: float           # N m


def _sensor_limits(f: Fields) -> SensorLimits:
    pos = {'low': 0.0, 'strict_low': True}
    limits = SensorLimits(
        steering_wheel_angle_max=f.number('steering_wheel_angle_max', high=100.0, **pos),
        steering_rate_max=f.number('steering_rate_max', high=1000.0, **pos),
        wheel_speed_max=f.number('wheel_speed_max', high=1e4, **pos),
        wheel_speed_min=f.number('wheel_speed_min', -1e4, 0.0),
        wheel_acceleration_max=f.number('wheel_acceleration_max', high=1e6, **pos),
        acceleration_max=f.number('acceleration_max', high=1000.0, **pos),
        jerk_max=f.number('jerk_max', high=1e6, **pos),
        yaw_rate_max=f.number('yaw_rate_max', high=100.0, **pos),
        yaw_acceleration_max=f.number('yaw_acceleration_max', high=1e4, **pos),
        pressure_max=f.number('pressure_max', high=1e9, **pos),
        pressure_rate_max=f.number('pressure_rate_max', high=1e12, **pos),
        engine_torque_min=f.number('engine_torque_min', -1e5, 0.0),
        engine_torque_max=f.number('engine_torque_max', high=1e5, **pos))
    f.finish()
    return limits


@dataclass(frozen=True)
class VehicleParams:
    """Body, wheel, steering and brake data (SI). Derived values are properties."""

    name: str
    mass: float
    sprung_mass: float
    yaw_inertia: float
    roll_inertia: float
    lf: float
    wheelbase: float
    track_front: float
    track_rear: float
    cg_height: float
    roll_centre_height_front: float
    roll_centre_height_rear: float
    roll_stiffness_front: float
    roll_stiffness_rear: float
    roll_damping_front: float
    roll_damping_rear: float
    drag_area: float
    air_density: float
    rolling_resistance: float
    wheel_radius: float
    wheel_inertia: float
    steering_ratio: float
    brake_gain_front: float
    brake_gain_rear: float
    brake_time_constant: float
    brake_build_rate: float
    brake_release_rate: float
    brake_max_pressure: float
    driven_axle: str            # front | rear | all
    overall_ratio: float        # engine / wheel speed in the highest gear
    driveline_efficiency: float
    cornering_stiffness_front: float   # N/rad, ESC prior (axle)
    cornering_stiffness_rear: float    # N/rad
    longitudinal_stiffness: float      # N per unit slip, one tire
    relaxation_length: float           # m
    mu_prior: float
    sensor_limits: SensorLimits
    raw: dict[str, Any]

    @property
    def lr(self) -> float:
        return self.wheelbase - self.lf

    @property
    def half_track_front(self) -> float:
        return 0.5 * self.track_front

    @property
    def half_track_rear(self) -> float:
        return 0.5 * self.track_rear

    @property
    def drive_share(self) -> tuple[float, float, float, float]:
        """Fraction of the driveline torque at each wheel (open differentials)."""
        front = {'front': 1.0, 'rear': 0.0, 'all': 0.5}[self.driven_axle]
        return (0.5 * front, 0.5 * front, 0.5 * (1.0 - front), 0.5 * (1.0 - front))

    @property
    def brake_gains(self) -> tuple[float, float, float, float]:
        """N m/Pa per wheel, FL FR RL RR."""
        f, r = self.brake_gain_front, self.brake_gain_rear
        return (f, f, r, r)

    def static_loads(self) -> tuple[float, float, float, float]:
        """N, F_z per wheel at rest on level ground."""
        front = 0.5 * self.mass * GRAVITY * self.lr / self.wheelbase
        rear = 0.5 * self.mass * GRAVITY * self.lf / self.wheelbase
        return (front, front, rear, rear)

    def scaled(self, mass: float = 1.0, yaw_inertia: float = 1.0, lf: float = 1.0) -> 'VehicleParams':
        """A copy with mass, I_z and C.G. position scaled (for model-mismatch studies)."""
        return replace(self, mass=self.mass * mass, sprung_mass=self.sprung_mass * mass,
                       yaw_inertia=self.yaw_inertia * yaw_inertia, lf=self.lf * lf)


def vehicle_dir() -> Path:
    """Directory of the installed vehicle files (ament share dir, else the source tree)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        share = Path(get_package_share_directory('esc_common')) / 'config' / 'vehicles'
        if share.is_dir():
            return share
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parents[1] / 'config' / 'vehicles'


def vehicle_path(name_or_path: str | Path) -> Path:
    """Resolve a vehicle given by name (``d_class_sedan``) or by file path."""
    candidate = Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml'):
        return candidate
    path = vehicle_dir() / f'{name_or_path}.yaml'
    if not path.is_file():
        known = sorted(p.stem for p in vehicle_dir().glob('*.yaml'))
        raise ConfigError(f'vehicle {name_or_path!r} not found in {vehicle_dir()}; known: {known}')
    return path


def load_vehicle(name_or_path: str | Path) -> VehicleParams:
    """Load and validate a vehicle file; a bad field is refused with its name and value."""
    path = vehicle_path(name_or_path)
    data = load_yaml(path)
    top = Fields(data, f'{path.name}:')
    name = top.text('name')
    body, wheels, steering, brakes, esc = (
        top.sub(k) for k in ('body', 'wheels', 'steering', 'brakes', 'esc'))
    powertrain = top.sub('powertrain')   # the plant reads the rest of this section
    top.raw('tire')                      # plant only
    limits = _sensor_limits(top.sub('sensors'))
    top.finish()
    pos = {'low': 0.0, 'strict_low': True}
    params = VehicleParams(
        name=name,
        mass=body.number('mass', high=1e5, **pos),
        sprung_mass=body.number('sprung_mass', high=1e5, **pos),
        yaw_inertia=body.number('yaw_inertia', high=1e6, **pos),
        roll_inertia=body.number('roll_inertia', high=1e6, **pos),
        lf=body.number('cg_to_front_axle', high=10.0, **pos),
        wheelbase=body.number('wheelbase', high=20.0, **pos),
        track_front=body.number('track_front', high=5.0, **pos),
        track_rear=body.number('track_rear', high=5.0, **pos),
        cg_height=body.number('cg_height', high=5.0, **pos),
        roll_centre_height_front=body.number('roll_centre_height_front', -1.0, 3.0),
        roll_centre_height_rear=body.number('roll_centre_height_rear', -1.0, 3.0),
        roll_stiffness_front=body.number('roll_stiffness_front', high=1e7, **pos),
        roll_stiffness_rear=body.number('roll_stiffness_rear', high=1e7, **pos),
        roll_damping_front=body.number('roll_damping_front', 0.0, 1e6),
        roll_damping_rear=body.number('roll_damping_rear', 0.0, 1e6),
        drag_area=body.number('drag_area', 0.0, 50.0),
        air_density=body.number('air_density', 0.0, 2.0),
        rolling_resistance=body.number('rolling_resistance', 0.0, 0.2),
        wheel_radius=wheels.number('radius', high=2.0, **pos),
        wheel_inertia=wheels.number('inertia', high=100.0, **pos),
        steering_ratio=steering.number('ratio', high=100.0, **pos),
        brake_gain_front=brakes.number('gain_front', high=1e-1, **pos),
        brake_gain_rear=brakes.number('gain_rear', high=1e-1, **pos),
        brake_time_constant=brakes.number('time_constant', high=1.0, **pos),
        brake_build_rate=brakes.number('build_rate', high=1e10, **pos),
        brake_release_rate=brakes.number('release_rate', high=1e10, **pos),
        brake_max_pressure=brakes.number('max_pressure', high=1e9, **pos),
        driven_axle=powertrain.text('driven_axle', ('front', 'rear', 'all')),
        overall_ratio=powertrain.number('overall_ratio', 0.1, 50.0),
        driveline_efficiency=powertrain.number('efficiency', 0.1, 1.0),
        cornering_stiffness_front=esc.number('cornering_stiffness_front', high=1e7, **pos),
        cornering_stiffness_rear=esc.number('cornering_stiffness_rear', high=1e7, **pos),
        longitudinal_stiffness=esc.number('longitudinal_stiffness', high=1e7, **pos),
        relaxation_length=esc.number('relaxation_length', high=5.0, **pos),
        mu_prior=esc.number('mu_prior', 0.05, 1.5),
        sensor_limits=limits,
        raw=data,
    )
    for section in (body, wheels, steering, brakes, esc):
        section.finish()
    if params.lf >= params.wheelbase:
        raise ConfigError(f'{path.name}: body.cg_to_front_axle {params.lf} must be below '
                          f'body.wheelbase {params.wheelbase}')
    if params.sprung_mass > params.mass:
        raise ConfigError(f'{path.name}: body.sprung_mass {params.sprung_mass} exceeds '
                          f'body.mass {params.mass}')
    return params
