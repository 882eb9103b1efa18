"""recorder: writes every stack topic to a rosbag2 bag (metadata.yaml v9 + MCAP).

Subscriptions are raw (CDR bytes straight into the bag, no deserialization), reliable
and keep-all, so every message a publisher sent is received and counted even when the
recorder falls behind for a moment. The
log time of a message is its header stamp (sim time of the sample), which makes bags of
the same lockstep run identical. On SIGINT/SIGTERM the node first drains what is still
queued, then closes the bag: nothing received is lost.

If the recorder process is killed instead (SIGKILL, the OOM killer), everything it
received more than FLUSH_AGE_S + FLUSH_CHECK_S (0.35 s; stated bound 0.5 s, with the
callback latency) of wall time before is in the file: the bag writer hands a chunk to
the OS once its oldest message is FLUSH_AGE_S old, checked on every message and by a
steady-clock timer, so a quiet topic is flushed too. (No fsync: an OS crash or power
loss may lose more.) ``ros2 run esc_ros bag_recover <bag>`` makes such a bag valid.
"""
from datetime import UTC, datetime
import json
import time

from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from esc_common import topics
from esc_ros.bag_io import FLUSH_AGE_S, BagWriter
from esc_ros.ros_node import StopFlag, declare, message_class, recorder_qos, run_node

#: period (s, wall time) of the timer that flushes a chunk whose oldest message is FLUSH_AGE_S old
FLUSH_CHECK_S = 0.1


class RecorderNode(Node):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('recorder')
        output = declare(self, 'output', '',
                         "bag directory to create; '' = bags/run_<UTC time> under the cwd")
        wanted = declare(self, 'topics', list(topics.STACK_TOPICS),
                         'topics to record (each must be one of the stack topics)')
        self.drain_s = declare(self, 'drain_s', 0.5,
                               'on stop: keep taking messages until none arrived for this long',
                               0.0, 10.0)
        unknown = [t for t in wanted if t not in topics.STACK_TOPICS]
        if unknown:
            raise ValueError(f'parameter topics: unknown topic(s) {unknown}; '
                             f'known: {list(topics.STACK_TOPICS)}')
        if not output:
            output = f'bags/run_{datetime.now(UTC).strftime("%Y%m%dT%H%M%S")}'
        selected = {t: topics.STACK_TOPICS[t] for t in wanted}
        resolved = {t: self.resolve_topic_name(t) for t in selected}
        self.bag = BagWriter(output, {resolved[t]: selected[t] for t in selected},
                             custom_data={'recorder': 'esc_ros/recorder',
                                          'namespace': self.get_namespace()})
        self._last_message = time.monotonic()
        self.create_timer(FLUSH_CHECK_S, self.bag.flush_if_due, clock=Clock(clock_type=ClockType.STEADY_TIME))
        qos = recorder_qos()
        for topic, msgtype in selected.items():
            name = resolved[topic]
            self.create_subscription(message_class(msgtype), topic,
                                     lambda data, name=name: self._on_message(name, data),
                                     qos, raw=True)
        self.get_logger().info(f'recording {len(selected)} topics to {output} '
                               f'(on disk within {FLUSH_AGE_S + FLUSH_CHECK_S:.2f} s of reception)')

    def _on_message(self, topic: str, data: bytes) -> None:
        self.bag.write(topic, data)
        self._last_message = time.monotonic()

    def finish(self, executor: SingleThreadedExecutor) -> None:
        """Take everything still queued, then close the bag and report the counts."""
        while time.monotonic() - self._last_message < self.drain_s:
            executor.spin_once(timeout_sec=0.05)
        self.bag.close()
        counts = dict(self.bag.counts)
        (self.bag.path / 'recorder_counts.json').write_text(json.dumps(counts, indent=2))
        self.get_logger().info(f'bag closed: {sum(counts.values())} messages in {self.bag.path}')


def main(args=None) -> int:
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
