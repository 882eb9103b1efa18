"""Bags of a killed recorder and bag_recover: the file of a writer that was never closed
(copied while it is open, as a SIGKILL leaves it), cut at any byte, an empty file, an old
rosbags bag, and the real recorder process killed while a publisher sends at 50 Hz.
Every message older than the stated bound at the kill must come back, readable by
rosbags and mcap_ros2 with the counts of metadata.yaml."""
import contextlib
import io
import os
from pathlib import Path
import shutil
import signal
import subprocess
import threading
import time
from types import SimpleNamespace

from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
import yaml

from esc_bringup.bus_testing import InProcessNode, isolated_domain, wait_until
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.stack_processes import executable, node_env, ros_args
from esc_common import topics
from esc_ros import bag_io
from esc_ros.bag_io import (
    FLUSH_AGE_S,
    BagWriter,
    TopicDefinition,
    definition_mismatches,
    offered_qos,
    read_messages,
    topic_counts,
)
from esc_ros.bag_recover import main

TOPICS = {'/clock': 'rosgraph_msgs/msg/Clock', '/esc/sensors': 'esc_interfaces/msg/SensorData',
          '/esc/plant/truth': 'esc_interfaces/msg/PlantTruth'}
PERIOD_S = 0.02                                   # 50 Hz, wall time = sim time here


def stack_messages(step: int) -> list[tuple[str, bytes]]:
    from rosgraph_msgs.msg import Clock

    from esc_interfaces.msg import PlantTruth, SensorData
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(step * 20_000_000, 1_000_000_000)
    sensors = SensorData(step=step, yaw_rate=0.01 * step, version=SensorData.VERSION)
    truth = PlantTruth(step=step, vx=20.0 + 0.001 * step, version=PlantTruth.VERSION)
    sensors.header.stamp = truth.header.stamp = clock.clock
    return [('/clock', serialize_message(clock)), ('/esc/sensors', serialize_message(sensors)),
            ('/esc/plant/truth', serialize_message(truth))]


@pytest.fixture
def clock(monkeypatch):
    """The bag writer's wall clock, set by the test."""
    now = [1000.0]
    monkeypatch.setattr(bag_io, 'time', SimpleNamespace(monotonic=lambda: now[0]))
    return now


def record(path: Path, clock: list[float], steps: int) -> BagWriter:
    """Write ``steps`` 50 Hz steps of the three plant topics, the wall clock advancing
    PERIOD_S per step; the writer is left open (the test kills it)."""
    writer = BagWriter(path, TOPICS, custom_data={'recorder': 'unit'})
    start = clock[0]
    for step in range(steps):
        clock[0] = start + step * PERIOD_S
        for topic, data in stack_messages(step):
            writer.write(topic, data)
    return writer


def killed(writer: BagWriter, dest: Path) -> Path:
    """The bag as a SIGKILL now would leave it: what is in the files (the writer's own
    buffers are lost)."""
    shutil.copytree(writer.path, dest)
    return dest


def steps_by_topic(bag: Path) -> dict[str, list[int]]:
    """Steps per topic as rosbags decodes them, checked against mcap_ros2 and the counts
    in metadata.yaml."""
    rosbags: dict[str, list[int]] = {}
    for topic, stamp, msg in read_messages(bag):
        rosbags.setdefault(topic, []).append(round(stamp / 20_000_000))
        assert topic == '/clock' or msg.step == rosbags[topic][-1]
    with open(bag / f'{bag.name}.mcap', 'rb') as f:
        mcap: dict[str, list[int]] = {}
        for _, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]) \
                .iter_decoded_messages(log_time_order=False):
            mcap.setdefault(channel.topic, []).append(round(message.log_time / 20_000_000))
            assert channel.topic == '/clock' or decoded.step == mcap[channel.topic][-1]
    assert {t: sorted(s) for t, s in mcap.items()} == {t: sorted(s) for t, s in rosbags.items()}
    assert {t: n for t, n in topic_counts(bag).items() if n} == {t: len(s) for t, s in rosbags.items()}
    return rosbags


def recover(bag: Path, capsys) -> tuple[int, str, str]:
    code = main([str(bag)])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_killed_bag_keeps_every_message_older_than_the_flush_age(tmp_path, clock, capsys):
    writer = record(tmp_path / 'run', clock, 200)          # 4 s at 50 Hz
    kill_time = clock[0]
    bag = killed(writer, tmp_path / 'killed' / 'run')
    code, out, err = recover(bag, capsys)
    assert code == 0 and err == ''
    assert out.count('\n') == 1 and 'recovered' in out and '/esc/sensors' in out
    steps = steps_by_topic(bag)
    safe = [k for k in range(200) if kill_time - (1000.0 + k * PERIOD_S) >= FLUSH_AGE_S + 1e-9]
    for topic in TOPICS:
        assert steps[topic] == list(range(len(steps[topic])))         # a prefix, no gaps
        assert len(steps[topic]) >= len(safe)
    assert len(safe) == 187 and len(steps['/clock']) < 200           # the last 0.25 s were at risk
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data'] == {'recorder': 'unit', 'recovered_by': 'esc_ros/bag_recover'}
    assert definition_mismatches(bag) == []
    code, out, _ = recover(bag, capsys)                               # idempotent
    assert code == 0 and 'intact' in out
    writer.close()


def test_a_bag_killed_before_its_first_flush_has_no_recoverable_messages(tmp_path, clock, capsys):
    writer = record(tmp_path / 'early', clock, 10)                    # 0.18 s < FLUSH_AGE_S
    bag = killed(writer, tmp_path / 'killed' / 'early')
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert {t['topic_metadata']['name'] for t in info['topics_with_message_count']} == set(TOPICS)
    code, out, err = recover(bag, capsys)
    assert code == 2 and out == ''
    assert err.count('\n') == 1 and 'no recoverable messages' in err and 'Traceback' not in err
    writer.close()


def test_a_bag_cut_at_any_byte_recovers_a_prefix(tmp_path, clock, capsys):
    """Also covers a kill during close(): cuts inside the summary keep every message."""
    writer = record(tmp_path / 'cut', clock, 60)
    writer.close()
    data = (writer.path / 'cut.mcap').read_bytes()
    footer = next(StreamReader(io.BytesIO(data[-37:]), skip_magic=True).records)
    previous = 0
    counts = set()
    for cut in [*range(0, footer.summary_start, 997), *range(footer.summary_start, len(data), 331),
                len(data) - 1]:
        bag = tmp_path / f'at{cut}' / 'cut'
        shutil.copytree(writer.path, bag)
        (bag / 'cut.mcap').write_bytes(data[:cut])
        code, out, err = recover(bag, capsys)
        if code == 2:
            assert 'no recoverable messages' in err and err.count('\n') == 1, err
            continue
        assert code == 0, err
        steps = steps_by_topic(bag)
        count = sum(len(s) for s in steps.values())
        assert count >= previous                                      # more file, never less data
        previous = count
        counts.add(count)
    assert len(counts) >= 4 and previous == 180                       # a cut summary loses nothing


def test_an_old_message_version_is_recovered_with_its_own_definition(tmp_path, clock, capsys):
    old = """uint16 VERSION=1\nstd_msgs/Header header\nuint16 version\nuint64 step\n"""
    store = get_typestore(Stores.ROS2_JAZZY)
    msgtype = 'esc_interfaces/msg/BrakeCommand'
    store.register(get_types_from_msg(old, msgtype))
    msgdef = store.generate_msgdef(msgtype, ros_version=2)[0]
    definition = TopicDefinition('/esc/brake_command', msgtype, msgdef, store.hash_rihs01(msgtype),
                                 dump_qos_v9(offered_qos()))
    writer = BagWriter(tmp_path / 'old', [definition])
    header = store.types['std_msgs/msg/Header'](
        stamp=store.types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id='')
    for step in range(20):
        clock[0] += PERIOD_S
        writer.write('/esc/brake_command', store.serialize_cdr(
            store.types[msgtype](header=header, version=1, step=step), msgtype), step)
    bag = killed(writer, tmp_path / 'killed' / 'old')
    assert recover(bag, capsys)[0] == 0
    assert definition_mismatches(bag) == [f'/esc/brake_command ({msgtype})']
    steps = [m.step for _, _, m in read_messages(bag)]
    assert steps == list(range(len(steps))) and len(steps) >= 7      # the 7 older than FLUSH_AGE_S
    writer.close()


def test_a_killed_rosbags_bag_recovers_its_first_chunk(tmp_path, capsys):
    """Bags of the previous writer (rosbags: 1 MiB chunks, schemas inside the first chunk,
    metadata.yaml only at close)."""
    store = bag_io.typestore()
    path = tmp_path / 'legacy'
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {t: writer.add_connection(t, m, typestore=store, offered_qos_profiles=offered_qos())
             for t, m in TOPICS.items()}
    for step in range(2500):
        for topic, data in stack_messages(step):
            writer.write(conns[topic], step * 20_000_000, data)
    bag = tmp_path / 'killed' / 'legacy'
    shutil.copytree(path, bag)
    code, out, err = recover(bag, capsys)
    assert code == 0, err
    steps = steps_by_topic(bag)
    for topic in TOPICS:
        assert steps[topic] == list(range(len(steps[topic])))
        assert 1000 < len(steps[topic]) < 2500                       # the complete 1 MiB chunk
    writer.close()


@pytest.mark.parametrize('name, content, message', [
    ('bag.mcap', None, 'not a bag (no such directory)'), ('bag.mcap', b'', 'is empty (0 bytes)'),
    ('bag.mcap', b'not an mcap file', 'is not an MCAP file'),
    ('metadata.yaml', b'rosbag2_bagfile_information: [', 'expected one .mcap, found 0')])
def test_what_is_not_a_recoverable_bag_is_one_line_and_exit_2(tmp_path, capsys, name, content, message):
    bag = tmp_path / 'bag'
    if content is not None:
        bag.mkdir()
        (bag / name).write_bytes(content)
    code, out, err = recover(bag, capsys)
    assert code == 2 and out == '' and message in err and err.count('\n') == 1


def test_the_command_line(tmp_path):
    exe = executable('esc_ros', 'bag_recover')
    usage = subprocess.run([exe, '--help'], capture_output=True, text=True, timeout=30)
    assert usage.returncode == 0 and usage.stdout.startswith('usage: bag_recover')
    bad = subprocess.run([exe, str(tmp_path)], capture_output=True, text=True, timeout=30)
    assert bad.returncode == 2 and bad.stderr.count('\n') == 1 and 'Traceback' not in bad.stderr


AT_RISK_S = 0.5                     # the recorder's stated bound (FLUSH_AGE_S + timer + latency)
RUN_S = 2.5                         # the publisher sends for this long
#: recorder -> (SIGKILL at s after the first message, SIGINT that many s before or None, drain_s)
KILLS = {
    'early': (0.1, None, 0.5),      # before its first flush
    'mid': (1.5, None, 0.5),
    'draining': (1.9, 0.3, 0.5),    # SIGINT, then SIGKILL while it drains (messages still arrive)
    'closing': (2.0, 0.01, 0.0),    # no drain: SIGKILL in close() or just after it (then intact)
    'quiet': (RUN_S + 0.6, None, 0.5),  # 0.6 s after the last message: only the timer flushed it
}


def publish(node, duration: float, sent: dict[int, float]) -> None:
    """Once every recorder is matched, the three plant topics at 50 Hz for ``duration``
    s; sent[step] = when (monotonic)."""
    from rosgraph_msgs.msg import Clock

    from esc_interfaces.msg import PlantTruth, SensorData
    from esc_ros.ros_node import publisher_qos
    pubs = {t: node.create_publisher(cls, t, publisher_qos())
            for t, cls in (('/clock', Clock), ('/esc/sensors', SensorData), ('/esc/plant/truth', PlantTruth))}
    if not wait_until(lambda: all(p.get_subscription_count() >= len(KILLS) for p in pubs.values()), 30):
        return
    time.sleep(0.5)                 # let the reliable endpoints match on both sides
    start = time.monotonic()
    step = 0
    while time.monotonic() < start + duration:
        for topic, data in stack_messages(step):
            pubs[topic].publish(data)
        sent[step] = time.monotonic()
        step += 1
        time.sleep(max(0.0, start + step * PERIOD_S - time.monotonic()))


@pytest.mark.bus
def test_a_killed_recorder_loses_at_most_the_last_half_second(tmp_path):
    sent: dict[int, float] = {}
    killed_at: dict[str, float] = {}
    with isolated_domain() as domain, ProcessSupervisor(tmp_path / 'logs') as sup, \
            InProcessNode('plant_stand_in', domain) as pub:
        for name, (_, _, drain_s) in KILLS.items():
            params = {'output': str(tmp_path / name),
                      'topics': [topics.CLOCK, topics.SENSORS, topics.PLANT_TRUTH], 'drain_s': drain_s}
            sup.start(name, [executable('esc_ros', 'recorder'), *ros_args(params),
                             '-r', f'__node:=recorder_{name}'], node_env(domain))
        thread = threading.Thread(target=publish, args=(pub.node, RUN_S, sent))
        thread.start()
        wait_until(lambda: 0 in sent or bool(sup.dead()), 60)
        assert 0 in sent, f'the recorders never matched; logs in {tmp_path / "logs"}'
        for name, (after, interrupt, _) in sorted(KILLS.items(), key=lambda item: item[1][0]):
            group = sup.processes[name].process.pid
            if interrupt is not None:
                time.sleep(max(0.0, sent[0] + after - interrupt - time.monotonic()))
                os.killpg(group, signal.SIGINT)
            time.sleep(max(0.0, sent[0] + after - time.monotonic()))
            killed_at[name] = time.monotonic()
            with contextlib.suppress(ProcessLookupError):     # it may have closed and exited
                os.killpg(group, signal.SIGKILL)
        thread.join()
    for name, kill in killed_at.items():
        bag = tmp_path / name
        result = subprocess.run([executable('esc_ros', 'bag_recover'), str(bag)],
                                capture_output=True, text=True, timeout=60)
        required = [k for k, t in sent.items() if t < kill - AT_RISK_S]
        if result.returncode == 2:
            assert not required and 'no recoverable messages' in result.stderr, (name, result.stderr)
            assert result.stderr.count('\n') == 1 and 'Traceback' not in result.stderr
            continue
        assert name != 'early' or kill - sent[0] >= FLUSH_AGE_S, 'flushed before FLUSH_AGE_S'
        assert result.returncode == 0 and result.stdout.count('\n') == 1, (name, result.stderr)
        steps = steps_by_topic(bag)
        for topic in TOPICS:
            assert steps[topic] == list(range(len(steps[topic]))), (name, topic)
            assert len(steps[topic]) >= len(required), (name, topic, len(steps[topic]), len(required))
        assert required, name
