"""A car as two descriptions, each its own file in the car's folder ``config/vehicles/<car>/``:

- ``esc.yaml`` (schema ``esc_calibration/1``): the ESC's calibration, what an ESC supplier
  is given (mass, inertia, geometry, wheels, steering, brake gains, driveline, tire priors,
  sensor limits); loaded here as :class:`VehicleParams`, the only vehicle the ESC sees.
- ``plant.yaml`` (schema ``plant_physics/1``): the car's physics as the plant simulates it
  (the same body data plus roll, drag, brake hydraulics, engine and the Magic Formula
  tire); loaded by ``esc_plant_sim.plant_model.load_plant_vehicle``.

The fields both hold (:class:`CarData`) are read and validated once, by :func:`read_car`.
The two files of a car may differ (model mismatch: the plant is not what the ESC
believes). A second car is a second folder; nothing in code names a car.
"""
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Self

from esc_common.config import package_config_dir
from esc_common.validation import ConfigError, Fields, load_yaml

GRAVITY = 9.80665  # m/s^2
SCHEMA_VERSION = 1
ESC_CALIBRATION = 'esc_calibration'
PLANT_PHYSICS = 'plant_physics'
#: file of each description in a car's folder
FILE_NAMES = {ESC_CALIBRATION: 'esc.yaml', PLANT_PHYSICS: 'plant.yaml'}
#: share of the driveline torque at the front axle, per ``powertrain.driven_axle``
FRONT_DRIVE_SHARE = {'front': 1.0, 'rear': 0.0, 'all': 0.5}
#: brake hydraulics: ``conventional`` (the driver's pressure reaches the wheels through the
#: master cylinder, the unit modulates on top of it) or ``by_wire`` (the unit makes every
#: wheel's pressure, the driver's from the master-cylinder sensor)
BRAKE_HYDRAULICS = ('conventional', 'by_wire')
#: keyword arguments of ``Fields.number`` for a strictly positive value
POSITIVE: dict[str, Any] = {'low': 0.0, 'strict_low': True}


@dataclass(frozen=True)
class SensorLimits:
    """Plausibility limits of the production sensors (the calibration's ``sensors``)."""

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


@dataclass(frozen=True)
class SensorNoiseSpec:
    """The production sensors' noise and zero-point offsets (the calibration's
    ``sensor_noise``): what the ESC's filters and thresholds are designed for, SI."""

    yaw_rate_std: float              # rad/s, gyro noise, 1 sigma
    yaw_rate_offset: float           # rad/s, largest gyro zero-point offset
    acceleration_std: float          # m/s^2, accelerometer noise, 1 sigma
    acceleration_offset: float       # m/s^2, largest accelerometer offset
    steering_resolution: float       # rad of steering-wheel angle, quantisation step
    steering_offset: float           # rad of steering-wheel angle, largest offset


def _sensor_noise(f: Fields) -> SensorNoiseSpec:
    nonneg = {'low': 0.0}
    return SensorNoiseSpec(
        yaw_rate_std=f.number('yaw_rate_std', high=1.0, **nonneg),
        yaw_rate_offset=f.number('yaw_rate_offset', high=1.0, **nonneg),
        acceleration_std=f.number('acceleration_std', high=10.0, **nonneg),
        acceleration_offset=f.number('acceleration_offset', high=10.0, **nonneg),
        steering_resolution=f.number('steering_resolution', high=0.1, **nonneg),
        steering_offset=f.number('steering_offset', high=1.0, **nonneg))


def _sensor_limits(f: Fields) -> SensorLimits:
    pos = POSITIVE
    return SensorLimits(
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


@dataclass(frozen=True)
class CarData:
    """What both descriptions of a car hold: body, wheel, steering, brake-gain and
    driveline data (SI). Derived values are properties."""

    name: str
    mass: float
    sprung_mass: float
    yaw_inertia: float
    lf: float
    wheelbase: float
    track_front: float
    track_rear: float
    cg_height: float
    roll_centre_height_front: float
    roll_centre_height_rear: float
    roll_stiffness_front: float
    roll_stiffness_rear: float
    wheel_radius: float
    wheel_inertia: float
    steering_ratio: float
    brake_gain_front: float
    brake_gain_rear: float
    brake_build_rate: float     # Pa/s, fastest wheel-pressure build of the hydraulics
    brake_release_rate: float   # Pa/s, fastest release
    brake_max_pressure: float   # Pa
    driven_axle: str            # front | rear | all
    overall_ratio: float        # engine / wheel speed in the highest gear
    driveline_efficiency: float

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
    def front_drive_share(self) -> float:
        """Fraction of the driveline torque at the front axle."""
        return FRONT_DRIVE_SHARE[self.driven_axle]

    @property
    def drive_share(self) -> tuple[float, float, float, float]:
        """Fraction of the driveline torque at each wheel (open differentials)."""
        front = self.front_drive_share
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

    def roll_gain(self) -> float:
        """rad of steady body roll per m/s^2 of lateral acceleration: m_s h_s / (K_phi -
        m_s g h_s), h_s the C.G. height above the roll axis."""
        hrc = (self.roll_centre_height_front * self.lr + self.roll_centre_height_rear * self.lf) \
            / self.wheelbase
        hs = self.cg_height - hrc
        k = self.roll_stiffness_front + self.roll_stiffness_rear
        return self.sprung_mass * hs / (k - self.sprung_mass * GRAVITY * hs)

    def scaled(self, mass: float = 1.0, yaw_inertia: float = 1.0, lf: float = 1.0) -> Self:
        """A copy (same type) with mass, I_z and C.G. position scaled (model-mismatch
        studies)."""
        return replace(self, mass=self.mass * mass, sprung_mass=self.sprung_mass * mass,
                       yaw_inertia=self.yaw_inertia * yaw_inertia, lf=self.lf * lf)


@dataclass(frozen=True)
class VehicleParams(CarData):
    """The ESC's calibration of a car (its ``esc.yaml``): the only vehicle data the ESC
    cores and nodes get; nothing of the plant's physics is reachable from it."""

    cornering_stiffness_front: float   # N/rad, ESC prior (axle)
    cornering_stiffness_rear: float    # N/rad
    longitudinal_stiffness: float      # N per unit slip, one tire
    relaxation_length: float           # m
    mu_prior: float
    brake_hydraulics: str              # BRAKE_HYDRAULICS
    sensor_limits: SensorLimits
    sensor_noise: SensorNoiseSpec


def vehicle_dir() -> Path:
    """Directory of the installed car folders (ament share dir, else the source tree)."""
    return package_config_dir('esc_common') / 'vehicles'


def vehicle_path(name_or_path: str | Path, description: str = ESC_CALIBRATION) -> Path:
    """The file of one description (``ESC_CALIBRATION`` or ``PLANT_PHYSICS``) of a car
    given by name (``d_class_sedan``), by folder (a ``Path`` or a string with a ``/``),
    or as a YAML file path."""
    candidate = Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml'):
        return candidate
    file = FILE_NAMES[description]
    if isinstance(name_or_path, Path) or '/' in name_or_path:
        folder = candidate
    else:
        folder = vehicle_dir() / candidate
        if not (folder / file).is_file():
            known = sorted(p.parent.name for p in vehicle_dir().glob(f'*/{file}'))
            raise ConfigError(f'vehicle {str(name_or_path)!r} not found in {vehicle_dir()}; '
                              f'known: {known}')
    if not folder.is_dir():
        raise ConfigError(f'{folder}: no such car folder; give a car name, a car folder or a YAML file')
    if not (folder / file).is_file():
        raise ConfigError(f'{folder}: no {file}; a car folder holds {" and ".join(FILE_NAMES.values())}')
    return folder / file


def schema_of(description: str) -> str:
    """The ``schema:`` line value of a description, e.g. ``esc_calibration/1``."""
    return f'{description}/{SCHEMA_VERSION}'


class VehicleFile:
    """One description of a car being read section by section; :meth:`finish` refuses
    every field no reader took (a plant field in ``esc.yaml``, a typo)."""

    def __init__(self, name_or_path: str | Path, description: str) -> None:
        self.path = vehicle_path(name_or_path, description)
        data = load_yaml(self.path)
        schema, expected = data.get('schema'), schema_of(description)
        if schema is None:
            layout = ', '.join(f'{f} (schema: {schema_of(d)})' for d, f in FILE_NAMES.items())
            raise ConfigError(
                f'{self.path}: no schema field, an old single-file vehicle; a car is now a folder '
                f'<car>/ with {layout}: split it as {vehicle_dir() / "d_class_sedan"} is split')
        if schema != expected:
            raise ConfigError(f'{self.path}: schema {schema!r} is not {expected!r}: give the '
                              f"car's {FILE_NAMES[description]} here")
        named = self.path.name == FILE_NAMES[description]
        self.where = f'{self.path.parent.name}/{self.path.name}:' if named else f'{self.path.name}:'
        self.top = Fields(data, self.where)
        self.top.raw('schema')
        self.name = self.top.text('name')
        self._sections: dict[str, Fields] = {}

    def section(self, key: str) -> Fields:
        """The section ``key``, the same view for every reader of the file."""
        if key not in self._sections:
            self._sections[key] = self.top.sub(key)
        return self._sections[key]

    def finish(self) -> None:
        for section in self._sections.values():
            section.finish()
        self.top.finish()


def read_car(file: VehicleFile) -> dict[str, Any]:
    """The :class:`CarData` fields of a description, each validated here and nowhere else."""
    body, wheels, steering, brakes, powertrain = (
        file.section(k) for k in ('body', 'wheels', 'steering', 'brakes', 'powertrain'))
    car = {
        'name': file.name,
        'mass': body.number('mass', high=1e5, **POSITIVE),
        'sprung_mass': body.number('sprung_mass', high=1e5, **POSITIVE),
        'yaw_inertia': body.number('yaw_inertia', high=1e6, **POSITIVE),
        'lf': body.number('cg_to_front_axle', high=10.0, **POSITIVE),
        'wheelbase': body.number('wheelbase', high=20.0, **POSITIVE),
        'track_front': body.number('track_front', high=5.0, **POSITIVE),
        'track_rear': body.number('track_rear', high=5.0, **POSITIVE),
        'cg_height': body.number('cg_height', high=5.0, **POSITIVE),
        'roll_centre_height_front': body.number('roll_centre_height_front', -1.0, 3.0),
        'roll_centre_height_rear': body.number('roll_centre_height_rear', -1.0, 3.0),
        'roll_stiffness_front': body.number('roll_stiffness_front', high=1e7, **POSITIVE),
        'roll_stiffness_rear': body.number('roll_stiffness_rear', high=1e7, **POSITIVE),
        'wheel_radius': wheels.number('radius', high=2.0, **POSITIVE),
        'wheel_inertia': wheels.number('inertia', high=100.0, **POSITIVE),
        'steering_ratio': steering.number('ratio', high=100.0, **POSITIVE),
        'brake_gain_front': brakes.number('gain_front', high=1e-1, **POSITIVE),
        'brake_gain_rear': brakes.number('gain_rear', high=1e-1, **POSITIVE),
        'brake_build_rate': brakes.number('build_rate', high=1e10, **POSITIVE),
        'brake_release_rate': brakes.number('release_rate', high=1e10, **POSITIVE),
        'brake_max_pressure': brakes.number('max_pressure', high=1e9, **POSITIVE),
        'driven_axle': powertrain.text('driven_axle', tuple(FRONT_DRIVE_SHARE)),
        'overall_ratio': powertrain.number('overall_ratio', 0.1, 50.0),
        'driveline_efficiency': powertrain.number('efficiency', 0.1, 1.0),
    }
    if car['lf'] >= car['wheelbase']:
        raise ConfigError(f'{file.where} body.cg_to_front_axle {car["lf"]} must be below '
                          f'body.wheelbase {car["wheelbase"]}')
    if car['sprung_mass'] > car['mass']:
        raise ConfigError(f'{file.where} body.sprung_mass {car["sprung_mass"]} exceeds '
                          f'body.mass {car["mass"]}')
    return car


def load_vehicle(name_or_path: str | Path) -> VehicleParams:
    """The ESC's calibration of a car (name, car folder or ``esc.yaml`` path); a bad field
    is refused with its name and value."""
    file = VehicleFile(name_or_path, ESC_CALIBRATION)
    car = read_car(file)
    priors = file.section('tire_priors')
    params = VehicleParams(
        **car,
        cornering_stiffness_front=priors.number('cornering_stiffness_front', high=1e7, **POSITIVE),
        cornering_stiffness_rear=priors.number('cornering_stiffness_rear', high=1e7, **POSITIVE),
        longitudinal_stiffness=priors.number('longitudinal_stiffness', high=1e7, **POSITIVE),
        relaxation_length=priors.number('relaxation_length', high=5.0, **POSITIVE),
        mu_prior=priors.number('mu_prior', 0.05, 1.5),
        brake_hydraulics=file.section('brakes').text('hydraulics', BRAKE_HYDRAULICS),
        sensor_limits=_sensor_limits(file.section('sensors')),
        sensor_noise=_sensor_noise(file.section('sensor_noise')))
    file.finish()
    return params
