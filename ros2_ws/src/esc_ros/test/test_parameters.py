"""Parameter checks without a ROS graph: the cores' ordered pairs and low/high pairs are
refused by from_mapping when inverted, and a node's command line is read as rcl reads it
(-p rules, params-file sections for this node vs shared /** sections, misspelt names)."""
import dataclasses

import pytest
import yaml

from esc_common.config import load_config
from esc_common.validation import ConfigError
from esc_coordinator.coordinator import CoordinatorConfig
from esc_estimators.state_estimator import EstimatorConfig
from esc_estimators.tire_identifier import IdentifierConfig
from esc_ros.node_cli import given_parameters, parse_ros_args, undeclared, value_problem
from esc_supervisor.supervisor import SupervisorConfig

CONFIGS = [(EstimatorConfig, 'esc_estimators', 'estimator.yaml', 'estimator'),
           (IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml', 'tire_identifier'),
           (SupervisorConfig, 'esc_supervisor', 'supervisor.yaml', 'supervisor'),
           (CoordinatorConfig, 'esc_coordinator', 'coordinator.yaml', 'coordinator')]
INVERTED = [
    (1, {'mu_bounds': [1.3, 0.1]}, r'mu_bounds: \[1.3, 0.1\] is not a \[low, high\] pair'),
    (1, {'stiffness_bounds': [3.0, 0.3]}, r'stiffness_bounds: \[3.0, 0.3\] is not a \[low, high\]'),
    (1, {'mu_bounds': [0.1, 0.5, 1.3]}, r'mu_bounds: \[0.1, 0.5, 1.3\] is not a \[low, high\] pair'),
    (1, {'bent_ratio': 0.9}, r'bent_ratio: 0.9 is not at most linear_ratio \(0.85\)'),
    (0, {'linear_utilisation': 0.85}, r'linear_utilisation: 0.85 is not below saturated_utilisation'),
    (2, {'deactivation_utilisation': 1.0}, r'deactivation_utilisation: 1.0 is not at most activation'),
    (2, {'yaw_error_off': 0.2}, r'yaw_error_off: 0.2 is not at most yaw_error_on \(0.1\)'),
    (2, {'beta_error_off': 0.06}, r'beta_error_off: 0.06 is not at most beta_error_on \(0.05\)'),
]


@pytest.mark.parametrize('index, change, message', INVERTED)
def test_inverted_pairs_are_refused_naming_both_fields(index, change, message):
    cls, package, filename, node = CONFIGS[index]
    with pytest.raises(ConfigError, match=message):
        load_config(cls, package, filename, node, change)


def test_equal_ends_are_allowed_where_the_core_allows_them():
    load_config(IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml', 'tire_identifier',
                {'mu_bounds': [0.5, 0.5], 'bent_ratio': 0.85})
    load_config(SupervisorConfig, 'esc_supervisor', 'supervisor.yaml', 'supervisor',
                {'yaw_error_off': 0.1})


@pytest.mark.parametrize('cls', [c for c, *_ in CONFIGS])
def test_pair_declarations_name_fields_of_the_same_kind(cls):
    """Every ``below`` partner exists with the same type; every ``ordered`` field is a list."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    hints = {f.name: f.type for f in fields.values()}
    for f in fields.values():
        other = f.metadata.get('below')
        if other:
            assert other in fields and hints[other] == hints[f.name], (f.name, other)
        if f.metadata.get('ordered'):
            assert 'tuple' in str(hints[f.name]) or 'list' in str(hints[f.name]), f.name


def test_ros_args_are_split_into_rules_files_and_remaps():
    ros = parse_ros_args(['--ros-args', '-p', 'horizon:=8', '--params-file', 'a.yaml', '-r',
                          '__ns:=/car1', '-p', 'supervisor:variant:=off', '--log-level', 'warn'])
    assert ros.params == [('', 'horizon', '8'), ('supervisor', 'variant', 'off')]
    assert ros.files == ['a.yaml'] and ros.remaps == {'__ns': '/car1'} and not ros.own
    assert parse_ros_args(['--help']).wants_help and parse_ros_args(['x']).own == ['x']


def test_a_value_the_shell_split_is_joined_and_reported():
    ros = parse_ros_args(['--ros-args', '-p', 'scenario_overrides:={driver.steering.amplitude_deg:',
                          '180}'])
    assert ros.params == [('', 'scenario_overrides', '{driver.steering.amplitude_deg: 180}')]
    assert parse_ros_args(['--ros-args', '-p', 'a:=1', '--params-file', 'f.yaml', 'b']).params == [
        ('', 'a', '1')]                        # a stray word after another rule: rcl reports it
    problem = value_problem('scenario_overrides', ros.params[0][2], split=True)
    assert "-p \"scenario_overrides:='{driver.steering.amplitude_deg: 180}'\"" in problem


@pytest.mark.parametrize('text, message', [('{a: 1', 'is not valid YAML'),
                                           ('{a: 1}', 'is a YAML mapping'),
                                           ('[1, 2.0]', 'mixes item types'),
                                           ('8', ''), ("'{a: 1}'", '')])
def test_values_rcl_would_refuse_are_found_first(text, message):
    problem = value_problem('p', text)
    assert (message in problem) if message else problem == ''


def test_own_sections_count_and_shared_sections_do_not(tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text(yaml.safe_dump({
        '/**': {'ros__parameters': {'use_sim_time': True, 'not_mine': 1}},
        '/**/supervisor': {'ros__parameters': {'also_shared': 1}},
        'supervisor': {'ros__parameters': {'horizn': 4, 'nested': {'depth': 1}}},
        '/car1/supervisor': {'ros__parameters': {'hold_tme': 0.3}},
        'estimator': {'ros__parameters': {'period': 0.02}}}))
    ros = parse_ros_args(['--ros-args', '--params-file', str(path), '-p', 'estimator:x:=1',
                          '-p', 'mu:=0.5'])
    given = given_parameters(ros, 'supervisor', '/car1')
    assert set(given) == {'horizn', 'nested.depth', 'hold_tme', 'mu'}
    found = dict(undeclared(given, ['horizon', 'hold_time', 'mu', 'use_sim_time']))
    assert found == {'horizn': 'horizon', 'nested.depth': None, 'hold_tme': 'hold_time'}
    assert undeclared(['qos_overrides./clock.publisher.depth'], ['mu']) == []
