"""The bus benchmark's floor: what rclpy costs here for the stack's topology alone.

Relay processes stand in for the four ESC nodes with their subscriptions and
publications (same topics, message types and QoS; fan-out of the sensors to the
estimator, coordinator and recorder and of the vehicle state to the identifier,
supervisor and coordinator; fan-in at the coordinator), and the real recorder records
every topic. Each relay publishes its output of step k, a prebuilt message with the step
and stamp set, as soon as it has the inputs the real node waits for (the driving input
of step k; tire parameters of step k-1 where the real node uses them; the coordinator:
sensors, vehicle state and yaw-moment command of step k). A lockstep driver in place of
the plant publishes sensors, clock and truth per step and waits for the brake command.
No ESC computation, no conversion: the difference to the stack is the stack's own work.

    python -m esc_bringup.relay_floor <estimator|tire_identifier|supervisor|coordinator>
    python -m esc_bringup.relay_floor plant --steps 5000 --output floor.json
"""
import argparse
import json
from pathlib import Path
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from esc_common import topics
from esc_interfaces.msg import BrakeCommand, PlantTruth, SensorData
from esc_ros.conversions import step_stamp
from esc_ros.ros_node import make_executor, message_class, publisher_qos, stack_qos

#: role: (driving input, other inputs of the same step, inputs of the step before, outputs)
ROLES = {
    'estimator': (topics.SENSORS, (), (topics.TIRE_PARAMETERS,), (topics.VEHICLE_STATE,)),
    'tire_identifier': (topics.VEHICLE_STATE, (), (), (topics.TIRE_PARAMETERS,)),
    'supervisor': (topics.VEHICLE_STATE, (), (topics.TIRE_PARAMETERS,),
                   (topics.YAW_MOMENT, topics.SUPERVISOR_DEBUG)),
    'coordinator': (topics.SENSORS, (topics.VEHICLE_STATE, topics.YAW_MOMENT),
                    (topics.TIRE_PARAMETERS,), (topics.BRAKE_COMMAND,)),
}
PERIOD_NS = 20_000_000


def msg_type(topic: str) -> type:
    """The message class of a stack topic."""
    return message_class(topics.STACK_TOPICS[topic])


def prebuilt(topic: str):
    msg = msg_type(topic)()
    msg.version = msg.VERSION
    return msg


class Relay(Node):
    """One ESC node's place in the graph, doing none of its work."""

    def __init__(self, role: str) -> None:
        super().__init__(role)
        self.driving, self.same_step, self.step_before, outputs = ROLES[role]
        qos, out_qos = stack_qos(), publisher_qos()
        self.pubs = [(self.create_publisher(msg_type(t), t, out_qos), prebuilt(t)) for t in outputs]
        self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, out_qos)   # as every node has
        self.seen: dict[str, set[int]] = {t: set() for t in (self.driving, *self.same_step,
                                                              *self.step_before)}
        self.published: set[int] = set()
        for topic in self.seen:
            self.create_subscription(msg_type(topic), topic,
                                     lambda msg, topic=topic: self.on_message(topic, msg), qos)

    def on_message(self, topic: str, msg) -> None:
        """Publish the step this message completes (its own, or the next one for an
        input of the step before)."""
        self.seen[topic].add(msg.step)
        for step in (msg.step, msg.step + 1):
            if step not in self.published and self.ready(step):
                for pub, out in self.pubs:
                    out.step = step
                    out.header.stamp = step_stamp(step, PERIOD_NS)
                    pub.publish(out)
                self.published.add(step)
                for table in (*self.seen.values(), self.published):
                    table.discard(step - 2)

    def ready(self, step: int) -> bool:
        return (step in self.seen[self.driving]
                and all(step in self.seen[t] for t in self.same_step)
                and all(step == 0 or step - 1 in self.seen[t] for t in self.step_before))


class FloorPlant(Node):
    """The plant's place: sensors, clock and truth per step, then wait for the brake command."""

    def __init__(self) -> None:
        super().__init__('plant_sim')
        qos = publisher_qos()
        self.sensor_pub = self.create_publisher(SensorData, topics.SENSORS, qos)
        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, qos)
        self.truth_pub = self.create_publisher(PlantTruth, topics.PLANT_TRUTH, qos)
        self.pose_pub = self.create_publisher(PoseStamped, topics.PLANT_POSE, qos)
        self.pose = PoseStamped()
        self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos)
        self.sensors, self.truth, self.clock = prebuilt(topics.SENSORS), prebuilt(topics.PLANT_TRUTH), Clock()
        self.arrived: dict[int, float] = {}
        self.create_subscription(BrakeCommand, topics.BRAKE_COMMAND, self.on_command, stack_qos())

    def on_command(self, msg: BrakeCommand) -> None:
        self.arrived.setdefault(msg.step, time.perf_counter())

    def ready(self) -> bool:
        """Every relay and the recorder connected, as the stack is before its step 0:
        each relay output has its readers of the stack (topics.STACK_READERS)."""
        outputs = {t for *_, out in ROLES.values() for t in out}
        return (self.sensor_pub.get_subscription_count() >= 3
                and self.truth_pub.get_subscription_count() >= 1
                and all(self.count_publishers(topics.absolute(t)) >= 1
                        and self.count_subscribers(topics.absolute(t)) >= topics.STACK_READERS[t]
                        for t in outputs))

    def run(self, executor, steps: int, timeout: float = 1.0) -> dict:
        deadline = time.monotonic() + 60.0
        while not self.ready() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if not self.ready():
            raise RuntimeError('relay floor: the relays and the recorder did not connect within 60 s')
        time.sleep(0.5)                      # as the stack: DDS endpoints settle
        published = np.full(steps, np.nan)
        timeouts = 0
        started = time.perf_counter()
        for k in range(steps):
            self.sensors.step = self.truth.step = k
            self.sensors.header.stamp = self.truth.header.stamp = self.clock.clock = \
                self.pose.header.stamp = step_stamp(k, PERIOD_NS)
            published[k] = time.perf_counter()
            self.sensor_pub.publish(self.sensors)
            self.clock_pub.publish(self.clock)
            self.truth_pub.publish(self.truth)
            self.pose_pub.publish(self.pose)
            wait_until = time.monotonic() + timeout
            while k not in self.arrived and time.monotonic() < wait_until:
                executor.spin_once(timeout_sec=max(0.0, wait_until - time.monotonic()))
            timeouts += k not in self.arrived
        wall = time.perf_counter() - started
        latency = np.array([self.arrived.get(k, np.nan) for k in range(steps)]) - published
        latency = latency[np.isfinite(latency)] * 1e3
        return {'steps': steps, 'lockstep_timeouts': timeouts,
                'real_time_factor': steps * PERIOD_NS * 1e-9 / wall,
                'sensor_to_brake_command': {'median_ms': float(np.median(latency)),
                                            'p99_ms': float(np.percentile(latency, 99)),
                                            'n': int(latency.size)}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('role', choices=(*ROLES, 'plant'))
    parser.add_argument('--steps', type=int, default=5000)
    parser.add_argument('--output', help='plant: write the JSON result here')
    args = parser.parse_args(argv)
    rclpy.init()
    executor = make_executor()
    node = FloorPlant() if args.role == 'plant' else Relay(args.role)
    executor.add_node(node)
    try:
        if args.role == 'plant':
            result = node.run(executor, args.steps)
            text = json.dumps(result, indent=2)
            if args.output:
                Path(args.output).write_text(text)
            print(text)
        else:
            while rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    except RuntimeError as err:
        print(f'[relay_floor] error: {err}', file=sys.stderr)
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
