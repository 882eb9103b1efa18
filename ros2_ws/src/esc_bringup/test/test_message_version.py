"""A message of another esc_interfaces version is refused on every subscription of every
node: one ERROR diagnostic a second per topic names the topic, the version got and the one
expected, and the message is not used. In-process, without a graph: the nodes are built
and their subscription callbacks called directly."""
import domain_coordinator
import pytest
import rclpy

from esc_common import topics
from esc_coordinator.coordinator_node import CoordinatorNode
from esc_estimators.estimator_node import EstimatorNode
from esc_estimators.tire_identifier_node import TireIdentifierNode
from esc_plant_sim.plant_sim_node import PlantSimNode
from esc_ros.ros_node import ERROR, StopFlag
from esc_supervisor.supervisor_node import SupervisorNode

#: node class -> the topics it subscribes
NODES = {EstimatorNode: {topics.SENSORS, topics.TIRE_PARAMETERS},
         TireIdentifierNode: {topics.VEHICLE_STATE},
         SupervisorNode: {topics.VEHICLE_STATE, topics.TIRE_PARAMETERS},
         CoordinatorNode: {topics.SENSORS, topics.VEHICLE_STATE, topics.YAW_MOMENT,
                           topics.TIRE_PARAMETERS},
         PlantSimNode: {topics.BRAKE_COMMAND}}


@pytest.fixture(scope='module')
def ros():
    with domain_coordinator.domain_id() as domain:
        rclpy.init(args=[], domain_id=domain)
        try:
            yield
        finally:
            rclpy.try_shutdown()


def held(node) -> int:
    """Inputs the node holds: an ESC node's step inputs, the plant's brake commands."""
    if isinstance(node, PlantSimNode):
        return len(node._commands)
    return sum(len(table) for table in node.inputs.by_topic.values())


@pytest.mark.parametrize('factory', list(NODES), ids=lambda f: f.__name__)
def test_a_message_of_another_version_is_refused_with_an_error_naming_it(ros, factory):
    node = factory(StopFlag())
    try:
        reports = []
        node.diag.publish = lambda stamp, level, message, values: reports.append(
            (level, message, values))
        subscriptions = list(node.subscriptions)
        assert {s.topic_name.lstrip('/') for s in subscriptions} == NODES[factory]
        for sub in subscriptions:
            topic, version = sub.topic_name.lstrip('/'), sub.msg_type.VERSION
            msg = sub.msg_type(version=version + 1, step=0)
            before = len(reports)
            sub.callback(msg)
            sub.callback(msg)                 # within a second: dropped, not reported again
            assert len(reports) == before + 1, reports[before:]
            level, message, values = reports[-1]
            assert level == ERROR
            assert message.startswith(f'{topic}: message version {version + 1}, '
                                      f'expected {version}; dropped')
            assert (values['topic'], values['version'], values['expected_version']) == \
                (topic, version + 1, version)
        assert held(node) == 0
    finally:
        node.destroy_node()
