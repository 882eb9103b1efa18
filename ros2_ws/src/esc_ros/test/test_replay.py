"""Bag replay regression: the committed reference bag's sensor stream, replayed into a
fresh estimator, tire identifier and supervisor, must give the recorded outputs again.

Tolerance: 1e-9 of each signal's range. A deliberate change of the ESC's numbers needs
scripts/make_reference_bag and a commit of the new bag, saying why.
"""
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
import yaml

from esc_bringup.bus_testing import isolated_domain, node_env, start_node, wait_for_graph
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.stack_processes import LOCKSTEP_INPUT_TIMEOUT_S
from esc_common import topics
from esc_ros.bag_analysis import bag_series
from esc_ros.replay import main as replay

pytestmark = pytest.mark.bus
REFERENCE = Path(__file__).resolve().parents[4] / 'bags' / 'reference' / 'high_mu_proposed'
TOLERANCE = 1e-9
CHECKS = {
    topics.VEHICLE_STATE: ('vx', 'vy', 'beta', 'yaw_acceleration', 'fx', 'fy_front', 'fy_rear',
                           'fz', 'slip_ratio', 'slip_angle'),
    topics.TIRE_PARAMETERS: ('c_front', 'c_rear', 'mu', 'confidence'),
    topics.YAW_MOMENT: ('mz', 'mz_desired', 'yaw_rate_desired', 'beta_desired', 'mode'),
}


def test_replayed_sensors_reproduce_the_recorded_estimates_and_commands(tmp_path):
    assert (REFERENCE / 'metadata.yaml').is_file(), 'run scripts/make_reference_bag'
    bag = tmp_path / 'replayed'
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        start_node(sup, 'esc_ros', 'recorder', domain,
                   {'output': str(bag), 'topics': list(CHECKS)}, 'recorder.yaml')
        # replay does not wait for the chain: the lockstep input timeout keeps a loaded
        # machine from turning a late identifier answer into a different estimate
        wait = {'input_timeout_s': LOCKSTEP_INPUT_TIMEOUT_S}
        start_node(sup, 'esc_estimators', 'estimator', domain, wait, 'estimator.yaml')
        start_node(sup, 'esc_estimators', 'tire_identifier', domain, wait, 'tire_identifier.yaml')
        start_node(sup, 'esc_supervisor', 'supervisor', domain, {'variant': 'proposed', **wait},
                   'supervisor.yaml')
        # every output has its readers (identifier, supervisor, recorder) before playback
        assert wait_for_graph(domain, {'/esc/vehicle_state': (1, 3),
                                       '/esc/tire_parameters': (1, 3),
                                       '/esc/yaw_moment_command': (1, 1)})
        replay = subprocess.run(
            [sys.executable, '-m', 'esc_ros.replay', str(REFERENCE), '--topics',
             topics.absolute(topics.SENSORS), '--rate', '4'],
            env=node_env(domain), capture_output=True, text=True, timeout=120)
        assert replay.returncode == 0, replay.stderr[-2000:]
        for name in ('supervisor', 'tire_identifier', 'estimator', 'recorder'):
            assert sup.stop(name) == 0, name
    for topic, fields in CHECKS.items():
        assert drifts(bag_series(bag, topic, fields), bag_series(REFERENCE, topic, fields),
                      fields) == [], topic


def drifts(new: dict, old: dict, fields) -> list[str]:
    """Fields whose largest difference exceeds TOLERANCE x their range (and step gaps)."""
    if not np.array_equal(new['step'], old['step']):
        return ['step']
    out = []
    for f in fields:
        span = max(float(np.max(np.abs(old[f]))), 1e-12)
        drift = float(np.max(np.abs(new[f].astype(float) - old[f].astype(float))))
        if drift > TOLERANCE * span:
            out.append(f'{f} drifted by {drift:.3e}')
    return out


def test_the_comparison_catches_a_small_drift():
    fields = CHECKS[topics.YAW_MOMENT]
    old = bag_series(REFERENCE, topics.YAW_MOMENT, fields)
    new = {k: v.copy() for k, v in old.items()}
    assert drifts(new, old, fields) == []
    new['mz'][200] += 1e-3                           # one thousandth of a newton metre
    assert drifts(new, old, fields) == [drifts(new, old, fields)[0]]
    assert drifts(new, old, fields)[0].startswith('mz drifted')
    new = {k: v[1:] for k, v in old.items()}
    assert drifts(new, old, fields) == ['step']


def test_replay_refuses_a_bag_of_another_message_version(tmp_path, capsys):
    """Its CDR bytes would not decode as today's type: say so before publishing anything."""
    store = get_typestore(Stores.ROS2_JAZZY)
    msgtype = 'esc_interfaces/msg/BrakeCommand'
    store.register(get_types_from_msg('std_msgs/Header header\nuint64 step\n', msgtype))
    bag = tmp_path / 'old'
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        writer.add_connection(topics.absolute(topics.BRAKE_COMMAND), msgtype, typestore=store)
    assert replay([str(bag)]) == 2
    assert 'other message definitions' in capsys.readouterr().err
    assert replay([str(tmp_path / 'nothing')]) == 2
    assert 'not a rosbag2 directory' in capsys.readouterr().err


def test_the_reference_bag_names_a_clean_commit():
    """scripts/make_reference_bag refuses a dirty tree; the committed bag must say so too."""
    params = yaml.safe_load((REFERENCE / 'run_parameters.yaml').read_text())
    assert params['git_describe'] and not params['git_describe'].endswith('-dirty'), params
