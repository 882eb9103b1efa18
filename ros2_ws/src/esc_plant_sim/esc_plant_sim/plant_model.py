"""The plant's physics of a car (its ``plant.yaml``) and their packing into the flat
parameter arrays of ``vehicle_dynamics``.

The fields the ESC's calibration holds as well (``CarData``) are read by
``esc_common.vehicle.read_car``; this module reads only what the plant alone needs.
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from esc_common.validation import ConfigError, Fields
from esc_common.vehicle import PLANT_PHYSICS, POSITIVE, CarData, VehicleFile, read_car
from esc_plant_sim import vehicle_dynamics as vd
from esc_plant_sim.magic_formula import cornering_stiffness, nominal_friction

#: Time constant of the accelerations that drive the load transfer (s).
LOAD_TRANSFER_TIME_CONSTANT = 0.01


@dataclass(frozen=True)
class MagicFormulaTire:
    """Magic Formula 1987 tire [BNP]: coefficient sets for F_z in kN, slip angle in deg,
    slip ratio in %, forces in N; the load at which road mu is the peak force per load."""

    lateral: tuple[float, ...]          # a0..a8
    longitudinal: tuple[float, ...]     # b0..b8
    nominal_load: float                 # N
    relaxation_length_lateral: float    # m
    relaxation_length_longitudinal: float  # m


@dataclass(frozen=True)
class PlantVehicle(CarData):
    """The car as the plant simulates it: the shared car data plus roll, drag, brake
    hydraulics, engine and tire (SI)."""

    roll_inertia: float
    roll_damping_front: float
    roll_damping_rear: float
    drag_area: float
    air_density: float
    rolling_resistance: float
    brake_time_constant: float
    engine_max_torque: float            # N m at the crankshaft
    engine_drag_torque: float           # N m, engine braking at zero speed
    engine_drag_torque_per_speed: float  # N m s/rad
    idle_speed: float                   # rad/s; below it the clutch is open
    tire: MagicFormulaTire


@dataclass(frozen=True)
class PlantModel:
    """Everything the equations of motion need: ``params``, MF coefficient sets."""

    vehicle: PlantVehicle
    params: np.ndarray          # N_PARAM
    lateral: np.ndarray         # a0..a8
    longitudinal: np.ndarray    # b0..b8
    nominal_load: float

    def axle_cornering_stiffness(self, fz) -> tuple[float, float]:
        """Effective cornering stiffness of the front and rear axle (N/rad) at the wheel
        loads ``fz`` (FL, FR, RL, RR): the sum of the two tires' zero-slip slopes, each at
        its own load. The truth an identifier of the brush model's C_f, C_r aims at."""
        c = [cornering_stiffness(float(f), self.lateral) for f in fz]
        return c[0] + c[1], c[2] + c[3]


def _tire(tire: Fields, where: str) -> MagicFormulaTire:
    tire.text('model', ('magic_formula_1987',))
    nominal = tire.number('nominal_load', 100.0, 1e5)
    sets = {name: tuple(tire.numbers(name, length=9)) for name in ('lateral', 'longitudinal')}
    for name, coef in sets.items():
        if coef[0] <= 1.0 or coef[0] >= 2.0:
            raise ConfigError(f'{where} tire.{name}[0] (shape factor C) {coef[0]} must be in (1, 2)')
        if nominal_friction(coef, nominal) <= 0.0:
            raise ConfigError(f'{where} tire.{name}: peak force at nominal_load {nominal} N is not positive')
    return MagicFormulaTire(
        **sets, nominal_load=nominal,
        relaxation_length_lateral=tire.number('relaxation_length_lateral', 0.01, 5.0),
        relaxation_length_longitudinal=tire.number('relaxation_length_longitudinal', 0.01, 5.0))


def load_plant_vehicle(name_or_path: str | Path) -> PlantVehicle:
    """The physics of a car (name, car folder or ``plant.yaml`` path); a bad field is
    refused with its name and value."""
    file = VehicleFile(name_or_path, PLANT_PHYSICS)
    car = read_car(file)
    body, brakes, pt = (file.section(k) for k in ('body', 'brakes', 'powertrain'))
    vehicle = PlantVehicle(
        **car,
        roll_inertia=body.number('roll_inertia', high=1e6, **POSITIVE),
        roll_damping_front=body.number('roll_damping_front', 0.0, 1e6),
        roll_damping_rear=body.number('roll_damping_rear', 0.0, 1e6),
        drag_area=body.number('drag_area', 0.0, 50.0),
        air_density=body.number('air_density', 0.0, 2.0),
        rolling_resistance=body.number('rolling_resistance', 0.0, 0.2),
        brake_time_constant=brakes.number('time_constant', high=1.0, **POSITIVE),
        engine_max_torque=pt.number('max_torque', 0.0, 5000.0),
        engine_drag_torque=pt.number('drag_torque', 0.0, 500.0),
        engine_drag_torque_per_speed=pt.number('drag_torque_per_speed', 0.0, 10.0),
        idle_speed=pt.number('idle_speed', 1.0, 500.0),
        tire=_tire(file.section('tire'), file.where))
    file.finish()
    return vehicle


def build_plant_model(vehicle: PlantVehicle) -> PlantModel:
    """Pack a car's physics into the parameter vector of ``vehicle_dynamics``."""
    v, tire = vehicle, vehicle.tire
    lateral, longitudinal = np.array(tire.lateral), np.array(tire.longitudinal)
    values = {
        vd.P_M: v.mass, vd.P_MS: v.sprung_mass, vd.P_IZ: v.yaw_inertia, vd.P_IXX: v.roll_inertia,
        vd.P_LF: v.lf, vd.P_LR: v.lr, vd.P_TF: v.half_track_front, vd.P_TR: v.half_track_rear,
        vd.P_HCG: v.cg_height, vd.P_HRCF: v.roll_centre_height_front,
        vd.P_HRCR: v.roll_centre_height_rear, vd.P_KPHIF: v.roll_stiffness_front,
        vd.P_KPHIR: v.roll_stiffness_rear, vd.P_CPHIF: v.roll_damping_front,
        vd.P_CPHIR: v.roll_damping_rear, vd.P_CDA: v.drag_area, vd.P_RHO: v.air_density,
        vd.P_FRR: v.rolling_resistance, vd.P_RW: v.wheel_radius, vd.P_IW: v.wheel_inertia,
        vd.P_KBF: v.brake_gain_front, vd.P_KBR: v.brake_gain_rear,
        vd.P_BR_TAU: v.brake_time_constant, vd.P_BR_BUILD: v.brake_build_rate,
        vd.P_BR_RELEASE: v.brake_release_rate, vd.P_BR_MAX: v.brake_max_pressure,
        vd.P_PT_FRONT: v.front_drive_share,
        vd.P_PT_RATIO: v.overall_ratio,
        vd.P_PT_EFF: v.driveline_efficiency,
        vd.P_PT_TMAX: v.engine_max_torque,
        vd.P_PT_DRAG0: v.engine_drag_torque,
        vd.P_PT_DRAG1: v.engine_drag_torque_per_speed,
        vd.P_PT_IDLE: v.idle_speed,
        vd.P_SIGMA_Y: tire.relaxation_length_lateral,
        vd.P_SIGMA_X: tire.relaxation_length_longitudinal,
        vd.P_MU_NOM_Y: nominal_friction(lateral, tire.nominal_load),
        vd.P_MU_NOM_X: nominal_friction(longitudinal, tire.nominal_load),
        vd.P_LT_TAU: LOAD_TRANSFER_TIME_CONSTANT,
    }
    p = np.zeros(vd.N_PARAM)
    for index, value in values.items():
        p[index] = value
    return PlantModel(vehicle, p, lateral, longitudinal, tire.nominal_load)
