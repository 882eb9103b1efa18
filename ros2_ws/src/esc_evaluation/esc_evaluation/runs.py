"""Runs for the evaluations: executed on the bus (a series in one BusSession: the stack
is started once and reset between runs) or offline (plant core + pipeline, written to a
bag with the same topics), and read back from the bag. Every number of a report comes
from a bag, not from memory."""
import argparse
from collections.abc import Iterator
import contextlib
from pathlib import Path

from esc_bringup.bus_session import BusSession
from esc_common import topics
from esc_common.validation import ConfigError
from esc_common.vehicle import load_vehicle
from esc_evaluation.run_data import RunData
from esc_pipeline.closed_loop import run_closed_loop
from esc_plant_sim.plant_model import load_plant_vehicle
from esc_ros.adapters import ESC_TOPICS, offline_messages
from esc_ros.bag_analysis import bag_tables
from esc_ros.offline_bag import write_recording


def vehicle_names(parser: argparse.ArgumentParser, vehicle: str | None,
                  plant_vehicle: str | None, default: str) -> tuple[str, str]:
    """The ESC's and the plant's car names of a command's --vehicle (both; else
    ``default``) and --plant-vehicle (the plant only), both files loaded before any run;
    a bad one ends the command with the loader's message (file, field, known names)."""
    try:
        esc = load_vehicle(vehicle or default)
        plant = load_plant_vehicle(plant_vehicle or vehicle or default)
    except (ConfigError, FileNotFoundError) as err:
        parser.error(str(err))
    return esc.name, plant.name


def write_offline_bag(scenario: str, variant: str | None, overrides: dict, path: Path,
                      vehicle: str | None = None, plant_vehicle: str | None = None) -> Path:
    """Offline closed loop written as a bag with the bus's topics and message bytes;
    ``vehicle`` and ``plant_vehicle`` as in ``run_closed_loop``."""
    run = run_closed_loop(scenario, variant, vehicle, scenario_overrides=overrides,
                          plant_vehicle=plant_vehicle)
    car = vehicle or run.recording.scenario.vehicle
    # by step: a sample whose counter the ESC rejected has no outputs, as on the bus
    return write_recording(run.recording, path, extra_topics=ESC_TOPICS if variant else (),
                           extra=offline_messages(run.outputs),
                           custom_data={'recorder': 'esc_evaluation offline',
                                        'scenario': scenario, 'variant': str(variant),
                                        'vehicle': car, 'plant_vehicle': plant_vehicle or car})


@contextlib.contextmanager
def runner(bus: bool, domain: int) -> Iterator[BusSession | None]:
    """Where ``execute`` runs: a lockstep BusSession in ``domain`` (closed at the end), or
    None for offline."""
    if not bus:
        yield None
        return
    with BusSession(domain) as session:
        yield session


def execute(scenario: str, variant: str | None, overrides: dict, path: Path,
            session: BusSession | None, vehicle: str | None = None,
            plant_vehicle: str | None = None) -> Path:
    """Run and record, on the bus in ``session`` (None: offline); ``variant`` None is the
    car without any ESC node; ``vehicle`` None is the scenario's car, for the ESC and the
    plant; ``plant_vehicle`` gives the plant another car (model mismatch)."""
    if session is not None:
        code, summary = session.run(scenario, variant or 'none', path, overrides, vehicle,
                                    plant_vehicle)
        if code != 0:
            raise RuntimeError(f'{scenario} / {variant}: bus run failed: {summary}')
        return path
    return write_offline_bag(scenario, variant, overrides, path, vehicle, plant_vehicle)


TRUTH = ('vx', 'vy', 'beta', 'yaw_rate', 'ay', 'roll', 'x', 'y', 'yaw', 'steering_wheel_angle',
         'brake_pressure', 'lateral_displacement', 'mu')
SENSORS = ('steering_wheel_angle', 'yaw_rate', 'ay')


def load(bag: Path) -> RunData:
    tables = bag_tables(bag, {
        topics.PLANT_TRUTH: TRUTH, topics.SENSORS: SENSORS,
        topics.YAW_MOMENT: ('mz', 'yaw_rate_desired', 'beta_desired', 'mode'),
        topics.BRAKE_COMMAND: ('pressure', 'esc_pressure')})
    truth, sensors = tables[topics.PLANT_TRUTH], tables[topics.SENSORS]
    command, brakes = tables[topics.YAW_MOMENT], tables[topics.BRAKE_COMMAND]
    has_esc = len(command['step']) > 0
    return RunData(truth['stamp'] * 1e-9, truth, sensors, command if has_esc else None,
                   brakes if has_esc else None)
