"""rosbag2 (metadata.yaml v9 + MCAP) writing and reading of the stack's topics.

The custom types are registered from the installed ``esc_interfaces`` .msg texts, so
every bag carries its schemas (ros2msg, with dependencies, as rosbags generates them) and
opens in Foxglove, PlotJuggler, ``rosbags`` and ``mcap_ros2`` without this workspace.
Reading decodes with the bag's own schemas, so a bag recorded with an older message
version still reads after the messages changed.

Writing is crash-safe within a stated bound: ``BagWriter`` writes metadata.yaml (zero
counts) when it opens, every schema and channel before the first chunk, and finishes a
chunk (written to the OS, so it survives a SIGKILL of the process) as soon as its oldest
message is ``FLUSH_AGE_S`` old, checked on every write and by ``flush_if_due()``, which the
recorder calls from a timer. A killed bag is turned into a valid one by
``ros2 run esc_ros bag_recover <bag>``.
"""
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, is_dataclass
from dataclasses import fields as dataclass_fields
from importlib.metadata import version
import os
from pathlib import Path
import struct
import time
from typing import Any, Final

from mcap.data_stream import RecordBuilder
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Schema
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore
import yaml

from esc_common.config import package_share_dir
from esc_common.topics import STACK_DEPTH, STACK_TOPICS

#: a chunk is finished once its oldest message is this old (wall time, s)
FLUSH_AGE_S: Final = 0.25
#: upper bound of a chunk's uncompressed size (bytes); live recording flushes long before
CHUNK_SIZE: Final = 1024 * 1024
LIBRARY: Final = f'esc_ros.bag_io (mcap-python {version("mcap")})'


class _Dumper(getattr(yaml, 'CSafeDumper', yaml.SafeDumper)):
    """libyaml's safe dumper (10x faster than PyYAML's), without anchors: every topic
    spells out its QoS, as rosbag2 writes it."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_STORE: Typestore | None = None


def _interfaces_msg_dir() -> Path:
    return package_share_dir('esc_interfaces', 'msg')


def typestore() -> Typestore:
    """Jazzy's standard types plus every esc_interfaces message."""
    global _STORE
    if _STORE is None:
        store = get_typestore(Stores.ROS2_JAZZY)
        types: dict[str, Any] = {}
        for path in sorted(_interfaces_msg_dir().glob('*.msg')):
            types.update(get_types_from_msg(path.read_text(), f'esc_interfaces/msg/{path.stem}'))
        store.register(types)
        _STORE = store
    return _STORE


def stamp_of(cdr: bytes) -> int:
    """Header stamp (ns) of a serialized stack message.

    Every stack message starts with std_msgs/Header (or, for Clock, a Time), so the
    stamp is the first two 32-bit fields after the 4-byte CDR encapsulation header.
    """
    little = cdr[1] & 1
    sec, nsec = struct.unpack('<iI' if little else '>iI', cdr[4:12])
    return sec * 1_000_000_000 + nsec


def offered_qos() -> list[Qos]:
    """The stack's publisher QoS (reliable, transient-local, keep-last STACK_DEPTH), as stored
    in metadata.yaml so that ``ros2 bag play`` republishes with it."""
    infinite = QosTime(sec=2147483647, nsec=4294967295)
    return [Qos(history=QosHistory.KEEP_LAST, depth=STACK_DEPTH,
                reliability=QosReliability.RELIABLE, durability=QosDurability.TRANSIENT_LOCAL,
                deadline=infinite, lifespan=infinite, liveliness=QosLiveliness.AUTOMATIC,
                liveliness_lease_duration=infinite, avoid_ros_namespace_conventions=False)]


@dataclass(frozen=True)
class TopicDefinition:
    """What a bag stores about one topic: its type, the type's ros2msg text with its
    dependencies, its RIHS01 hash ('' if unknown) and the offered QoS profiles in
    metadata v9 form."""
    name: str
    msgtype: str
    msgdef: str
    type_hash: str
    offered_qos: list[dict[str, Any]]


def definitions(topics: Mapping[str, str]) -> list[TopicDefinition]:
    """Definitions of ``topic -> type`` from the installed types, with the stack's QoS."""
    store = typestore()
    qos = dump_qos_v9(offered_qos())
    return [TopicDefinition(topic, msgtype, store.generate_msgdef(msgtype, ros_version=2)[0],
                            store.hash_rihs01(msgtype), qos)
            for topic, msgtype in topics.items()]


def _channel_metadata(definition: TopicDefinition) -> dict[str, str]:
    """MCAP channel metadata as rosbag2's MCAP storage writes it."""
    qos = yaml.dump(definition.offered_qos, Dumper=_Dumper, default_flow_style=False).strip()
    return {'offered_qos_profiles': qos, 'topic_type_hash': definition.type_hash}


class BagWriter:
    """Writes serialized messages of known topics to a new bag; counts per topic.

    ``topics`` maps topic -> type (default: every stack topic) or lists the definitions
    to record with (e.g. those of a bag being recovered). At most the messages received
    in the last ``FLUSH_AGE_S`` plus the time to the next ``write``/``flush_if_due``
    call are lost when the process is killed; ``close()`` writes the MCAP summary and
    the final metadata.yaml.
    """

    def __init__(self, path: Path | str, topics: Mapping[str, str] | Sequence[TopicDefinition] | None = None,
                 custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'bag {self.path} exists already: choose another output or delete it')
        topics = topics or STACK_TOPICS
        self._definitions = definitions(topics) if isinstance(topics, Mapping) else list(topics)
        self._custom = dict(custom_data or {})
        self._mcap = self.path / f'{self.path.name}.mcap'
        self.counts = {d.name: 0 for d in self._definitions}
        self._start_ns = 2**63 - 1
        self._end_ns = 0
        self._oldest_pending: float | None = None     # monotonic time of the oldest unflushed message
        self.path.mkdir(parents=True)
        self._write_metadata()                        # a killed bag still names its topics
        self._file = self._mcap.open('xb')
        self._writer = McapWriter(self._file, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile=Profile.ROS2, library=LIBRARY)
        self._channels = self._add_channels()

    def _add_channels(self) -> dict[str, int]:
        """Register every schema and channel, and write them before any chunk (the mcap
        Writer also puts them in its first chunk: identical records, as MCAP allows)."""
        upfront = RecordBuilder()
        schemas: dict[str, int] = {}
        channels: dict[str, int] = {}
        for d in self._definitions:
            if d.msgtype not in schemas:
                data = d.msgdef.encode()
                schemas[d.msgtype] = self._writer.register_schema(d.msgtype, SchemaEncoding.ROS2, data)
                Schema(id=schemas[d.msgtype], data=data, encoding=SchemaEncoding.ROS2,
                       name=d.msgtype).write(upfront)
            metadata = _channel_metadata(d)
            channels[d.name] = self._writer.register_channel(d.name, MessageEncoding.CDR,
                                                             schemas[d.msgtype], metadata)
            Channel(id=channels[d.name], topic=d.name, message_encoding=MessageEncoding.CDR,
                    metadata=metadata, schema_id=schemas[d.msgtype]).write(upfront)
        self._file.write(upfront.end())
        self._file.flush()
        return channels

    def write(self, topic: str, cdr: bytes, timestamp_ns: int | None = None) -> None:
        """Add one message (log time = its header stamp unless given)."""
        stamp = stamp_of(cdr) if timestamp_ns is None else timestamp_ns
        self._writer.add_message(self._channels[topic], log_time=stamp, data=cdr, publish_time=stamp)
        self.counts[topic] += 1
        self._start_ns = min(self._start_ns, stamp)
        self._end_ns = max(self._end_ns, stamp)
        if self._oldest_pending is None:
            self._oldest_pending = time.monotonic()
        else:
            self.flush_if_due()

    def flush_if_due(self) -> None:
        """Write the pending chunk to the OS if its oldest message is FLUSH_AGE_S old."""
        if self._oldest_pending is not None and time.monotonic() - self._oldest_pending >= FLUSH_AGE_S:
            self._writer.flush()
            self._oldest_pending = None

    def close(self) -> None:
        """Finish the MCAP (rosbag2 metadata record, summary, indexes), then replace
        metadata.yaml with the final counts."""
        self._writer.add_metadata('rosbag2', {'serialized_metadata': yaml.dump(self._info(), Dumper=_Dumper)})
        self._writer.finish()
        self._file.close()
        self._write_metadata()

    def _info(self) -> dict[str, Any]:
        """rosbag2_bagfile_information (v9) of what was written so far."""
        count = sum(self.counts.values())
        start = self._start_ns if count else 0
        duration = self._end_ns - start if count else 0
        return {
            'version': 9,
            'storage_identifier': 'mcap',
            'relative_file_paths': [self._mcap.name],
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': d.name, 'type': d.msgtype, 'serialization_format': 'cdr',
                                    'offered_qos_profiles': d.offered_qos,
                                    'type_description_hash': d.type_hash},
                 'message_count': self.counts[d.name]}
                for d in self._definitions],
            'compression_format': '',
            'compression_mode': '',
            'files': [{'path': self._mcap.name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            'custom_data': self._custom or None,
            'ros_distro': 'jazzy',
        }

    def _write_metadata(self) -> None:
        tmp = self.path / 'metadata.yaml.tmp'
        tmp.write_text(yaml.dump({'rosbag2_bagfile_information': self._info()}, Dumper=_Dumper))
        os.replace(tmp, self.path / 'metadata.yaml')


def plain(msg: Any) -> Any:
    """A decoded message (mcap_ros2 or rosbags record) as plain data: dicts of its
    fields, lists, numbers, strings; two messages are equal when these are."""
    if is_dataclass(msg):     # rosbags: also the constants (upper case in ROS 2) and __msgtype__
        return {f.name: plain(getattr(msg, f.name)) for f in dataclass_fields(msg)
                if not f.name.startswith('__') and not f.name.isupper()}
    names = getattr(msg, '__slots__', None)        # mcap_ros2
    if names is not None and not isinstance(msg, (str, bytes)):
        return {n: plain(getattr(msg, n)) for n in names}
    if isinstance(msg, (list, tuple)) or type(msg).__name__ == 'ndarray':
        return [plain(v) for v in msg]
    return msg


def recorded_payloads(path: Path | str, without: Mapping[str, Sequence[str]] | None = None
                      ) -> dict[str, list[Any]]:
    """Per topic of a one-file bag, each message as recorded, in log-time order: its CDR
    bytes, or for a topic in ``without`` its decoded fields (plain) but those named
    (wall-clock values that differ between two runs of the same inputs)."""
    without = without or {}
    out: dict[str, list[Any]] = {}
    with next(Path(path).glob('*.mcap')).open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            skip = without.get(channel.topic)
            out.setdefault(channel.topic, []).append(
                message.data if skip is None else
                {n: v for n, v in plain(decoded).items() if n not in skip})
    return out


def read_messages(path: Path | str, topics: list[str] | None = None
                  ) -> Iterator[tuple[str, int, Any]]:
    """Yield (topic, timestamp_ns, decoded message) in log-time order, decoded with the
    message definitions stored in the bag."""
    with AnyReader([Path(path)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if not conns:
            return                  # (rosbags reads every connection when given none)
        for conn, stamp, data in reader.messages(connections=conns):
            yield conn.topic, stamp, reader.deserialize(data, conn.msgtype)


def counts_and_messages(path: Path | str, topics: list[str]
                        ) -> tuple[dict[str, int], list[tuple[str, int, Any]]]:
    """Message count per topic (every topic, from the bag's index) and the decoded
    messages of ``topics`` in log-time order, each (topic, timestamp_ns, message), from
    one reading of the bag. A bag of one MCAP file with a summary (what the recorder
    writes) is read with ``mcap`` and decoded with the definitions stored in it, about 4x
    faster than through rosbags, whose opening parses the metadata and every
    connection's QoS YAML (0.14 s of 0.24 s for a 6 s run); any other bag through rosbags.
    Messages are read-only records with the message's fields as attributes."""
    files = sorted(Path(path).glob('*.mcap'))
    if len(files) == 1:
        with files[0].open('rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            try:
                summary = reader.get_summary()
            except McapError:          # no readable summary (a cut file): rosbags says why
                summary = None
            if summary is not None and summary.statistics is not None:
                counts: dict[str, int] = {}
                for cid, channel in summary.channels.items():
                    counts[channel.topic] = counts.get(channel.topic, 0) \
                        + summary.statistics.channel_message_counts.get(cid, 0)
                wanted = [t for t in topics if t in counts]
                messages = [(channel.topic, message.log_time, decoded) for _, channel, message, decoded
                            in reader.iter_decoded_messages(topics=wanted)] if wanted else []
                return counts, messages
    with AnyReader([Path(path)], default_typestore=typestore()) as reader:
        counts = {}
        for c in reader.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        conns = [c for c in reader.connections if c.topic in topics]
        messages = [(c.topic, stamp, reader.deserialize(data, c.msgtype))
                    for c, stamp, data in reader.messages(connections=conns)] if conns else []
    return counts, messages


def definition_mismatches(path: Path | str, topics: list[str] | None = None) -> list[str]:
    """Topics whose recorded message definition (RIHS01 type hash) differs from the
    installed one, each as 'topic (type)': their CDR bytes do not fit today's type."""
    store = typestore()
    with Reader(path) as reader:
        return [f'{c.topic} ({c.msgtype})' for c in reader.connections
                if (topics is None or c.topic in topics) and c.digest
                and c.digest != store.hash_rihs01(c.msgtype)]


def topic_counts(path: Path | str) -> dict[str, int]:
    """Message count per topic from the bag's metadata."""
    with Reader(path) as reader:
        return {c.topic: c.msgcount for c in reader.connections}
