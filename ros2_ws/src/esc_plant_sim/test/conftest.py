import pytest

from esc_plant_sim.plant_model import build_plant_model, load_plant_vehicle
from esc_plant_sim.scenario import parse_scenario


@pytest.fixture(scope='session', params=['d_class_sedan', 'mid_size_suv'])
def model(request):
    """Every shipped car's plant.yaml: the physics must hold for each car, not one."""
    return build_plant_model(load_plant_vehicle(request.param))


def make_scenario(duration=6.0, speed_kmh=80.0, mu=0.85, steering=None, brake=None,
                  speed='hold', road=None):
    """A scenario built in code for physics tests (the shipped files are tested apart)."""
    driver = {'speed': {'mode': speed},
              'steering': steering or {'type': 'table', 'time': [0.0], 'angle_deg': [0.0]}}
    if brake:
        driver['brake'] = brake
    return parse_scenario({'name': 'physics_test', 'vehicle': 'd_class_sedan',
                           'duration': duration, 'initial_speed_kmh': speed_kmh,
                           'road': road or {'mu': mu}, 'driver': driver})
