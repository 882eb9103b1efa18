"""The committed Foxglove layout (foxglove/esc.json) without a browser: every message
path it names resolves against the installed .msg definitions and ends at a number
where a panel plots it; the panels the ESC needs are there; a wrong path is refused
naming what is wrong. The ros2msg schemas the bridge advertises decode the stack's CDR
with nothing else (mcap_ros2), and the bridge's decimation and stamps."""
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
import pytest
from rclpy.serialization import serialize_message

from esc_common import topics
from esc_ros.bag_io import plain, typestore
from esc_ros.bridge_topics import BridgeTopic
from esc_ros.layout_figure import default_layout, panel_order
from esc_ros.layout_paths import check_layout, layout_paths, load_layout, split_path
from esc_ros.msg_definitions import dependencies, fields, ros2msg_schema
from esc_ros.ros_node import message_class

STACK = {topics.absolute(t): type_name for t, type_name in topics.STACK_TOPICS.items()}
LAYOUT = load_layout(default_layout())
#: what the ESC's view must show (issue: beta/beta_d, r/r_d, M_z/M_z,d, pressures driver vs
#: ESC, slips, mu and C_f/C_r vs truth, the X-Y path, mode and saturation, diagnostics, pose)
REQUIRED = {
    '/esc/plant/truth.beta', '/esc/yaw_moment_command.beta_desired',
    '/esc/plant/truth.yaw_rate', '/esc/yaw_moment_command.yaw_rate_desired',
    '/esc/yaw_moment_command.mz', '/esc/yaw_moment_command.mz_desired',
    '/esc/brake_command.driver_pressure', *(f'/esc/brake_command.esc_pressure[{i}]' for i in range(4)),
    *(f'/esc/plant/truth.slip_ratio[{i}]' for i in range(4)),
    '/esc/tire_parameters.mu', '/esc/plant/truth.mu[0]',
    '/esc/tire_parameters.c_front', '/esc/tire_parameters.c_rear',
    '/esc/plant/truth.cornering_stiffness[0]', '/esc/plant/truth.cornering_stiffness[1]',
    '/esc/plant/truth.x', '/esc/plant/truth.y',
    '/esc/yaw_moment_command.mode', '/esc/yaw_moment_command.saturation_reason',
    '/diagnostics', '/esc/plant/pose'}


def test_every_path_of_the_layout_resolves_against_the_installed_definitions():
    assert check_layout(LAYOUT, STACK) == []
    assert REQUIRED <= {p.path for p in layout_paths(LAYOUT)}


def test_the_layout_tree_holds_every_panel_once():
    assert sorted(panel_order(LAYOUT['layout'])) == sorted(LAYOUT['configById'])


@pytest.mark.parametrize('path, said', [
    ('/esc/plant/truth.bta', "has no field 'bta'"),
    ('/esc/plant/truth.mu[4]', 'past the end of mu[4]'),
    ('/esc/plant/truth.mu', 'is not a number'),
    ('/esc/plant/truth.header.frame_id', 'is not a number'),
    ('/esc/plant/truth.beta[0]', 'not an array'),
    ('/diagnostics.status.level', 'is an array: index it first'),
    ('/esc/nothing.x', 'topic /esc/nothing is not one of'),
    ('/esc/plant/truth.beta{x==1}', 'cannot read'),
])
def test_a_wrong_path_is_refused_naming_what_is_wrong(path, said):
    layout = {'configById': {'Plot!p': {'paths': [{'value': path}]}}}
    problems = check_layout(layout, STACK)
    assert len(problems) == 1 and said in problems[0] and path in problems[0], problems


def test_deep_paths_resolve():
    layout = {'configById': {'Plot!p': {'paths': [{'value': '/diagnostics.status[0].level'},
                                                  {'value': '/esc/plant/pose.pose.orientation.z'}]}}}
    assert check_layout(layout, STACK) == []
    assert split_path('/esc/plant/truth.fz[2]') == ('/esc/plant/truth', ['fz', 2])


def sample(type_name: str):
    """A message of ``type_name`` with a non-default value in every plain float field, a
    stamp and frame, and (for diagnostics) one status with a key-value."""
    msg = message_class(type_name)()
    for field in fields(type_name):
        if field.array is None and isinstance(getattr(msg, field.name), float):
            setattr(msg, field.name, 1.25)
    if hasattr(msg, 'header'):
        msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = 3, 7, 'map'
    if type_name == 'rosgraph_msgs/msg/Clock':
        msg.clock.sec = 5
    if type_name == 'geometry_msgs/msg/PoseStamped':
        msg.pose.position.x, msg.pose.orientation.w = 1.5, 0.5
    if type_name == 'diagnostic_msgs/msg/DiagnosticArray':
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
        msg.status = [DiagnosticStatus(level=DiagnosticStatus.WARN, name='n', message='m',
                                       values=[KeyValue(key='k', value='v')])]
    return msg


def normal(value):
    """plain() of either decoder, bytes of one byte as the integer the other gives."""
    if isinstance(value, dict):
        return {k: normal(v) for k, v in value.items()}
    if isinstance(value, list):
        return [normal(v) for v in value]
    if isinstance(value, bytes) and len(value) == 1:
        return value[0]
    return value.item() if hasattr(value, 'item') else value


@pytest.mark.parametrize('topic', sorted(STACK))
def test_the_advertised_schema_alone_decodes_the_stack_s_cdr(topic):
    """mcap_ros2 with only the advertised ros2msg schema decodes rclpy's CDR to what
    rosbags' own (independent) Jazzy types decode, every field, nested ones included."""
    type_name = STACK[topic]
    cdr = serialize_message(sample(type_name))
    schema = Schema(id=1, name=type_name, encoding='ros2msg', data=ros2msg_schema(type_name).encode())
    decoded = DecoderFactory().decoder_for('cdr', schema)(cdr)
    reference = typestore().deserialize_cdr(cdr, type_name)
    assert normal(plain(decoded)) == normal(plain(reference)), topic
    assert normal(plain(decoded))['header' if hasattr(decoded, 'header') else 'clock' if
                                  hasattr(decoded, 'clock') else 'status'] not in ({}, [])


def test_schemas_carry_every_dependency_once():
    deps = dependencies('diagnostic_msgs/msg/DiagnosticArray')
    assert deps == ['std_msgs/msg/Header', 'builtin_interfaces/msg/Time',
                    'diagnostic_msgs/msg/DiagnosticStatus', 'diagnostic_msgs/msg/KeyValue']
    text = ros2msg_schema('diagnostic_msgs/msg/DiagnosticArray')
    assert [line for line in text.splitlines() if line.startswith('MSG: ')] == \
        ['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time', 'MSG: diagnostic_msgs/DiagnosticStatus',
         'MSG: diagnostic_msgs/KeyValue']


def test_decimation_serves_the_first_and_every_nth_at_its_header_stamp():
    from std_msgs.msg import String

    from esc_interfaces.msg import SensorData
    served = BridgeTopic('/esc/sensors', 'esc_interfaces/msg/SensorData', every=3)
    times = []
    for step in range(7):
        msg = SensorData(step=step)
        msg.header.stamp.sec, msg.header.stamp.nanosec = step, 5
        times.append(served.take(serialize_message(msg), lambda: -1))
    assert times == [5, None, None, 3_000_000_005, None, None, 6_000_000_005]
    assert (served.received, served.sent) == (7, 3)
    plain = BridgeTopic('/note', 'std_msgs/msg/String')
    assert plain.take(serialize_message(String(data='x')), lambda: 42) == 42    # no stamp: now
