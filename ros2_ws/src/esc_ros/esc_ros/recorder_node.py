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

One bag per run of a series: ``~/end_run`` (std_srvs/Trigger, called by plant_sim at
the end of a run, after every ESC node's final diagnostics were acknowledged, so they are
in this node's reader queues: it takes them all first) closes the bag; ``~/reset``
(esc_interfaces/srv/ResetRun, from plant_sim's ``esc/reset``) opens the next run's
(closing the old one first if it is still open). A message that arrives while no bag
is open (between two runs nothing is published) is counted and said in the log, once a
second.

Live view: with ``foxglove_port`` >= 0 the recorder also serves every topic it records
to Foxglove over the WebSocket protocol (``foxglove_server.LiveServer``, as the
foxglove_bridge node does), from the messages it already receives: no further DDS reader
on any topic, so a viewer adds nothing to any publish of the stack. Handing a message to
the server never waits for a client (each has a bounded queue in the SDK).
"""
from datetime import UTC, datetime
import json
from pathlib import Path
import time

from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger

from esc_common import topics
from esc_interfaces.srv import ResetRun
from esc_ros.bag_io import FLUSH_AGE_S, BagWriter
from esc_ros.foxglove_server import LiveServer
from esc_ros.ros_node import (
    END_RUN_SERVICE,
    RESET_SERVICE,
    StopFlag,
    declare,
    message_class,
    recorder_qos,
    run_node,
    take_queued,
)

#: period (s, wall time) of the timer that flushes a chunk whose oldest message is FLUSH_AGE_S old
FLUSH_CHECK_S = 0.1
#: longest a stop waits for a quiet moment before closing the bag (wall s)
DRAIN_MAX_S = 2.0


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
        self.selected = {t: topics.STACK_TOPICS[t] for t in wanted}
        self.resolved = {t: self.resolve_topic_name(t) for t in self.selected}
        self.live = self._live_server()
        self._views = {name: self.live.serve(name, self.selected[t], self.view_every)
                       for t, name in self.resolved.items()} if self.live is not None else {}
        if self.live is not None:
            self._wait_for_viewer(stop)
        self.run_id = 0
        self.bag = self._open(output)
        self._last_message = time.monotonic()
        self.create_timer(FLUSH_CHECK_S, lambda: self.bag is not None and self.bag.flush_if_due(),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        qos = recorder_qos()
        self._raw_subscriptions: list[tuple] = []        # (subscription, callback)
        for topic, msgtype in self.selected.items():
            name = self.resolved[topic]

            def callback(data: bytes, name: str = name) -> None:
                self._on_message(name, data)
            self._raw_subscriptions.append((self.create_subscription(
                message_class(msgtype), topic, callback, qos, raw=True), callback))
        self.between_runs = 0          # messages received while no bag was open
        self.create_service(ResetRun, RESET_SERVICE, self._on_reset)
        self.create_service(Trigger, END_RUN_SERVICE, self._on_end_run)

    def _live_server(self) -> LiveServer | None:
        port = declare(self, 'foxglove_port', -1,
                       'also serve every recorded topic live to Foxglove on this WebSocket port '
                       '(-1: off, 0: any free port)', -1, 65535)
        address = declare(self, 'foxglove_address', '127.0.0.1',
                          'address the live view listens on (0.0.0.0: every interface)')
        backlog = declare(self, 'foxglove_message_backlog', 1024,
                          'live view: messages buffered per client; beyond it the oldest is '
                          'dropped', 16, 1_000_000)
        self.view_every = declare(self, 'foxglove_decimation', 1,
                                  'live view: serve the first and then every n-th message of '
                                  'each topic (the bag keeps every one)', 1, 1000)
        self.viewer_wait_s = declare(
            self, 'foxglove_wait_s', 0.0,
            'live view: wait at most this long (wall s; 0: no wait) for a reading client '
            'before subscribing, so it sees the run from step 0 (the plant waits for the '
            "recorder; keep it below the plant's discovery_timeout_s)", 0.0, 3600.0)
        if port < 0:
            return None
        live = LiveServer(f'esc_stack {self.get_namespace()} (recorder)', address, port, backlog,
                          self.get_logger(), self.resolve_topic_name(topics.CLOCK),
                          lambda: self.get_clock().now().nanoseconds or time.time_ns(),
                          parameter='foxglove_port')
        self.get_logger().info(f'serving the recorded topics live on ws://{address}:{live.port}')
        return live

    def _wait_for_viewer(self, stop: StopFlag) -> None:
        if self.viewer_wait_s <= 0.0:
            return
        self.get_logger().info(f'waiting up to {self.viewer_wait_s:g} s for a viewer')
        deadline = time.monotonic() + self.viewer_wait_s
        while not self.live.viewer_ready() and time.monotonic() < deadline:
            if stop.set:
                return
            time.sleep(0.05)
        if not self.live.viewer_ready():
            self.get_logger().warn(f'no viewer after {self.viewer_wait_s:g} s: recording anyway')

    def _open(self, output: str) -> BagWriter:
        if not output:
            output = f'bags/run_{datetime.now(UTC).strftime("%Y%m%dT%H%M%S")}'
        bag = BagWriter(output, {self.resolved[t]: self.selected[t] for t in self.selected},
                        custom_data={'recorder': 'esc_ros/recorder', 'run_id': str(self.run_id),
                                     'namespace': self.get_namespace()})
        self.get_logger().info(f'recording {len(self.selected)} topics to {output} '
                               f'(on disk within {FLUSH_AGE_S + FLUSH_CHECK_S:.2f} s of reception)')
        return bag

    def _close(self) -> None:
        if self.bag is None:
            return
        self.bag.close()
        counts = dict(self.bag.counts)
        (self.bag.path / 'recorder_counts.json').write_text(json.dumps(counts, indent=2))
        self.get_logger().info(f'bag closed: {sum(counts.values())} messages in {self.bag.path}')
        self.bag = None

    def _on_end_run(self, _request, response: Trigger.Response) -> Trigger.Response:
        """Take everything already delivered (every publisher's last messages of the run
        were acknowledged before the plant calls this), then close the run's bag."""
        path = self.bag.path if self.bag is not None else None
        take_queued(self._raw_subscriptions)
        self._close()
        response.success = True
        response.message = f'recorder: run {self.run_id} ' + (f'closed {path}' if path else 'was closed')
        return response

    def _on_reset(self, request: ResetRun.Request, response: ResetRun.Response) -> ResetRun.Response:
        """A new run: close this run's bag and open the next one (request.bag). Called
        by the plant after every ESC node has ended its run, so their final diagnostics
        (acknowledged, hence already queued here ahead of this request) are in the old bag."""
        response.success = False
        if request.run_id <= self.run_id:
            response.message = (f'recorder: run id {request.run_id} is not after the current run '
                                f'{self.run_id}; give a larger run_id')
            return response
        output = request.bag or (f'bags/run_{request.run_id}_'
                                 f'{datetime.now(UTC).strftime("%Y%m%dT%H%M%S")}')
        if Path(output).exists():
            response.message = f'recorder: bag {output} exists; name another bag or delete it'
            return response
        take_queued(self._raw_subscriptions)
        self._close()
        try:
            bag = self._open(output)
        except OSError as err:
            response.message = (f'recorder: cannot create bag {output}: {err.strerror or err}; '
                                'name a writable directory')
            return response
        self.run_id = request.run_id
        self.bag = bag
        response.success = True
        response.message = f'recorder: run {self.run_id} -> {output}'
        return response

    def _on_message(self, topic: str, data: bytes) -> None:
        self._last_message = time.monotonic()
        view = self._views.get(topic)
        if self.bag is None:
            self.between_runs += 1
            self.get_logger().warn(f'{self.between_runs} message(s) between runs (no bag open), '
                                   f'latest on {topic}: not recorded', throttle_duration_sec=1.0)
        else:
            self.bag.write(topic, data)
        if view is not None:
            view(data)

    def finish(self, executor: SingleThreadedExecutor) -> None:
        """Take everything still queued (until drain_s without a message, at most
        DRAIN_MAX_S: a publisher that keeps going must not hold the stop), then close the
        bag and report the counts."""
        deadline = time.monotonic() + DRAIN_MAX_S
        while time.monotonic() - self._last_message < self.drain_s and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        take_queued(self._raw_subscriptions)
        self._close()
        if self.live is not None:
            self.live.close()
            self.get_logger().info(f'live view stopped; messages served/received per topic: '
                                   f'{self.live.counts()}')


def main(args=None) -> int:
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
