"""The Foxglove bridge on the bus: a WebSocket client (Python websockets, the Foxglove
protocol's subprotocol) sees every stack topic advertised with its installed ros2msg
schema, and what it receives (at least 95 % of every topic), decoded with that schema
alone, is the run's bag message for message; namespaces keep two cars apart, topics
that appear later are served, clients reconnect; run_stack --foxglove and replay
--foxglove run with it, nothing lost."""
from pathlib import Path
import subprocess
import threading
import time

from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
import pytest

from esc_bringup.bus_testing import (
    InProcessNode,
    free_port,
    free_ports,
    isolated_domain,
    start_node,
    wait_until,
)
from esc_bringup.foxglove_client import FoxgloveClient
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.run_stack import run_once
from esc_bringup.stack_processes import ESC_NODES, executable, node_env, params_file, ros_args
from esc_common import topics
from esc_ros.bag_io import counts_and_messages, plain
from esc_ros.msg_definitions import ros2msg_schema

pytestmark = pytest.mark.bus
ROOT = Path(__file__).resolve().parents[4]
STACK = {topics.absolute(t): type_name for t, type_name in topics.STACK_TOPICS.items()}
#: the bridge started by the test is one more reader of every topic
VIEWER = {name: {'extra_readers': 1} for _, name, _ in ESC_NODES} | {'plant_sim': {'extra_readers': 1}}


def decoder(channel: dict):
    schema = Schema(id=channel['id'], name=channel['schemaName'], encoding=channel['schemaEncoding'],
                    data=channel['schema'].encode())
    return DecoderFactory().decoder_for(channel['encoding'], schema)


def raw_bag(bag) -> dict[str, list[tuple[int, bytes]]]:
    from mcap.reader import make_reader
    out: dict[str, list[tuple[int, bytes]]] = {}
    with next(bag.glob('*.mcap')).open('rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages():
            out.setdefault(channel.topic, []).append((message.log_time, message.data))
    return out


def test_a_viewer_receives_the_bag_message_for_message(tmp_path):
    """The foxglove_bridge node, started before the stack, serves the run's bag."""
    port = free_port()
    bag = tmp_path / 'bag'
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup:
        start_node(sup, 'esc_ros', 'foxglove_bridge', domain,
                   {'port': port, 'depth': 1000, 'message_backlog': 100000},
                   'foxglove_bridge.yaml')
        with FoxgloveClient(port) as client:
            assert client.subscribed.wait(30), client.received.error or 'nothing advertised'
            code, summary = run_once('paper_high_mu_turn_brake', 'proposed', 'lockstep', bag,
                                     domain, {}, extra=VIEWER)
            assert code == 0 and summary['lost_messages'] == {}
            wanted = recorded_count(bag)
            wait_until(lambda: len(client.received.messages) >= wanted, 20)
        assert sup.stop('foxglove_bridge') == 0
    # of /diagnostics only those stamped after step 0: a node's start-up status (stamped
    # 0) may go out before the bridge's reader matched it (the recorder's transient-local
    # reader fetches it from the writer's history)
    check_view(client.received, bag, share=0.95, diagnostics_from_step_0=False)


def test_the_recorder_serves_the_run_live(tmp_path):
    """run_stack --foxglove: the recorder serves what it records, no reader more on the
    bus; with foxglove_wait_s the run starts once the client reads, so it gets every
    message of the bag, the start-up diagnostics included."""
    port = free_port()
    bag = tmp_path / 'bag'
    with isolated_domain() as domain, FoxgloveClient(port) as client:
        code, summary = run_once('paper_high_mu_turn_brake', 'proposed', 'lockstep', bag, domain,
                                 {}, extra={'recorder': {'foxglove_wait_s': 15.0,
                                                         'foxglove_message_backlog': 100000}},
                                 foxglove_port=port)
        assert code == 0 and summary['lost_messages'] == {}, summary
        wanted = recorded_count(bag)
        assert wait_until(lambda: len(client.received.messages) >= wanted, 20)
    assert 'foxglove_bridge' not in summary['exit_codes']
    check_view(client.received, bag, share=1.0, diagnostics_from_step_0=True)


def recorded_count(bag: Path) -> int:
    return sum(len(v) for v in raw_bag(bag).values())


def check_view(got, bag: Path, share: float, diagnostics_from_step_0: bool) -> None:
    """What the client ``got`` is the bag's: every stack topic advertised with its
    installed schema, each payload the recorded bytes at the same stamp and, decoded with
    the advertised schema alone, the bag's message; at least ``share`` of each topic
    (of /diagnostics only those after step 0 unless ``diagnostics_from_step_0``); the
    server's times the /clock stamps."""
    recorded = raw_bag(bag)
    assert 'time' in got.server_info['capabilities']
    channels = {c['topic']: c for c in got.channels.values()}
    assert set(channels) == set(STACK)
    for topic, channel in channels.items():
        assert (channel['schemaName'], channel['schemaEncoding'], channel['encoding']) == \
            (STACK[topic], 'ros2msg', 'cdr'), topic
        assert channel['schema'] == ros2msg_schema(STACK[topic]), topic
    _, decoded_bag = counts_and_messages(bag, list(STACK))
    in_bag: dict[tuple[str, int], list] = {}
    for topic, stamp, msg in decoded_bag:
        in_bag.setdefault((topic, stamp), []).append(plain(msg))
    by_stamp = {(t, s): [d for s2, d in v if s2 == s] for t, v in recorded.items() for s, _ in v}
    received = got.by_topic()
    for topic, frames in received.items():
        decode = decoder(channels[topic])
        for stamp, payload in frames:
            assert payload in by_stamp[topic, stamp], (topic, stamp)        # the bytes as recorded
            assert plain(decode(payload)) in in_bag[topic, stamp], (topic, stamp)
    for topic, messages in recorded.items():
        early = topic == topics.DIAGNOSTICS and not diagnostics_from_step_0
        wanted = [p for t, p in messages if t > 0 or not early]
        got_here = [p for t, p in received.get(topic, []) if t > 0 or not early]
        assert share * len(wanted) <= len(got_here) <= len(wanted), (topic, len(got_here), len(wanted))
    clock = [stamp for stamp, _ in recorded[topics.CLOCK]]                  # time follows /clock
    assert set(got.times) <= set(clock) and len(got.times) >= share * len(clock)


def test_namespaces_late_topics_and_reconnects(tmp_path):
    """Two bridges in /car1 and /car2; only car 1 publishes. A client of car 1 reads,
    leaves, a second one connects and reads; a topic that appears later is advertised
    and served; car 2's client sees car 2's names and nothing of car 1; a bridge on a
    port in use says so in one line."""
    from std_msgs.msg import String

    from esc_interfaces.msg import SensorData
    from esc_ros.ros_node import publisher_qos
    ports = free_ports(2)
    wanted = ['esc/sensors', 'late/note']
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup, \
            InProcessNode('car1_plant', domain) as car:
        for port, ns in zip(ports, ('/car1', '/car2'), strict=True):
            sup.start(f'bridge{ns[-1]}', [executable('esc_ros', 'foxglove_bridge'),
                                          *ros_args({'port': port, 'topics': wanted,
                                                     'discovery_period_s': 0.2},
                                                    params_file('esc_ros', 'foxglove_bridge.yaml')),
                                          '-r', f'__ns:={ns}'], node_env(domain))
        sensors = car.node.create_publisher(SensorData, '/car1/esc/sensors', publisher_qos())
        stop = threading.Event()

        def drive() -> None:
            step = 0
            while not stop.is_set():
                sensors.publish(SensorData(step=step, version=SensorData.VERSION))
                step += 1
                time.sleep(0.02)
        driver = threading.Thread(target=drive)
        driver.start()
        try:
            with FoxgloveClient(ports[0], leave_after_s=2.0) as first:
                assert wait_until(lambda: len(first.received.messages) >= 10, 60), \
                    (first.received.error, first.received.channels)
            with FoxgloveClient(ports[0]) as again, FoxgloveClient(ports[1]) as other:
                assert wait_until(lambda: len(again.received.messages) >= 10, 30), again.received.error
                note = car.node.create_publisher(String, '/car1/late/note', publisher_qos())
                assert wait_until(lambda: any(c['topic'] == '/car1/late/note'
                                              for c in again.received.channels.values()), 30)

                def noted() -> bool:
                    note.publish(String(data='hello'))
                    return any(t == '/car1/late/note' for t, _, _ in again.received.messages)
                assert wait_until(noted, 30)
                assert other.subscribed.wait(30)
            busy = sup.start('busy', [executable('esc_ros', 'foxglove_bridge'),
                                      *ros_args({'port': ports[0]})], node_env(domain), required=False)
            busy.process.wait(timeout=60)
            busy_log = (tmp_path / 'logs' / 'busy.log').read_text()
        finally:
            stop.set()
            driver.join()
    assert {c['topic'] for c in again.received.channels.values()} == {'/car1/esc/sensors', '/car1/late/note'}
    late = next(c for c in again.received.channels.values() if c['topic'] == '/car1/late/note')
    assert late['schemaName'] == 'std_msgs/msg/String'
    note = next(p for t, _, p in again.received.messages if t == '/car1/late/note')
    assert decoder(late)(note).data == 'hello'
    steps = [decoder(next(iter(first.received.channels.values())))(p).step
             for _, _, p in first.received.messages]
    assert steps == sorted(steps) and len(steps) >= 10
    assert {c['topic'] for c in other.received.channels.values()} == {'/car2/esc/sensors'}
    assert other.received.messages == []
    assert busy.process.returncode == 2, busy_log
    lines = [line for line in busy_log.splitlines() if 'error' in line]
    assert len(lines) == 1 and f'port: {ports[0]}' in lines[0] and 'Traceback' not in busy_log, busy_log


def test_run_stack_with_the_bridge_node_loses_nothing(tmp_path):
    port = free_port()
    with isolated_domain() as domain:
        code, summary = run_once('moderate_lane_change', 'proposed', 'lockstep', tmp_path / 'bag',
                                 domain, {}, foxglove_port=port, foxglove_from='bridge')
    assert code == 0 and summary['lost_messages'] == {} and summary['lockstep_timeouts'] == 0
    assert summary['exit_codes']['foxglove_bridge'] == 0


def test_replay_with_foxglove_serves_the_bag(tmp_path):
    """replay --foxglove: the replayed messages reach a Foxglove client as recorded."""
    bag = ROOT / 'bags' / 'reference' / 'high_mu_proposed'
    port = free_port()
    wanted = ['/esc/plant/truth', '/esc/yaw_moment_command']
    with isolated_domain() as domain, FoxgloveClient(port) as client:
        done = subprocess.run([str(ROOT / 'scripts' / 'ros2'), 'run', 'esc_ros', 'replay', str(bag),
                               '--topics', *wanted, '--rate', '4', '--delay', '3',
                               '--foxglove', str(port)],
                              env=node_env(domain), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    recorded = raw_bag(bag)
    received = client.received.by_topic()
    assert set(received) == set(wanted)
    for topic in wanted:                    # as recorded, in order (best effort: >= 95 %)
        got, sent = received[topic], recorded[topic]
        assert 0.95 * len(sent) <= len(got) and set(got) <= set(sent), topic
        assert got == sorted(got), topic
