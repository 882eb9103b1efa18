"""foxglove_bridge: serves the stack's topics live to Foxglove (or Lichtblick) over the
Foxglove WebSocket protocol, with Foxglove's own Python SDK (``foxglove-sdk``).

    ros2 run esc_ros foxglove_bridge                       # ws://127.0.0.1:8765
    ros2 run esc_ros foxglove_bridge --ros-args -r __ns:=/car1 -p port:=8766

Each topic is a channel with its ``ros2msg`` schema (the installed .msg definition with
every type it uses) and the CDR bytes exactly as received (raw subscriptions, nothing is
decoded or re-encoded). A message goes out at its header stamp (sim time); the server's
time follows ``/clock``, so Foxglove's timeline is the simulation's. (Only a topic without
a header stamp goes out at the node's clock; ``use_sim_time`` costs a /clock callback per
step, so run_stack leaves it off.)

Off the stack's critical path by construction: the subscriptions are best-effort (a
reliable writer never waits for this node, neither in a step nor in the plant's
end-of-run wait for acknowledgements), keep-last ``depth``, taken in one pass every
``poll_period_s`` (50 wake-ups a second, not one per message), optionally decimated; the
process lowers its own CPU priority to niceness 10 (NICENESS), the SDK's sending threads
run at SCHED_IDLE (foxglove_server); each client has its own bounded
queue in the SDK (``message_backlog``, the oldest message is dropped when it is full), so
a slow client loses messages and a vanished one is just gone: neither holds the bus.
Clients may connect, leave and come back at any time.

Topic names are relative, so a namespace (``-r __ns:=/car1``) or remap moves the bridge
with its car; a topic outside the stack is looked up on the graph every
``discovery_period_s`` until it appears. Parameters and services are not offered to the
client (Foxglove's Parameters / Services panels stay empty); set them on the nodes.
"""
import os
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from esc_common import topics
from esc_ros.foxglove_server import LiveServer
from esc_ros.ros_node import StopFlag, declare, message_class, run_node

#: the CPU niceness the process raises itself to at least, as the recorder runs under
#: run_stack: a viewer must never take CPU from the control loop
NICENESS = 10


class FoxgloveBridgeNode(Node):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('foxglove_bridge')
        port = declare(self, 'port', 8765, 'WebSocket port (0: any free port, said in the log)',
                       0, 65535)
        address = declare(self, 'address', '127.0.0.1',
                          'address to listen on (0.0.0.0: every interface)')
        wanted = declare(self, 'topics', list(topics.STACK_TOPICS),
                         'topics to serve (relative names resolve in the namespace); a topic '
                         'outside the stack is served once it appears on the graph')
        self.every = declare(self, 'decimation', 1,
                             'serve the first and then every n-th message of each topic', 1, 1000)
        self.depth = declare(self, 'depth', 50, 'reader queue per topic (best effort, keep last)',
                             1, 1000)
        poll_s = declare(self, 'poll_period_s', 0.02,
                         'wall s between two takes of every reader queue (what the viewer '
                         'lags at most; a queue holds depth messages)', 0.001, 1.0)
        backlog = declare(self, 'message_backlog', 1024,
                          'messages buffered per client; beyond it the oldest is dropped',
                          16, 1_000_000)
        discovery_s = declare(self, 'discovery_period_s', 1.0,
                              'wall s between graph look-ups for wanted topics not there yet',
                              0.1, 60.0)
        self.qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.depth,
                              reliability=ReliabilityPolicy.BEST_EFFORT,
                              durability=DurabilityPolicy.VOLATILE)
        self.live = LiveServer(f'esc_stack {self.get_namespace()}', address, port, backlog,
                               self.get_logger(), self.resolve_topic_name(topics.CLOCK),
                               self._now_ns)
        # the subscriptions live in a node no executor spins: a timer takes whatever their
        # queues hold in one pass, instead of one executor wake-up per message
        self._reader = rclpy.create_node(
            f'{self.get_name()}_reader', namespace=self.get_namespace(), context=self.context,
            use_global_arguments=False, start_parameter_services=False, enable_rosout=False)
        self._taken: list[tuple] = []
        self.create_timer(poll_s, self._poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.pending = {self.resolve_topic_name(t): topics.STACK_TOPICS.get(t) for t in wanted}
        self._serve_known()
        self._looking = self.create_timer(discovery_s, self._discover,
                                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        if not self.pending:
            self._looking.cancel()
        self.get_logger().info(
            f'serving {len(self.live.served)} topics on ws://{address}:{self.live.port}'
            + (f', waiting for {sorted(self.pending)}' if self.pending else ''))

    def _serve_known(self) -> None:
        for name, type_name in list(self.pending.items()):
            if type_name:
                self._serve(name, type_name)

    def _discover(self) -> None:
        """Serve the wanted topics that have appeared on the graph since the last look."""
        for name, types in self.get_topic_names_and_types():
            if name in self.pending and types:
                self.pending[name] = types[0]
        self._serve_known()
        if not self.pending:
            self._looking.cancel()

    def _serve(self, name: str, type_name: str) -> None:
        try:
            msg_type = message_class(type_name)
            on_message = self.live.serve(name, type_name, self.every)
        except (ImportError, AttributeError, LookupError, ValueError) as err:
            self.get_logger().error(f'not serving {name}: its type {type_name} is not usable here '
                                    f'({err}); install or source the package that defines it')
            del self.pending[name]
            return
        subscription = self._reader.create_subscription(msg_type, name, on_message, self.qos,
                                                        raw=True)
        self._taken.append((subscription, on_message))
        del self.pending[name]

    def _poll(self) -> None:
        """Take what each reader queue holds, at most ``depth`` per queue (bounded: a
        stream faster than the bridge never keeps this callback from returning)."""
        for subscription, callback in self._taken:
            for _ in range(self.depth):
                got = subscription.handle.take_message(subscription.msg_type, True)
                if got is None:
                    break
                callback(got[0])

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds or time.time_ns()

    def finish(self, _executor) -> None:
        """Close every channel and the server; say what went out."""
        self.live.close()
        self._reader.destroy_node()
        self.get_logger().info(f'stopped; messages served/received per topic: {self.live.counts()}')


def main(args=None) -> int:
    # before rclpy starts its threads (DDS receive, the SDK's server): they inherit it
    if os.getpriority(os.PRIO_PROCESS, 0) < NICENESS:
        os.setpriority(os.PRIO_PROCESS, 0, NICENESS)
    return run_node(FoxgloveBridgeNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
