"""Bags written by BagWriter follow rosbag2's metadata v9 layout and read back with
both rosbags and mcap_ros2; an open bag has its metadata, schemas and every message older
than FLUSH_AGE_S in the file."""
import json
from pathlib import Path
from types import SimpleNamespace

from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Channel, Header, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
import yaml

from esc_common import topics
from esc_ros import bag_io
from esc_ros.bag_io import (
    FLUSH_AGE_S,
    BagWriter,
    definition_mismatches,
    offered_qos,
    read_messages,
    stamp_of,
    topic_counts,
)

REFERENCE = Path(__file__).resolve().parents[4] / 'bags' / 'reference' / 'high_mu_proposed'


@pytest.fixture
def bag(tmp_path):
    from rosgraph_msgs.msg import Clock

    from esc_interfaces.msg import SensorData
    path = tmp_path / 'bag'
    writer = BagWriter(path, {'/clock': 'rosgraph_msgs/msg/Clock',
                              '/esc/sensors': 'esc_interfaces/msg/SensorData'},
                       custom_data={'scenario': 'unit'})
    for k in range(5):
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = 0, k * 20_000_000
        msg = SensorData(step=k, yaw_rate=0.1 * k, version=SensorData.VERSION)
        msg.header.stamp = clock.clock
        msg.wheel_speed = [float(k)] * 4
        writer.write('/clock', serialize_message(clock))
        writer.write('/esc/sensors', serialize_message(msg))
    writer.close()
    return path


def test_stamp_is_read_from_the_header():
    from esc_interfaces.msg import SensorData
    msg = SensorData()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 3, 40_000_000
    assert stamp_of(serialize_message(msg)) == 3_040_000_000


def test_metadata_follows_rosbag2_v9(bag):
    text = (bag / 'metadata.yaml').read_text()
    assert '*id' not in text                       # every topic spells out its QoS (no YAML alias)
    info = yaml.safe_load(text)['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['message_count'] == 10
    assert info['relative_file_paths'] == ['bag.mcap']
    assert info['duration']['nanoseconds'] == 80_000_000
    assert info['starting_time']['nanoseconds_since_epoch'] == 0
    assert info['custom_data'] == {'scenario': 'unit'}
    assert info['files'][0]['path'] == 'bag.mcap'
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    sensors = topics['/esc/sensors']
    assert sensors['message_count'] == 5
    meta = sensors['topic_metadata']
    assert meta['type'] == 'esc_interfaces/msg/SensorData'
    assert meta['serialization_format'] == 'cdr'
    assert 'type_description_hash' in meta
    qos = meta['offered_qos_profiles'][0]
    assert qos['reliability'] == 'reliable' and qos['history'] == 'keep_last'


def test_reads_back_with_rosbags(bag):
    assert topic_counts(bag) == {'/clock': 5, '/esc/sensors': 5}
    sensors = [m for t, _, m in read_messages(bag, ['/esc/sensors'])]
    assert [m.step for m in sensors] == [0, 1, 2, 3, 4]
    assert sensors[3].yaw_rate == pytest.approx(0.3)
    assert list(sensors[2].wheel_speed) == [2.0] * 4


def test_reads_back_with_mcap_ros2(bag):
    with open(bag / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        steps = [msg.step for _, channel, _, msg in reader.iter_decoded_messages()
                 if channel.topic == '/esc/sensors']
    assert steps == [0, 1, 2, 3, 4]


def test_existing_bag_is_not_overwritten(bag):
    with pytest.raises(FileExistsError, match='exists already'):
        BagWriter(bag)


OLDER_BRAKE_COMMAND = """uint16 VERSION=1
std_msgs/Header header
uint16 version
uint64 step
float64[4] pressure
float64 driver_pressure
"""


def test_a_bag_of_an_older_message_version_still_reads(tmp_path):
    """Decoding uses the bag's own schema; the mismatch with today's type is reported."""
    store = get_typestore(Stores.ROS2_JAZZY)
    msgtype = 'esc_interfaces/msg/BrakeCommand'
    store.register(get_types_from_msg(OLDER_BRAKE_COMMAND, msgtype))
    cls = store.types[msgtype]
    header = store.types['std_msgs/msg/Header'](
        stamp=store.types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id='')
    path = tmp_path / 'old'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection('/esc/brake_command', msgtype, typestore=store,
                                     offered_qos_profiles=offered_qos())
        msg = cls(header=header, version=1, step=7, pressure=np.full(4, 2e5), driver_pressure=2e5)
        writer.write(conn, 0, store.serialize_cdr(msg, msgtype))
    (decoded,) = [m for _, _, m in read_messages(path)]
    assert decoded.step == 7 and decoded.version == 1 and list(decoded.pressure) == [2e5] * 4
    assert definition_mismatches(path) == [f'/esc/brake_command ({msgtype})']


def test_a_current_bag_has_no_definition_mismatch(bag):
    assert definition_mismatches(bag) == []


def test_the_mcap_has_the_ros2_profile_schemas_and_type_hashes(bag):
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    hashes = {t['topic_metadata']['name']: t['topic_metadata']['type_description_hash']
              for t in info['topics_with_message_count']}
    with open(bag / 'bag.mcap', 'rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
    assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
    assert 'MSG: std_msgs/Header' in summary.schemas[2].data.decode()    # dependencies included
    for channel in summary.channels.values():
        assert channel.message_encoding == 'cdr'
        assert channel.metadata['topic_type_hash'] == hashes[channel.topic]
        assert yaml.safe_load(channel.metadata['offered_qos_profiles'])[0]['depth'] == 100
    assert summary.statistics.message_count == 10


def records_on_disk(path: Path) -> list:
    """What a reader finds in the file now (as a SIGKILL of the writer would leave it)."""
    out = []
    with open(path / f'{path.name}.mcap', 'rb') as f:
        try:
            out.extend(StreamReader(f).records)
        except EndOfFile:
            pass
    return out


def sensor_bytes(step: int) -> bytes:
    from esc_interfaces.msg import SensorData
    msg = SensorData(step=step, version=SensorData.VERSION)
    msg.header.stamp.nanosec = step * 20_000_000
    return serialize_message(msg)


def test_an_open_bag_names_its_topics_before_any_message(tmp_path):
    writer = BagWriter(tmp_path / 'open', {'/esc/sensors': 'esc_interfaces/msg/SensorData'},
                       custom_data={'scenario': 'unit'})
    info = yaml.safe_load((tmp_path / 'open' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == 0 and info['custom_data'] == {'scenario': 'unit'}
    (topic,) = info['topics_with_message_count']
    assert topic['topic_metadata']['type'] == 'esc_interfaces/msg/SensorData'
    assert topic['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    assert [type(r) for r in records_on_disk(tmp_path / 'open')] == [Header, Schema, Channel]
    writer.close()


def test_a_message_is_in_the_file_once_it_is_flush_age_old(tmp_path, monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(bag_io, 'time', SimpleNamespace(monotonic=lambda: clock[0]))
    path = tmp_path / 'live'
    writer = BagWriter(path, {'/esc/sensors': 'esc_interfaces/msg/SensorData'})

    def on_disk() -> list[int]:
        return [r.log_time // 20_000_000 for r in records_on_disk(path) if isinstance(r, Message)]
    for step, now in enumerate((100.0, 100.1, 100.2)):
        clock[0] = now
        writer.write('/esc/sensors', sensor_bytes(step))
    assert on_disk() == []                              # oldest message 0.2 s old
    clock[0] = 100.0 + FLUSH_AGE_S
    writer.write('/esc/sensors', sensor_bytes(3))
    assert on_disk() == [0, 1, 2, 3]
    clock[0] = 100.3
    writer.write('/esc/sensors', sensor_bytes(4))
    clock[0] = 100.3 + FLUSH_AGE_S - 0.01
    writer.flush_if_due()
    assert on_disk() == [0, 1, 2, 3]
    clock[0] = 100.3 + FLUSH_AGE_S                      # a quiet topic: the timer flushes it
    writer.flush_if_due()
    assert on_disk() == [0, 1, 2, 3, 4]
    writer.close()
    assert topic_counts(path) == {'/esc/sensors': 5}


def test_the_committed_reference_bag_still_reads():
    counts = topic_counts(REFERENCE)
    assert counts == json.loads((REFERENCE / 'recorder_counts.json').read_text())
    assert all(n == 401 for topic, n in counts.items() if topic != '/diagnostics')
    assert set(counts) == {topics.absolute(t) for t in topics.STACK_TOPICS} \
        and counts['/diagnostics'] > 0
    assert {m.split(' ')[0] for m in definition_mismatches(REFERENCE)} <= set(counts)   # hashes read
    steps = [m.step for _, _, m in read_messages(REFERENCE, ['/esc/plant/truth'])]
    assert steps == list(range(401))
