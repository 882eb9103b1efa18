"""Campaign specs: validation names the field, expansion is deterministic; the pure
parts of rows and report (no Ray)."""
import json

import numpy as np
import pytest
import yaml

from esc_common.validation import ConfigError
from esc_evaluation.campaign_report import wilson
from esc_evaluation.campaign_run import code_version, execute, resolve, run_id
from esc_evaluation.campaign_spec import expand, load_spec, parse_spec
from esc_evaluation.ray_reaper import descendants

BASE = {'schema': 'esc_campaign/1', 'name': 't', 'seed': 1,
        'families': [{'scenario': 'paper_low_mu_slalom_brake'}]}


def spec(**changes):
    return parse_spec(yaml.safe_load(yaml.safe_dump({**BASE, **changes})))


@pytest.mark.parametrize(('changes', 'named'), [
    ({'factors': {'friction': {'values': [0.3]}}}, "unknown factor 'friction'"),
    ({'factors': {'mu': {'range': [0.9, 0.2]}}}, 'factors.mu.range'),
    ({'factors': {'mu': {'range': [0.0, 0.5]}}}, 'factors.mu.range[0]'),
    ({'factors': {'mu': {'range': [0.2, 0.5]}}, 'design': {'kind': 'grid'}}, 'factors.mu.levels'),
    ({'factors': {'noise': {'values': ['loud']}}}, 'factors.noise.values[0]'),
    ({'variants': ['proposed', 'fuzzy']}, "variants: 'fuzzy'"),
    ({'design': {'kind': 'saltelli', 'samples': 6}}, 'design.samples'),
    ({'families': [{'scenario': 'no_such_manoeuvre'}]}, 'families[0].scenario'),
    ({'families': [{'scenario': 'iso3888_2_double_lane_change', 'directions': ['left', 'right']}]},
     'cannot be mirrored'),
    ({'families': [{'scenario': 'moderate_lane_change', 'factors': {'amplitude_A': {'values': [2.0]}}}]},
     'amplitude_A applies to fmvss126_sine_with_dwell only'),
    ({'families': [{'scenario': 'split_mu_straight_brake', 'factors': {'mu': {'values': [0.5]}}}]},
     'has no road.mu'),
    ({'families': [{'scenario': 'moderate_lane_change', 'speed': 3}]}, "unknown field(s) ['speed']"),
    ({'families': [{'scenario': 'moderate_lane_change', 'directions': []}]}, 'families[0].directions'),
    ({'families': [{'scenario': 'moderate_lane_change', 'directions': ['left', 'left']}]}, 'each once'),
    ({'variants': ['proposed', 'proposed']}, 'each variant once'),
    ({'factors': {'vehicle': {'values': ['no_such_car']}}}, 'factors.vehicle.values[0]'),
])
def test_a_bad_spec_is_refused_naming_the_field(changes, named):
    with pytest.raises(ConfigError) as err:
        spec(**changes)
    assert named in str(err.value)


def test_grid_crosses_levels_directions_and_variants():
    s = spec(design={'kind': 'grid'}, variants=['proposed', 'none'],
             factors={'mu': {'range': [0.2, 0.6], 'levels': 3},
                      'vehicle': {'values': ['d_class_sedan', 'mid_size_suv']}},
             families=[{'scenario': 'paper_low_mu_slalom_brake', 'directions': ['left', 'right']}])
    runs = expand(s)
    assert len(runs) == 3 * 2 * 2 * 2
    assert {r['factors']['mu'] for r in runs} == {0.2, 0.4, 0.6}
    right = [r for r in runs if r['direction'] == 'right']
    assert all(r['scenario_overrides']['driver.steering.direction'] == 'right' for r in right)
    # paired: the variants of one point and direction have the same inputs otherwise
    assert runs[0]['factors'] == runs[1]['factors'] and runs[0]['variant'] != runs[1]['variant']


def test_sampling_designs_are_seeded_and_saltelli_has_its_matrices():
    factors = {'mu': {'range': [0.2, 1.0]}, 'mass': {'range': [0.8, 1.2]}}
    a = expand(spec(design={'kind': 'sobol', 'samples': 4}, factors=factors))
    b = expand(spec(design={'kind': 'sobol', 'samples': 4}, factors=factors))
    c = expand(spec(design={'kind': 'sobol', 'samples': 4}, factors=factors, seed=2))
    assert a == b and a != c
    assert all(0.2 <= r['factors']['mu'] <= 1.0 for r in a)
    saltelli = expand(spec(design={'kind': 'saltelli', 'samples': 4}, factors=factors))
    assert len(saltelli) == 4 * (2 + 2)
    assert {r['design']['saltelli_matrix'] for r in saltelli} == {'A', 'B', 'AB'}


def test_split_mu_mirror_swaps_the_sides():
    s = spec(families=[{'scenario': 'split_mu_straight_brake', 'directions': ['left', 'right'],
                        'factors': {'split_mu': {'values': [[0.9, 0.2]]}}}])
    left, right = expand(s)
    assert left['scenario_overrides']['road.split_mu'] == {'left': 0.9, 'right': 0.2}
    assert right['scenario_overrides']['road.split_mu'] == {'left': 0.2, 'right': 0.9}


def test_the_shipped_specs_load_and_release_has_at_least_5000_runs():
    assert 15 <= len(expand(load_spec('ci'))) <= 30
    assert len(expand(load_spec('release'))) >= 5000


def test_a_row_is_keyed_by_its_resolved_inputs_and_a_broken_car_is_a_row_with_its_error(tmp_path):
    s = spec(factors={'mass': {'values': [1.1]}})
    version = code_version()
    inputs = resolve(expand(s)[0], s, version)
    assert inputs['plant_vehicle']['body']['mass'] == pytest.approx(1.1 * 1530.0)
    assert inputs['esc_vehicle']['body']['mass'] == 1530.0       # the ESC keeps the nominal file
    assert run_id(inputs) == run_id(json.loads(json.dumps(inputs)))
    assert run_id(inputs) != run_id({**inputs, 'code_version': 'other'})
    broken = json.loads(json.dumps(inputs))
    broken['plant_vehicle']['body']['yaw_inertia'] = -5.0
    row = execute(broken)
    assert 'body.yaw_inertia' in row['error'] and 'passed' not in row


def test_wilson_interval():
    low, high = wilson(8, 10)
    assert low == pytest.approx(0.490, abs=1e-3) and high == pytest.approx(0.943, abs=1e-3)
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0


def test_the_reaper_finds_every_descendant():
    table = {1: (0, 'a'), 10: (1, 'b'), 11: (10, 'c'), 12: (11, 'd'), 20: (1, 'e')}
    assert descendants(10, table) == {11: 'c', 12: 'd'}


def test_normal_driving_is_relative_to_the_road_under_the_car():
    """A moment at 0.15 g counts as braking in normal driving on dry asphalt, not on mu 0.2
    (0.5 mu g = 0.1 g); the command for the last sample (no step applies it) is left out."""
    from esc_evaluation.campaign_metrics import row_metrics
    from esc_evaluation.run_data import RunData
    n = 11
    time_s = np.arange(n) * 0.02
    inputs = {'criteria': {'peak_abs_beta_deg': 10.0, 'fmvss': True}, 'normal_driving': True}

    def run(mu: float) -> dict:
        truth = {'beta': np.zeros(n), 'vx': np.full(n, 20.0), 'vy': np.zeros(n), 'yaw_rate': np.zeros(n),
                 'ay': np.full(n, 0.15 * 9.81), 'mu': np.full((n, 4), mu), 'x': np.arange(n) * 0.4,
                 'y': np.zeros(n)}
        command = {'step': np.arange(n), 'mz': np.r_[np.zeros(n - 2), 100.0, 500.0],
                   'yaw_rate_desired': np.zeros(n), 'beta_desired': np.zeros(n), 'mode': np.zeros(n)}
        return row_metrics(RunData(time_s, truth, {}, command, None), inputs, None)
    dry, icy = run(1.0), run(0.2)
    assert dry['steps_active_in_normal_driving'] == 1 and not dry['passed']
    assert dry['peak_abs_mz'] == 100.0          # the last sample's 500 N m applies to no step
    assert icy['steps_active_in_normal_driving'] == 0 and icy['passed']


def test_sobol_indices_from_a_saltelli_design_rank_the_factor_that_matters():
    from esc_evaluation.campaign_report import sobol
    s = spec(design={'kind': 'saltelli', 'samples': 64},
             factors={'mu': {'range': [0.2, 1.0]}, 'mass': {'range': [0.8, 1.2]}})
    rows = []
    for r in expand(s):
        beta = 10.0 * (1.0 - r['factors']['mu']) + 0.1 * r['factors']['mass']
        rows.append({'family': r['family'], 'variant': r['variant'], 'direction': r['direction'],
                     'error': '', 'peak_abs_beta_deg': beta,
                     'inputs': json.dumps({'design': r['design'], 'factors': r['factors']})})
    table = {line.split('|')[3].strip(): float(line.split('|')[4]) for line in sobol(rows)}
    assert table['mu'] > 0.9 and table['mass'] < 0.05


def test_the_code_version_covers_code_not_specs_or_tests(tmp_path):
    pkg = tmp_path / 'esc_x'
    for folder in ('esc_x', 'campaigns', 'test', 'config'):
        (pkg / folder).mkdir(parents=True)
    (pkg / 'esc_x' / 'core.py').write_text('A = 1\n')
    (pkg / 'config' / 'x.yaml').write_text('a: 1\n')
    before = code_version(tmp_path)
    (pkg / 'campaigns' / 'more.yaml').write_text('families: []\n')
    (pkg / 'test' / 'test_core.py').write_text('def test(): pass\n')
    assert code_version(tmp_path) == before
    (pkg / 'config' / 'x.yaml').write_text('a: 2\n')
    assert code_version(tmp_path) != before
