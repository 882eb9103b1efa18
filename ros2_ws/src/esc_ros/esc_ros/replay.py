"""replay: publish a recorded bag's topics again with their original timing.

    ros2 run esc_ros replay bags/<run> --topics /esc/sensors --rate 2 --clock

Messages go out as the recorded CDR bytes (no decode), on the stack's reliable QoS, at
the recorded log times divided by ``--rate``; ``--clock`` also publishes /clock from the
log time (when /clock itself is not replayed), so nodes with use_sim_time follow the
bag. Playback starts once every replayed topic has ``--wait-subscribers`` matched
subscribers (as rosbag2 does when started paused), and ends after they acknowledged
everything. Remaps and namespaces: --ros-args after the options.

``--foxglove [PORT]`` also runs the Foxglove bridge (esc_ros foxglove_bridge, default
port 8765, same domain and --ros-args) for the replay's lifetime, so Foxglove shows the
replayed bus live; it is one of the subscribers playback waits for. ``--delay S`` waits
S seconds after the subscribers matched, e.g. for a Foxglove that is still connecting.

Before publishing anything the whole bag is read once: a bag that is damaged (cut off,
not MCAP, a failed chunk CRC, a message whose log time is not its header stamp, counts
that disagree with metadata.yaml, a replayed message that does not decode) or whose time
span is implausible (a replayed message more than SPAN_MARGIN_S outside the span of the
plant's /clock, else sensor, stream, or a span over MAX_SPAN_S) is refused with one line
and exit 2. Every wait is sliced (SLICE_S), so SIGINT/SIGTERM stop a replay within
0.5 s: exit 130 / 143 (128 + the signal), as a shell reports a process killed by it.
Exit codes: 0 replayed, 1 no subscribers in time, 2 bag or arguments refused.
"""
import argparse
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
import signal
import struct
import subprocess
import sys
import time

from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
import rclpy
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader, ReaderError
from rosgraph_msgs.msg import Clock
import yaml
from zstandard import ZstdError

from esc_common import topics
from esc_ros.bag_io import definition_mismatches, stamp_of
from esc_ros.conversions import stamp_from_ns
from esc_ros.ros_node import StopFlag, init_rclpy, make_executor, message_class, publisher_qos

#: longest single wait (s): a signal is handled between two slices
SLICE_S = 0.05
#: a replayed stamp may lie this far outside the plant's stream (s)
SPAN_MARGIN_S = 1.0
#: longest plausible time span of a bag (s): a day of driving
MAX_SPAN_S = 24 * 3600.0
#: streams that give a bag's time span, in order of preference
REFERENCE_TYPES = ('rosgraph_msgs/msg/Clock', 'esc_interfaces/msg/SensorData')
RECOVER = 'ros2 run esc_ros bag_recover'
#: what reading a damaged bag raises (rosbags, mcap, its decompressor, yaml, Fast CDR)
DAMAGE = (ReaderError, McapError, ZstdError, yaml.YAMLError, ValueError, KeyError, IndexError,
          TypeError, struct.error, OSError, RuntimeError)


class BagError(Exception):
    """A bag replay will not play; the message is the one line to print."""


@dataclass
class BagScan:
    """What one pass over a bag's messages found: log times and message counts per topic."""

    types: dict[str, str]
    stamps: dict[str, list[int]] = field(default_factory=dict)
    counts: Counter = field(default_factory=Counter)


def damaged(path: Path | str, bag: str, reason: str) -> BagError:
    return BagError(f'{path}: damaged or truncated ({reason}); if a recorder was killed, '
                    f'`{RECOVER} {bag}` makes it valid, else re-record it')


def check_files(bag: str, files: list[Path]) -> None:
    """Read every record of every MCAP file, checking the chunk and data-section CRCs
    where the writer stored them (a flipped bit in a compressed chunk is found here), and
    every chunk's record length against the summary's chunk index (a flipped bit in a
    length can otherwise skip, unnoticed, to a record boundary further on)."""
    for path in files:
        try:
            with path.open('rb') as f:
                for _ in StreamReader(f, skip_magic=False, validate_crcs=True).records:
                    pass
                f.seek(0)
                check_chunk_lengths(f)
        except DAMAGE as err:
            raise damaged(path, bag, f'{type(err).__name__}: {err}') from err


def check_chunk_lengths(f) -> None:
    """ValueError if a chunk record's opcode or length disagrees with the chunk index
    (whose chunk_length counts the opcode and the 8-byte length too)."""
    summary = make_reader(f).get_summary()
    for chunk in summary.chunk_indexes if summary is not None else ():
        f.seek(chunk.chunk_start_offset)
        head = f.read(9)
        if len(head) < 9 or head[0] != Opcode.CHUNK \
                or int.from_bytes(head[1:], 'little') != chunk.chunk_length - 9:
            raise ValueError(f'the chunk at byte {chunk.chunk_start_offset} does not match the '
                             'summary\'s chunk index')


def check_message(topic: str, log_time: int, data: bytes, decode: type | None) -> None:
    """Refuse a message whose header stamp is not its log time (the recorder writes the
    stamp as log time) or that does not decode as the installed type."""
    stamp = stamp_of(data)
    if stamp != log_time:
        raise ValueError(f'{topic}: a message logged at {log_time} ns is stamped {stamp} ns')
    if decode is not None:
        deserialize_message(data, decode)


def scan_bag(bag: str, files: list[Path], types: dict[str, str], wanted: list[str]) -> BagScan:
    """Read every message once the way playback will, and check it; BagError if damaged."""
    scan = BagScan(types)
    decoders = {t: message_class(types[t]) for t in wanted}
    try:
        with Reader(bag) as reader:
            for conn, log_time, data in reader.messages():
                check_message(conn.topic, log_time, bytes(data), decoders.get(conn.topic))
                scan.stamps.setdefault(conn.topic, []).append(log_time)
                scan.counts[conn.topic] += 1
    except DAMAGE as err:
        raise damaged(files[0] if len(files) == 1 else bag, bag, f'{type(err).__name__}: {err}') from err
    return scan


def check_counts(bag: str, scan: BagScan, expected: dict[str, int]) -> None:
    """metadata.yaml's message counts must be what the files hold."""
    for topic, count in expected.items():
        if scan.counts[topic] != count:
            raise damaged(Path(bag, 'metadata.yaml'), bag,
                          f'it lists {count} messages on {topic}, the files hold {scan.counts[topic]}')


def reference_span(scan: BagScan) -> tuple[str, int, int] | None:
    """(topic, first, last log time) of the plant's /clock stream, else its sensor stream."""
    for msgtype in REFERENCE_TYPES:
        for topic, kind in scan.types.items():
            if kind == msgtype and scan.stamps.get(topic):
                return topic, min(scan.stamps[topic]), max(scan.stamps[topic])
    return None


def check_span(bag: str, scan: BagScan, wanted: list[str]) -> None:
    """Refuse replayed messages far outside the plant's span, or an implausible span."""
    stamps = [s for t in wanted for s in scan.stamps.get(t, [])]
    if not stamps:
        return
    reference = reference_span(scan)
    topic, lo, hi = reference or ('replayed', min(stamps), max(stamps))
    margin = int(SPAN_MARGIN_S * 1e9)
    outside = sorted(t for t in wanted if any(not lo - margin <= s <= hi + margin
                                              for s in scan.stamps.get(t, [])))
    keep = [t for t in wanted if t not in outside]
    if outside:
        worst = max((s for t in outside for s in scan.stamps[t]), key=lambda s: abs(s - lo))
        raise BagError(
            f'{bag}: implausible time span: {outside} hold a message stamped {worst * 1e-9:.9g} s, '
            f'outside the {topic} stream [{lo * 1e-9:.3f}, {hi * 1e-9:.3f}] s +- {SPAN_MARGIN_S} s '
            f'(a stamp from another clock, e.g. wall time); replay the other topics'
            + (f' (--topics {" ".join(keep)})' if keep else '') + ' or re-record the bag')
    if (hi - lo) * 1e-9 > MAX_SPAN_S:
        raise BagError(f'{bag}: implausible time span: {topic} lasts {(hi - lo) * 1e-9:.9g} s, '
                       f'more than {MAX_SPAN_S:.0f} s; re-record the bag')


def bag_contents(bag: str) -> tuple[list[Path], dict[str, str], dict[str, int]]:
    """(storage files, type per topic, message count per topic) from metadata.yaml."""
    if not Path(bag, 'metadata.yaml').is_file():
        raise BagError(f'{bag} is not a rosbag2 directory (no metadata.yaml)')
    try:
        with Reader(bag) as reader:
            names = yaml.safe_load(Path(bag, 'metadata.yaml').read_text())[
                'rosbag2_bagfile_information']['relative_file_paths']
            return ([Path(bag, name) for name in names], {c.topic: c.msgtype for c in reader.connections},
                    {c.topic: c.msgcount for c in reader.connections})
    except DAMAGE as err:
        raise damaged(bag, bag, f'{type(err).__name__}: {err}') from err


def check_bag(bag: str, wanted: list[str] | None) -> list[str]:
    """The topics to replay; raise BagError if the bag cannot be replayed as asked."""
    files, types, counts = bag_contents(bag)
    missing = [t for t in wanted or [] if t not in types]
    if missing:
        raise BagError(f'{missing} not in {bag}; it has {sorted(types)}')
    stale = definition_mismatches(bag, wanted)
    if stale:
        raise BagError(f'{bag} was recorded with other message definitions than the installed '
                       f'esc_interfaces for {stale}; replay it with the esc_interfaces version it '
                       'was recorded with, or re-record it')
    wanted = wanted or list(types)
    check_files(bag, files)
    scan = scan_bag(bag, files, types, wanted)
    check_counts(bag, scan, counts)
    check_span(bag, scan, wanted)
    return wanted


def interrupted_code(stop: StopFlag) -> int:
    """128 + the signal's number, as a shell reports a process ended by it."""
    return 128 + signal.Signals[stop.signal_name].value


def spin_until(executor, due: float, stop: StopFlag) -> None:
    """Spin until the monotonic time ``due`` or a stop, in slices of at most SLICE_S."""
    while not stop.set:
        left = due - time.monotonic()
        if left <= 0.0:
            return
        executor.spin_once(timeout_sec=min(SLICE_S, left))


class Player:
    """The replay node's publishers and its playback loop."""

    def __init__(self, node, executor, reader: Reader, wanted: list[str], clock: bool,
                 stop: StopFlag) -> None:
        self.node, self.executor, self.reader, self.stop = node, executor, reader, stop
        self.connections = [c for c in reader.connections if c.topic in wanted]
        self.matched = {t: 0 for t in wanted}
        self.pubs = {c.topic: node.create_publisher(
            message_class(c.msgtype), c.topic, publisher_qos(),
            event_callbacks=PublisherEventCallbacks(matched=self._matched(c.topic)))
            for c in self.connections}
        self.clock_pub = node.create_publisher(Clock, topics.CLOCK, publisher_qos()) \
            if clock and topics.CLOCK not in wanted else None

    def _matched(self, topic: str):
        def record(info) -> None:
            self.matched[topic] = info.current_count
        return record

    def wait_for_subscribers(self, count: int, timeout: float) -> bool:
        """Until every topic has ``count`` matched subscribers (False after ``timeout``)."""
        deadline = time.monotonic() + timeout
        while min(self.matched.values()) < count and not self.stop.set:
            if time.monotonic() > deadline:
                return False
            spin_until(self.executor, time.monotonic() + 0.05, self.stop)
        return True

    def play(self, rate: float) -> int:
        """Publish every message at its log time / ``rate``; the number sent."""
        start_wall = time.monotonic()
        start_log = None
        sent = 0
        for conn, stamp, data in self.reader.messages(connections=self.connections):
            start_log = stamp if start_log is None else start_log
            spin_until(self.executor, start_wall + (stamp - start_log) * 1e-9 / rate, self.stop)
            if self.stop.set:
                break
            if self.clock_pub is not None:
                clock = Clock()
                clock.clock = stamp_from_ns(stamp)
                self.clock_pub.publish(clock)
            self.pubs[conn.topic].publish(bytes(data))
            sent += 1
        return sent

    def drain(self, timeout: float = 5.0) -> None:
        """Until every subscriber acknowledged everything (or ``timeout``, or a stop)."""
        deadline = time.monotonic() + timeout
        pending = list(self.pubs.values())
        while pending and not self.stop.set and time.monotonic() < deadline:
            pending = [p for p in pending
                       if not p.wait_for_all_acked(Duration(nanoseconds=int(SLICE_S * 1e9)))]


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """(replay's options, the --ros-args part)."""
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag')
    parser.add_argument('--topics', nargs='+', help='topics to replay (default: all)')
    parser.add_argument('--rate', type=float, default=1.0, help='playback speed factor')
    parser.add_argument('--clock', action='store_true', help='also publish /clock')
    parser.add_argument('--wait-subscribers', type=int, default=1)
    parser.add_argument('--wait-timeout', type=float, default=30.0, help='s')
    parser.add_argument('--delay', type=float, default=0.0,
                        help='s to wait after the subscribers matched, before the first message')
    parser.add_argument('--foxglove', nargs='?', type=int, const=8765, metavar='PORT',
                        help='also serve the replay to Foxglove at ws://127.0.0.1:PORT (default 8765)')
    args = parser.parse_args(argv[:len(argv) - len(ros_args)])
    if args.rate <= 0.0:
        parser.error(f'--rate must be positive, got {args.rate}')
    if args.delay < 0.0:
        parser.error(f'--delay must not be negative, got {args.delay}')
    return args, ros_args


def replay(args: argparse.Namespace, wanted: list[str], stop: StopFlag,
           bridge: subprocess.Popen | None = None) -> int:
    """Publish the bag (rclpy initialised); the exit code. ``bridge``: the Foxglove
    bridge process, if replay started one."""
    node = rclpy.create_node('replay')
    executor = make_executor()
    executor.add_node(node)
    try:
        with Reader(args.bag) as reader:
            player = Player(node, executor, reader, wanted, args.clock, stop)
            if not player.wait_for_subscribers(args.wait_subscribers, args.wait_timeout):
                if bridge is not None and bridge.poll() is not None:
                    print(f'replay: the Foxglove bridge exited with code {bridge.returncode} '
                          '(its line above says why, e.g. the port is in use); give another '
                          '--foxglove PORT', file=sys.stderr)
                    return 2
                print(f'replay: subscribers matched {player.matched} after {args.wait_timeout} s, '
                      f'need {args.wait_subscribers} on each; start the nodes first', file=sys.stderr)
                return 1
            spin_until(executor, time.monotonic() + args.delay, stop)
            node.get_logger().info(f'replaying {sum(c.msgcount for c in player.connections)} '
                                   f'messages of {len(wanted)} topic(s) at rate {args.rate}')
            sent = player.play(args.rate)
            player.drain()
        if stop.set:
            node.get_logger().info(f'stopped by {stop.signal_name} after {sent} messages')
            return interrupted_code(stop)
        node.get_logger().info(f'replayed {sent} messages of {len(wanted)} topic(s)')
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def main(argv: list[str] | None = None) -> int:
    args, ros_args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        wanted = check_bag(args.bag, args.topics)
    except BagError as err:
        print(f'replay: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:          # SIGINT while reading the bag: nothing was published
        return 128 + signal.SIGINT
    stop = StopFlag()
    stop.install()
    problem = init_rclpy(['replay', *ros_args])
    if problem:
        print(f'replay: error: {problem}', file=sys.stderr)
        return 2
    bridge = start_bridge(args.foxglove, ros_args) if args.foxglove is not None else None
    try:
        return replay(args, wanted, stop, bridge)
    finally:
        if bridge is not None:
            stop_bridge(bridge)


def start_bridge(port: int, ros_args: list[str]) -> subprocess.Popen:
    """The Foxglove bridge on ``port`` with the replay's --ros-args (remaps, namespace)."""
    extra = ros_args[1:] if ros_args else []
    return subprocess.Popen([sys.executable, '-m', 'esc_ros.foxglove_bridge_node', '--ros-args',
                             '-p', f'port:={port}', *extra],
                            start_new_session=True)


def stop_bridge(bridge: subprocess.Popen) -> None:
    """SIGINT, then SIGKILL after 5 s."""
    bridge.send_signal(signal.SIGINT)
    try:
        bridge.wait(5.0)
    except subprocess.TimeoutExpired:
        bridge.kill()
        bridge.wait()


if __name__ == '__main__':
    raise SystemExit(main())
