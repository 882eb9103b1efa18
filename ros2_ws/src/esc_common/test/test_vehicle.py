from dataclasses import fields
from pathlib import Path

import pytest
import yaml

from esc_common.config import package_config_dir
from esc_common.validation import ConfigError
from esc_common.vehicle import (
    GRAVITY,
    PLANT_PHYSICS,
    VehicleParams,
    load_vehicle,
    vehicle_dir,
    vehicle_path,
)

#: what only the plant reads (plant.yaml); the ESC's calibration must not hold any of it
PLANT_ONLY = {'roll_inertia', 'roll_damping_front', 'roll_damping_rear', 'drag_area',
              'air_density', 'rolling_resistance', 'brake_time_constant', 'tire', 'raw'}


def test_d_class_sedan_loads_with_paper_class_geometry():
    v = load_vehicle('d_class_sedan')
    assert v.mass == pytest.approx(1530.0)
    assert v.wheelbase == pytest.approx(2.78)
    assert v.lf == pytest.approx(1.11)
    assert v.lr == pytest.approx(1.67)
    assert v.track_front == pytest.approx(1.55)
    assert sum(v.static_loads()) == pytest.approx(v.mass * GRAVITY)


def _variant(tmp_path: Path, edit, source: Path | None = None) -> Path:
    data = yaml.safe_load((source or vehicle_path('d_class_sedan')).read_text())
    edit(data)
    path = tmp_path / 'other_car.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_second_vehicle_is_a_yaml_file_not_code(tmp_path):
    def heavier(d):
        d['name'] = 'other_car'
        d['body']['mass'] = 1900.0
        d['body']['sprung_mass'] = 1700.0
    v = load_vehicle(_variant(tmp_path, heavier))
    assert v.name == 'other_car' and v.mass == 1900.0


@pytest.mark.parametrize('edit, message', [
    (lambda d: d['body'].__setitem__('mass', -5.0), r'body.mass: -5.0 is outside'),
    (lambda d: d['brakes'].pop('gain_rear'), r'brakes.gain_rear: required field is missing'),
    (lambda d: d['body'].__setitem__('cg_to_front_axle', 3.0), r'must be below body.wheelbase'),
    (lambda d: d['wheels'].__setitem__('radiuss', 0.3), r"unknown field\(s\) \['radiuss'\]"),
    (lambda d: d['powertrain'].__setitem__('driven_axle', 'middle'),
     r"powertrain.driven_axle: 'middle' is not one of \['front', 'rear', 'all'\]"),
    (lambda d: d['brakes'].__setitem__('hydraulics', 'pneumatic'),
     r"brakes.hydraulics: 'pneumatic' is not one of \['conventional', 'by_wire'\]"),
])
def test_bad_vehicle_file_is_refused_with_field_and_value(tmp_path, edit, message):
    with pytest.raises(ConfigError, match=message):
        load_vehicle(_variant(tmp_path, edit))


def test_unknown_vehicle_name_lists_known_ones():
    with pytest.raises(ConfigError, match="known: .*d_class_sedan"):
        load_vehicle('no_such_car')


def test_a_car_is_a_folder_of_two_described_files():
    for car in ('d_class_sedan', 'mid_size_suv'):
        folder = vehicle_dir() / car
        assert sorted(p.name for p in folder.iterdir()) == ['esc.yaml', 'plant.yaml']
        assert yaml.safe_load((folder / 'esc.yaml').read_text())['schema'] == 'esc_calibration/1'
        assert yaml.safe_load((folder / 'plant.yaml').read_text())['schema'] == 'plant_physics/1'
        assert load_vehicle(folder) == load_vehicle(car) == load_vehicle(folder / 'esc.yaml')


def test_the_esc_calibration_cannot_reach_plant_fields(tmp_path):
    assert PLANT_ONLY.isdisjoint(f.name for f in fields(VehicleParams))
    plant_file = vehicle_path('d_class_sedan', PLANT_PHYSICS)
    tire = yaml.safe_load(plant_file.read_text())['tire']
    with pytest.raises(ConfigError, match=r"unknown field\(s\) \['tire'\]"):
        load_vehicle(_variant(tmp_path, lambda d: d.__setitem__('tire', tire)))
    with pytest.raises(ConfigError, match=r"schema 'plant_physics/1' is not 'esc_calibration/1'"):
        load_vehicle(plant_file)


def test_an_old_single_file_vehicle_names_the_new_layout(tmp_path):
    """The layout before schema 1: every section in one file, the ESC's priors as esc:."""
    old = yaml.safe_load(vehicle_path('d_class_sedan', PLANT_PHYSICS).read_text())
    calibration = yaml.safe_load(vehicle_path('d_class_sedan').read_text())
    for key in ('body', 'wheels', 'steering', 'brakes', 'powertrain'):
        old[key] = {**calibration[key], **old[key]}
    old.update(sensors=calibration['sensors'], esc=calibration['tire_priors'])
    del old['schema']
    path = tmp_path / 'd_class_sedan.yaml'
    path.write_text(yaml.safe_dump(old))
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    message = str(err.value)
    assert '\n' not in message
    assert 'old single-file vehicle' in message
    assert 'esc.yaml (schema: esc_calibration/1)' in message
    assert 'plant.yaml (schema: plant_physics/1)' in message


def test_scaled_copy_for_mismatch_studies():
    v = load_vehicle('d_class_sedan')
    s = v.scaled(mass=1.1, yaw_inertia=0.9, lf=1.1)
    assert isinstance(s, VehicleParams)
    assert s.mass == pytest.approx(1.1 * v.mass)
    assert s.yaw_inertia == pytest.approx(0.9 * v.yaw_inertia)
    assert s.lf == pytest.approx(1.1 * v.lf)
    assert s.wheelbase == v.wheelbase


def test_the_source_tree_serves_when_no_workspace_is_sourced(monkeypatch):
    """ament_index raises OSError without AMENT_PREFIX_PATH: the source tree's files serve."""
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    src = Path(__file__).resolve().parents[2]
    assert vehicle_dir() == src / 'esc_common' / 'config' / 'vehicles'
    assert package_config_dir('esc_estimators') == src / 'esc_estimators' / 'config'
    assert load_vehicle('d_class_sedan').name == 'd_class_sedan'


def test_a_car_folder_path_must_hold_the_description(tmp_path):
    with pytest.raises(ConfigError, match='no such car folder'):
        load_vehicle(tmp_path / 'no_car')
    with pytest.raises(ConfigError, match='no esc.yaml; a car folder holds esc.yaml and plant.yaml'):
        load_vehicle(tmp_path)
