"""The ESC's calibration and the plant's physics are two files of a car: the ESC runs on its
calibration alone, and the plant can be another car than the ESC believes (model mismatch)."""
from dataclasses import fields, is_dataclass
from enum import Enum
from pathlib import Path
import shutil

import numpy as np
import pytest
import yaml

from esc_common import topics, vehicle
from esc_common.validation import ConfigError
from esc_common.vehicle import GRAVITY, PLANT_PHYSICS, CarData, load_vehicle, vehicle_path
from esc_pipeline import closed_loop
from esc_pipeline.closed_loop import run_closed_loop
from esc_pipeline.pipeline import EscPipeline
from esc_plant_sim.plant_model import load_plant_vehicle
from esc_plant_sim.scenario import scenario_dir
from esc_ros.bag_analysis import bag_series
from esc_ros.bag_io import read_messages
from esc_ros.conversions import sensors_from_msg

HIGH = 'paper_high_mu_turn_brake'
REFERENCE = Path(__file__).resolve().parents[4] / 'bags' / 'reference' / 'high_mu_proposed'
HEAVIER = 1.2


def assert_same(a, b, where: str = 'output') -> None:
    """Every field of two outputs equal, numbers to 1e-12 (relative and absolute)."""
    if is_dataclass(a):
        for f in fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f'{where}.{f.name}')
    elif isinstance(a, (str, bool, Enum)):
        assert a == b, where
    else:
        np.testing.assert_allclose(np.asarray(b, float), np.asarray(a, float), rtol=1e-12,
                                   atol=1e-12, err_msg=where)


def reference_sensors() -> list:
    assert (REFERENCE / 'metadata.yaml').is_file(), 'run scripts/make_reference_bag'
    return [sensors_from_msg(msg) for _, _, msg in
            read_messages(REFERENCE, [topics.absolute(topics.SENSORS)])]


def test_the_esc_built_from_its_calibration_alone_gives_todays_outputs(tmp_path, monkeypatch):
    """Only esc.yaml in reach (no plant.yaml, no installed car folders): the same outputs
    on the reference bag's sensor stream as the pipeline built the normal way, and the
    estimates and commands the committed reference bag recorded."""
    samples = reference_sensors()
    normal = EscPipeline.from_config('d_class_sedan', 'proposed')
    alone = tmp_path / 'calibration' / 'esc.yaml'
    alone.parent.mkdir()
    shutil.copy(vehicle_path('d_class_sedan'), alone)
    monkeypatch.setattr(vehicle, 'vehicle_dir', lambda: tmp_path / 'no_cars')
    with pytest.raises(ConfigError, match='not found'):
        load_plant_vehicle('d_class_sedan')              # no plant file anywhere in reach
    with pytest.raises(ConfigError, match='no plant.yaml'):
        load_plant_vehicle(alone.parent)
    pipeline = EscPipeline.from_config(alone, 'proposed')
    outputs = {}
    for sample in samples:
        expected, got = normal.step(sample), pipeline.step(sample)
        assert (expected is None) == (got is None)
        if got is not None:
            assert_same(expected, got, f'step {sample.step}')
            outputs[got.state.step] = got
    assert len(outputs) == len(samples) > 300
    for topic, block, names in ((topics.VEHICLE_STATE, 'state', ('vx', 'beta', 'fz')),
                                (topics.YAW_MOMENT, 'command', ('mz', 'yaw_rate_desired'))):
        recorded = bag_series(REFERENCE, topic, names)
        for name in names:
            ours = np.array([getattr(getattr(outputs[k], block), name) for k in recorded['step']])
            scale = max(float(np.ptp(recorded[name])), 1.0)
            np.testing.assert_allclose(ours, recorded[name], rtol=0, atol=1e-12 * scale,
                                       err_msg=f'{topic} {name}')


def test_a_plant_variant_runs_against_the_nominal_calibration(tmp_path, monkeypatch):
    """The plant is the sedan with 20 % more mass, the ESC keeps the sedan's esc.yaml: the
    ESC's load estimate at rest is the nominal weight, the plant's the heavier one."""
    physics = yaml.safe_load(vehicle_path('d_class_sedan', PLANT_PHYSICS).read_text())
    physics['name'] = 'heavy_sedan'
    physics['body']['mass'] *= HEAVIER
    folder = tmp_path / 'heavy_sedan'
    folder.mkdir()
    (folder / 'plant.yaml').write_text(yaml.safe_dump(physics))
    built = []
    from_config = EscPipeline.from_config
    monkeypatch.setattr(closed_loop.EscPipeline, 'from_config',
                        lambda *args: built.append(from_config(*args)) or built[-1])

    run = run_closed_loop(HIGH, 'proposed', plant_vehicle=folder)
    nominal = load_vehicle('d_class_sedan')
    assert [p.vehicle for p in built] == [nominal]
    assert sum(run.outputs[0].state.fz) == pytest.approx(nominal.mass * GRAVITY, rel=1e-3)
    assert sum(run.recording.truth['fz'][0]) == pytest.approx(
        HEAVIER * nominal.mass * GRAVITY, rel=1e-3)
    same_car = run_closed_loop(HIGH, 'proposed')
    assert not np.array_equal(run.recording.truth['vx'], same_car.recording.truth['vx'])


def test_the_plant_refuses_an_esc_file_and_shares_the_car_fields_validation(tmp_path):
    with pytest.raises(ConfigError, match=r"schema 'esc_calibration/1' is not 'plant_physics/1'"):
        load_plant_vehicle(vehicle_path('d_class_sedan'))
    physics = yaml.safe_load(vehicle_path('d_class_sedan', PLANT_PHYSICS).read_text())
    physics['powertrain']['driven_axle'] = 'middle'
    path = tmp_path / 'plant.yaml'
    path.write_text(yaml.safe_dump(physics))
    with pytest.raises(ConfigError, match=r"powertrain.driven_axle: 'middle' is not one of"):
        load_plant_vehicle(path)


def test_scenarios_come_from_the_source_tree_when_no_workspace_is_sourced(monkeypatch):
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    assert scenario_dir() == Path(__file__).resolve().parents[2] / 'esc_plant_sim' / 'scenarios'


@pytest.mark.parametrize('car', ['d_class_sedan', 'mid_size_suv'])
def test_a_shipped_cars_two_files_agree_on_what_both_hold(car):
    """The fields both descriptions carry (CarData) are typed in both files; a one-sided
    edit would turn every nominal result into a model-mismatch run."""
    calibration, physics = load_vehicle(car), load_plant_vehicle(car)
    for f in fields(CarData):
        assert getattr(calibration, f.name) == getattr(physics, f.name), f'{car}: {f.name}'
