"""Base of the four ESC nodes: vehicle and timing parameters, subscriptions that refuse a
message of another version, step-keyed inputs with a plausibility gate on the step
counter, diagnostics with a liveness heartbeat, counting publishers, a reset service
for a new run in the same process, clean finish. Imports rclpy (node side only).

Diagnostics are stamped with the newest sim stamp the node has seen (zero before any
input), never with wall time, so every bag's stamps lie within the run's sim time.

A series of runs in one process (both services called by plant_sim, see its docstring):
``~/end_run`` (std_srvs/Trigger, at the end of a run) publishes the run's final
diagnostic ('run end', the counts the node published in the run, as at shutdown) and
pauses the liveness check until the next input; ``~/reset`` (esc_interfaces/srv/ResetRun,
from plant_sim's ``esc/reset``) ends the run first if that has not happened, then
rebuilds everything a fresh process would start with: the core from the run's car
calibration (learnt tire parameters, filter and observer states, offsets, the fault
memory and its latches, the step sequence: a reset is a new drive cycle), and a new
epoch whose first step must be 0 (or one of the max_gap after it, if 0 was lost), so a
late message of the old run cannot start it. What persists
is the process and its parameters (the ESC configuration YAML, timeouts, strictness).
Refused, with nothing changed, for a run id not greater than the current one or a car
that does not load.
"""
from collections.abc import Callable
import time
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger

from esc_common import topics
from esc_common.config import node_parameters
from esc_common.signals import prior_tires
from esc_common.step_gate import Verdict
from esc_common.step_inputs import StepInputs
from esc_common.validation import ConfigError
from esc_common.vehicle import load_vehicle
from esc_interfaces.srv import ResetRun
from esc_ros.adapters import Messages
from esc_ros.conversions import stamp_ns
from esc_ros.ros_node import (
    END_RUN_SERVICE,
    ERROR,
    OK,
    RESET_SERVICE,
    WARN,
    Diagnostics,
    StopFlag,
    Stopwatch,
    TimingLog,
    declare,
    publisher_qos,
    stack_qos,
    take_queued,
)

DIAGNOSTIC_EVERY = 50     # steps
HEARTBEAT_S = 1.0         # wall s between liveness checks
ACK_WAIT_S = 2.0          # wall s the final diagnostics of a run may wait for acknowledgement
READERS_WAIT_S = 30.0     # wall s of waiting for the outputs' readers before an ERROR line


class EscNode(Node):
    def __init__(self, name: str, package: str, config_file: str, stop: StopFlag,
                 driving: str) -> None:
        super().__init__(name)
        self.stop = stop
        self.package = package
        self.config_file = config_file
        defaults = node_parameters(package, config_file, name)
        vehicle = declare(self, 'vehicle', str(defaults.get('vehicle', 'd_class_sedan')),
                          'car name (esc_common/config/vehicles/<car>/esc.yaml), car folder or esc.yaml path')
        self.vehicle = load_vehicle(vehicle)
        self.run_id = 0
        self.input_timeout = declare(
            self, 'input_timeout_s', float(defaults.get('input_timeout_s', 0.1)),
            'wall time to wait for a missing input of a step before acting without it', 0.0, 60.0)
        self.timing = TimingLog(declare(self, 'timing_log', '',
                                        'write per-step wall timings (CSV) here at exit'))
        self.liveness_timeout = declare(
            self, 'liveness_timeout_s', float(defaults.get('liveness_timeout_s', 1.0)),
            f'wall time without a message on {driving} after which the diagnostics go to ERROR '
            '(checked every second, also before the first input)', 0.05, 600.0)
        self.wait_for_readers = declare(
            self, 'wait_for_readers', bool(defaults.get('wait_for_readers', False)),
            f'subscribe to {driving} only once every publisher of this node has matched its '
            'readers in the stack (esc_common.topics.STACK_READERS: the consumers and the '
            'recorder; publisher-side DDS matching); run_stack sets it')
        self.extra_readers = declare(
            self, 'extra_readers', 0,
            'readers beyond the stack\'s on every output (a viewer such as foxglove_bridge) '
            'that wait_for_readers also waits for', 0, 100)
        self._deferred: list[tuple] = []
        self._subscriptions_taken: list[tuple] = []      # (subscription, callback)
        self._said_missing = False
        self.qos = stack_qos()
        self.diag = Diagnostics(self, f'{package}: {name}')
        self.driving = driving
        self.inputs = StepInputs(driving)
        self.sent: dict[str, int] = {}        # per published topic (diagnostics: self.diag.count)
        self._pubs: dict[str, Any] = {}
        self._new_epoch()
        # timeouts run on the wall clock: in lockstep the sim clock stops when inputs are missing
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.02, self.poll, clock=steady)
        self.create_timer(HEARTBEAT_S, self._heartbeat, clock=steady)
        self.create_service(ResetRun, RESET_SERVICE, self._on_reset)
        self.create_service(Trigger, END_RUN_SERVICE, self._on_end_run)

    def _new_epoch(self, first_step: int | None = None) -> None:
        """What a run starts with, apart from the core: no inputs, no stamp, counts at 0;
        ``first_step``: see StepGate.reset (None at start: a node started mid-run joins)."""
        self.inputs.reset(first_step)
        self.last_stamp = Time()
        self._last_input = time.monotonic()
        self._silent = False
        self.sent = dict.fromkeys(self.sent, 0)
        self.diag.count = 0
        self.watch = Stopwatch()
        self.level = OK
        self.message = 'waiting for input'
        self.run_open = True           # False between end_run and the next input or reset
        v = self.vehicle
        self.prior = prior_tires(v.cornering_stiffness_front, v.cornering_stiffness_rear, v.mu_prior)

    def build_core(self) -> None:
        """(Re)build ``self.core`` from ``self.vehicle`` and the node's configuration."""
        raise NotImplementedError

    def reset_problem(self, request: ResetRun.Request) -> str:
        """Why this node cannot start ``request``'s run ('' if it can); checked before
        anything changes."""
        return ''

    def apply_reset(self, request: ResetRun.Request) -> None:
        """The node-specific part of a reset (after the core is rebuilt)."""

    def _on_reset(self, request: ResetRun.Request, response: ResetRun.Response) -> ResetRun.Response:
        response.success = False
        if request.run_id <= self.run_id:
            response.message = (f'{self.get_name()}: run id {request.run_id} is not after the '
                                f'current run {self.run_id}; give a larger run_id')
            return response
        try:
            vehicle = load_vehicle(request.vehicle) if request.vehicle else self.vehicle
        except (ConfigError, FileNotFoundError) as err:
            response.message = f'{self.get_name()}: {err}'
            return response
        problem = self.reset_problem(request)
        if problem:
            response.message = f'{self.get_name()}: {problem}'
            return response
        if self.run_open:
            self._final_report('run end')
        self.vehicle = vehicle
        self.build_core()
        self.apply_reset(request)
        self._new_epoch(first_step=0)
        self.run_id = request.run_id
        response.success = True
        response.message = f'{self.get_name()}: run {self.run_id}, vehicle {vehicle.name}'
        self.get_logger().info(f'reset: {response.message}')
        return response

    def _on_end_run(self, _request, response: Trigger.Response) -> Trigger.Response:
        """The run's final report, after everything already delivered to this node has
        been processed (the plant calls the nodes in chain order, each after the one
        before it acknowledged its outputs, so the last step's inputs are all here)."""
        take_queued(self._subscriptions_taken)
        if self.run_open:
            self._final_report('run end')
            self.run_open = False
        response.success = True
        response.message = f'{self.get_name()}: run {self.run_id} ended at step {self.last_step}'
        return response

    @property
    def last_step(self) -> int:
        """Newest step this node has produced an output for (-1: none in this epoch)."""
        return self.inputs.processed

    def subscribe(self, msg_type: type, topic: str, key: str,
                  value: Callable[[Any], Any] | None = None) -> None:
        """Subscribe ``topic`` as the input ``key``: each message goes through
        :meth:`receive` (stored as ``value(msg)``, the message itself without ``value``),
        then what is ready is processed (:meth:`poll`)."""
        def on_message(msg) -> None:
            if self.receive(topic, key, msg, value):
                self.poll()
        if key == self.driving and self.wait_for_readers:
            self._deferred.append((msg_type, topic, on_message))
            self._waiting_since = time.monotonic()
            self._matched_at: float | None = None
            self._reader_timer = self.create_timer(
                0.01, self._subscribe_when_read, clock=Clock(clock_type=ClockType.STEADY_TIME))
            return
        self._subscribe_now(msg_type, topic, on_message)

    def _subscribe_now(self, msg_type: type, topic: str, on_message: Callable[[Any], None]) -> None:
        subscription = self.create_subscription(msg_type, topic, on_message, self.qos)
        self._subscriptions_taken.append((subscription, on_message))

    def _readers_missing(self) -> dict[str, str]:
        outputs = {**self._pubs, topics.DIAGNOSTICS: self.diag.pub}
        need = {topic: topics.STACK_READERS.get(topic, 0) + self.extra_readers for topic in outputs}
        return {topic: f'{pub.get_subscription_count()}/{need[topic]}'
                for topic, pub in outputs.items() if pub.get_subscription_count() < need[topic]}

    def _subscribe_when_read(self) -> None:
        """Create the deferred driving subscription once every output has its readers;
        say once, as an ERROR, what is missing after READERS_WAIT_S."""
        missing = self._readers_missing()
        if missing:
            if time.monotonic() - self._waiting_since > READERS_WAIT_S and not self._said_missing:
                self._said_missing = True
                self.get_logger().error(
                    f'outputs still without their readers after {READERS_WAIT_S:.0f} s (matched: '
                    f'{missing}): not listening to {self.driving} yet; start the missing nodes '
                    '(the recorder records every topic) or set wait_for_readers:=false')
            self._matched_at = None
            return
        if self._matched_at is None:
            self._matched_at = time.monotonic()
        if time.monotonic() - self._matched_at < topics.MATCH_SETTLE_S:
            return                   # the readers' side of discovery settles meanwhile
        self._reader_timer.cancel()
        self.destroy_timer(self._reader_timer)
        for msg_type, topic, on_message in self._deferred:
            self._subscribe_now(msg_type, topic, on_message)
            self.get_logger().info(f'every output matched its readers; subscribed to {topic}')
        self._deferred.clear()

    def receive(self, topic: str, key: str, msg: Any,
                value: Callable[[Any], Any] | None = None) -> bool:
        """Store a message from ``topic`` as the input ``key`` of its step if it has its
        class's VERSION and a plausible step counter; True if stored. Another version is
        an ERROR (Diagnostics.wrong_version); a rejected, duplicate or late counter is
        reported. A message not stored is not used."""
        if self.diag.wrong_version(topic, msg, self.last_stamp, {'step': self.last_step}):
            return False
        verdict = self.inputs.add(key, msg.step, value(msg) if value else msg)
        if key != self.driving:
            return verdict.accepted
        if not verdict.accepted:
            level = ERROR if verdict is Verdict.REJECT else WARN
            self._counter_fault(level, f'{key}: {self.inputs.gate.last_reason}')
            return False
        self._last_input = time.monotonic()
        self.run_open = True
        if self._silent:
            self._silent = False
            self.get_logger().info(f'input on {self.driving} again')
        stamp = msg.header.stamp
        newer = stamp_ns(stamp) >= stamp_ns(self.last_stamp)
        if newer or verdict is not Verdict.ACCEPT:
            self.last_stamp = stamp
        if verdict is not Verdict.ACCEPT:          # resynchronised or reverted
            self._counter_fault(WARN, f'{key}: {self.inputs.gate.last_reason}')
        return True

    def _counter_fault(self, level: int, message: str) -> None:
        counts = self.inputs.gate.counts
        self.get_logger().warn(message, throttle_duration_sec=1.0)
        self.diag.publish(self.last_stamp, level, message, {
            'step': self.last_step, 'rejected_steps': counts.rejected,
            'duplicate_steps': counts.duplicate, 'late_steps': counts.late,
            'resyncs': counts.resyncs, 'ignored_inputs': self.inputs.ignored})

    def _heartbeat(self) -> None:
        """Liveness: ERROR 'no input for X s' when the driving topic has been silent for
        liveness_timeout_s (published only while someone listens to /diagnostics)."""
        if self._deferred:
            self._last_input = time.monotonic()          # not listening yet: not silent
            self.get_logger().info(f'waiting for the readers of its outputs (matched: '
                                   f'{self._readers_missing()})', throttle_duration_sec=5.0)
            return
        silent_for = time.monotonic() - self._last_input
        if silent_for < self.liveness_timeout or self.diag.pub.get_subscription_count() == 0 \
                or not self.run_open:          # between the runs of a series: silence is normal
            return
        if not self._silent:
            self.get_logger().error(f'no input on {self.driving} for {silent_for:.1f} s: '
                                    'ESC passive (telltale on); check the nodes upstream')
        self._silent = True
        self.level, self.message = ERROR, f'no input for {silent_for:.1f} s'
        self.diag.publish(self.last_stamp, ERROR,
                          f'no input on {self.driving} for {silent_for:.1f} s',
                          {'step': self.last_step, 'telltale': 'on', 'input': self.driving,
                           'silent_s': f'{silent_for:.1f}'})

    def publisher(self, msg_type, topic: str):
        pub = self.create_publisher(msg_type, topic, publisher_qos())
        self._pubs[topic] = pub
        self.sent[topic] = 0
        return pub

    def send(self, messages: Messages) -> None:
        """Publish (topic, message) pairs (from esc_ros.adapters), counted per topic."""
        for topic, msg in messages:
            self._pubs[topic].publish(msg)
            self.sent[topic] += 1

    def poll(self) -> None:
        """Process what is ready, or what has waited longer than the timeout."""

    def process_with_tires(self, process: Callable[[int, Any, str], None]) -> None:
        """``process(step, tires, note)`` for each pending step in order, as soon as its
        tire parameters are there (:meth:`tires_for`); stops at the first still waiting."""
        for step in self.inputs.pending():
            tires, note = self.tires_for(step)
            if tires is None:
                return
            process(step, tires, note)

    def tires_for(self, step: int):
        """(tire parameters for step ``step``, note) or (None, '') to keep waiting.

        The ones identified at the previous step of the chain: the step this node
        processed last (k-1 normally; after a step the chain skipped, e.g. a rejected
        counter, the one before it, so nobody waits for parameters that cannot come);
        before the identifier has said anything (first step, or a node started mid-run)
        the calibration's (esc.yaml) priors; if the wanted ones have not come within
        input_timeout_s, the newest ones, with a note."""
        wanted = self.last_step if self.last_step >= 0 else step - 1
        tires = self.inputs.get('tires', wanted)
        if tires is not None:
            return tires, ''
        if self.last_step < 0 and self.inputs.newest('tires', step) is None:
            return self.prior, ''
        if self.inputs.age(step) >= self.input_timeout:
            tires = self.inputs.newest('tires', step) or self.prior
            return tires, f'tire parameters of step {wanted} missing; using step {tires.step}'
        return None, ''

    def report(self, stamp, step: int, level: int, message: str,
               values: Callable[[], dict[str, Any]]) -> None:
        """Diagnostics every DIAGNOSTIC_EVERY steps and whenever the level or message
        changes, with the node-specific ``values()`` (only built when published)."""
        changed = level != self.level or message != self.message
        if level == WARN and changed:
            self.get_logger().warn(f'step {step}: {message}', throttle_duration_sec=1.0)
        elif level == ERROR and changed:
            self.get_logger().error(f'step {step}: {message}', throttle_duration_sec=1.0)
        self.level, self.message = level, message
        if changed or step % DIAGNOSTIC_EVERY == 0:
            self.diag.publish(stamp, level, message, {
                'step': step, 'run_id': self.run_id, 'vehicle': self.vehicle.name,
                'processing_time_ms': f'{1e3 * self.watch.last:.3f}',
                'processing_time_mean_ms': f'{1e3 * self.watch.mean:.3f}',
                'input_age_ms': f'{1e3 * self.inputs.age(step):.3f}', **values()})

    def _final_report(self, message: str) -> None:
        """The run's last diagnostics, with what this node published in it (read by
        esc_ros.bag_analysis.delivery_counts), acknowledged by every reader (at most
        ACK_WAIT_S for all)."""
        from rclpy.duration import Duration
        counts = {f'published[{t}]': n for t, n in self.sent.items()}
        counts[f'published[{topics.DIAGNOSTICS}]'] = self.diag.count + 1   # this one included
        self.diag.publish(self.last_stamp, self.level, message,
                          {'step': self.last_step, 'run_id': self.run_id, **counts})
        deadline = time.monotonic() + ACK_WAIT_S
        for pub in [*self._pubs.values(), self.diag.pub]:
            remaining = max(0.0, deadline - time.monotonic())
            pub.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))

    def finish(self, executor: SingleThreadedExecutor) -> None:
        """Final diagnostics with the published counts (unless end_run gave them and
        nothing came since), acknowledged before exit."""
        if self.run_open:
            self._final_report('shutdown')
        self.timing.close()
