"""bag_recover: turns the bag of a killed recorder into a valid rosbag2 bag.

A recorder killed by SIGKILL leaves a .mcap without summary and footer, possibly cut
inside a record, and the metadata.yaml the bag writer wrote at start (zero counts). This
reads the .mcap with mcap's streaming reader up to its last complete record, writes the
messages to a complete .mcap (summary, chunk and message indexes) and rebuilds
metadata.yaml from it. Types, ros2msg schemas, QoS and type hashes come from the MCAP's
schemas and channels; custom_data (and a hash a channel lacks) from the old
metadata.yaml. A bag whose .mcap has a summary agreeing with its metadata.yaml is left
alone (intact), so running it twice changes nothing.

    ros2 run esc_ros bag_recover <bag>
"""
import argparse
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import struct
import sys
from typing import IO

from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, McapRecord, Message, Schema, Statistics
from mcap.stream_reader import CRCValidationError, StreamReader
import yaml

from esc_ros.bag_io import BagWriter, TopicDefinition

MAGIC = b'\x89MCAP0\r\n'
RECORD_HEADER = struct.Struct('<BQ')      # opcode, length
_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)     # libyaml: 10x faster


class RecoveryError(Exception):
    """A bag that cannot be recovered; the message says why in one line."""


class _Prefix:
    """The first ``size`` bytes of a binary file, as a stream."""

    def __init__(self, file: IO[bytes], size: int) -> None:
        self._file = file
        self._left = size

    def read(self, n: int = -1) -> bytes:
        data = self._file.read(self._left if n < 0 else min(n, self._left))
        self._left -= len(data)
        return data


def complete_length(file: IO[bytes]) -> int:
    """Length of the file up to the end of its last complete top-level record (with the
    closing magic if the footer and the magic are whole)."""
    size = file.seek(0, os.SEEK_END)
    offset = len(MAGIC)
    while offset + RECORD_HEADER.size <= size:
        file.seek(offset)
        opcode, length = RECORD_HEADER.unpack(file.read(RECORD_HEADER.size))
        end = offset + RECORD_HEADER.size + length
        if end > size:
            break
        offset = end
        if opcode == Opcode.FOOTER:
            return offset + len(MAGIC) if offset + len(MAGIC) <= size else offset
    return offset


def records(mcap: Path, length: int) -> Iterator[McapRecord]:
    """Records of the first ``length`` bytes, chunks opened and CRC-checked; a chunk that
    fails its CRC ends the file like a cut."""
    with mcap.open('rb') as file:
        try:
            yield from StreamReader(_Prefix(file, length), validate_crcs=True).records
        except (EndOfFile, CRCValidationError):
            return


@dataclass(frozen=True)
class Recorded:
    """What a bag's metadata.yaml says (the bag writer writes it at start and at close)."""
    counts: dict[str, int]
    hashes: dict[str, str]
    custom_data: dict[str, str]
    files: list[str]


def recorded(bag: Path) -> Recorded | None:
    """The bag's metadata.yaml, None if it is missing or not rosbag2 metadata."""
    try:
        info = yaml.load((bag / 'metadata.yaml').read_text(), Loader=_LOADER)['rosbag2_bagfile_information']
        topics = [(t['topic_metadata'], t['message_count']) for t in info['topics_with_message_count']]
        return Recorded({meta['name']: count for meta, count in topics},
                        {meta['name']: meta.get('type_description_hash', '') for meta, _ in topics},
                        dict(info.get('custom_data') or {}), list(info.get('relative_file_paths') or []))
    except (OSError, yaml.YAMLError, TypeError, KeyError, AttributeError):
        return None


def _mcap_file(bag: Path, old: Recorded | None) -> Path:
    """The bag's .mcap, checked to start like an MCAP file."""
    if not bag.is_dir():
        raise RecoveryError(f'{bag}: not a bag (no such directory)')
    if old and len(old.files) == 1:
        mcaps = [bag / Path(old.files[0]).name]
    else:
        mcaps = sorted(bag.glob('*.mcap'))
    if len(mcaps) != 1 or not mcaps[0].is_file():
        raise RecoveryError(f'{bag}: not a bag of the recorder (expected one .mcap, found '
                            f'{len([m for m in mcaps if m.is_file()])})')
    mcap = mcaps[0]
    with mcap.open('rb') as file:
        magic = file.read(len(MAGIC))
    if magic != MAGIC[:len(magic)]:
        raise RecoveryError(f'{bag}: {mcap.name} is not an MCAP file')
    if len(magic) < len(MAGIC):
        raise RecoveryError(f'{bag}: {mcap.name} is empty ({len(magic)} bytes): no recoverable messages')
    return mcap


def _statistics(mcap: Path) -> tuple[dict[str, int], Statistics] | None:
    """Messages per topic and the statistics of the MCAP summary, None without one."""
    try:
        with mcap.open('rb') as file:
            summary = make_reader(file).get_summary()
    except (McapError, struct.error, ValueError):
        return None
    if summary is None or summary.statistics is None:
        return None
    counts = summary.statistics.channel_message_counts
    return {c.topic: counts.get(c.id, 0) for c in summary.channels.values()}, summary.statistics


def _definitions(mcap: Path, length: int, old: Recorded | None) -> tuple[dict[int, TopicDefinition], int]:
    """Definition per channel id (channels with a schema) and their number of messages."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: Counter[int] = Counter()
    for record in records(mcap, length):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            messages[record.channel_id] += 1
    hashes = old.hashes if old else {}
    out = {}
    for cid, channel in channels.items():
        if channel.schema_id in schemas:
            schema = schemas[channel.schema_id]
            out[cid] = TopicDefinition(
                channel.topic, schema.name, schema.data.decode(),
                channel.metadata.get('topic_type_hash') or hashes.get(channel.topic, ''),
                yaml.load(channel.metadata.get('offered_qos_profiles', ''), Loader=_LOADER) or [])
    return out, sum(messages[cid] for cid in out)


def _span(start_ns: int, end_ns: int) -> str:
    return f'from {start_ns * 1e-9:.3f} s to {end_ns * 1e-9:.3f} s'


def recover(bag: Path) -> str:
    """Recover ``bag`` in place; return the one-line report."""
    old = recorded(bag)
    mcap = _mcap_file(bag, old)
    statistics = _statistics(mcap)
    if old is not None and statistics is not None and statistics[0] == old.counts:
        stats = statistics[1]
        return (f'{bag}: intact ({stats.message_count} messages '
                f'{_span(stats.message_start_time, stats.message_end_time)}), nothing to do')
    with mcap.open('rb') as file:
        length = complete_length(file)
        size = file.seek(0, os.SEEK_END)
    channels, messages = _definitions(mcap, length, old)
    if not messages:
        raise RecoveryError(f'{bag}: no recoverable messages in {mcap.name} ({size} bytes)')
    work = bag / '.bag_recover' / mcap.stem
    shutil.rmtree(work.parent, ignore_errors=True)
    custom = dict(old.custom_data if old else {}, recovered_by='esc_ros/bag_recover')
    writer = BagWriter(work, list(channels.values()), custom)
    start_ns, end_ns = 2**63 - 1, 0
    for record in records(mcap, length):
        if isinstance(record, Message) and record.channel_id in channels:
            writer.write(channels[record.channel_id].name, record.data, record.log_time)
            start_ns, end_ns = min(start_ns, record.log_time), max(end_ns, record.log_time)
    writer.close()
    os.replace(work / mcap.name, mcap)
    os.replace(work / 'metadata.yaml', bag / 'metadata.yaml')
    shutil.rmtree(work.parent)
    topics = ', '.join(f'{t} {n}' for t, n in writer.counts.items())
    cut = f'; dropped the last {size - length} bytes (an incomplete record)' if size > length else ''
    return f'{bag}: recovered {messages} messages ({topics}) {_span(start_ns, end_ns)}{cut}'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='bag_recover',
        description='Make the bag of a killed recorder valid: keep every message up to the last '
                    'complete MCAP record, rewrite the .mcap with its summary and indexes, rebuild '
                    'metadata.yaml. A bag that is intact is left alone.')
    parser.add_argument('bag', type=Path, help='bag directory (metadata.yaml + one .mcap)')
    args = parser.parse_args(argv)
    try:
        print(recover(args.bag))
    except (RecoveryError, OSError) as err:
        print(f'bag_recover: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
