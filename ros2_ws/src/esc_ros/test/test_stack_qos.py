"""The stack's QoS (esc_ros.ros_node): what a publisher sent before a reader's side of
discovery completed reaches the recorder from the publisher's history, and never an
ESC node's reader. A recorder started after the first ten steps stands in for a
recorder whose matching finished late (the race one CI series hit: step 0 missing)."""
import os
import signal
import time

import numpy as np
import pytest

from esc_bringup.bus_testing import InProcessNode, isolated_domain, wait_until
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.stack_processes import executable, node_env, ros_args
from esc_common import topics
from esc_ros.bag_analysis import bag_series

pytestmark = pytest.mark.bus
EARLY = 10                 # steps sent before any reader exists
LATER = 10                 # steps sent once the recorder and the ESC-side reader matched


def test_the_recorder_gets_history_and_an_esc_reader_does_not(tmp_path):
    from esc_interfaces.msg import SensorData
    from esc_ros.ros_node import publisher_qos, stack_qos
    got: list[int] = []
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup, \
            InProcessNode('plant_stand_in', domain) as host:
        pub = host.node.create_publisher(SensorData, topics.SENSORS, publisher_qos())
        for step in range(EARLY):
            pub.publish(SensorData(step=step, version=SensorData.VERSION))
        host.node.create_subscription(SensorData, topics.SENSORS,
                                      lambda msg: got.append(msg.step), stack_qos())
        sup.start('recorder', [executable('esc_ros', 'recorder'),
                               *ros_args({'output': str(tmp_path / 'bag'), 'topics': [topics.SENSORS]})],
                  node_env(domain))
        assert wait_until(lambda: pub.get_subscription_count() == 2, 30), \
            f'the recorder never matched; logs in {tmp_path / "logs"}'
        for step in range(EARLY, EARLY + LATER):
            pub.publish(SensorData(step=step, version=SensorData.VERSION))
        assert wait_until(lambda: len(got) >= LATER, 10)
        time.sleep(1.0)        # the recorder's own side of matching, and its history request
        os.killpg(sup.processes['recorder'].process.pid, signal.SIGINT)
        assert wait_until(lambda: (tmp_path / 'bag' / 'metadata.yaml').exists(), 30)
    assert got == list(range(EARLY, EARLY + LATER))
    assert np.array_equal(bag_series(tmp_path / 'bag', topics.SENSORS, ())['step'],
                          np.arange(EARLY + LATER))
