"""plant_sim: the only clock-driven node. Publishes /clock, sensors and ground truth each
20 ms step and applies the brake command of the step.

lockstep: step k+1 starts once the brake command stamped for step k has arrived, or
    after ``command_timeout_s`` of wall time (counted; the driver's pressures are used);
    at once when the plant does not wait for a controller (``wait_for_controller`` false)
    and no brake-command publisher is matched (no ESC, ``run_stack --variant none``).
realtime: a wall-clock timer at 50 Hz x ``time_scale`` applies the newest command; a
    command for step k-1 missing at tick k is a missed deadline, and one older than
    ``command_max_age_steps`` is dropped for the driver's pressures.
In both, no brake command means every wheel gets the master-cylinder pressure, and so
does a command in the safe state (the ESC is passive: the true master-cylinder pressure,
not the command's, which derives from possibly faulty sensors). A command counts for the
step in its ``step`` field; the first one received for a step is used.

Faults (parameter ``faults`` plus the scenario's ``faults:``, see ``faults.py``) change
the sensor samples published, never the truth: each step publishes every delivered
sample in order (none, two, one with a wrong counter, a late one).

While waiting for peers at start the diagnostics say what is missing once a second
(stamped sim time 0).

A series of runs in the same processes (``keep_alive``): at the end of a run the plant
calls ``~/end_run`` of every node in ``reset_nodes`` (the ESC nodes first: they publish
their final diagnostics of the run, acknowledged; then the recorder, which closes the
run's bag), writes the run summary, and waits for the service ``esc/reset``
(esc_interfaces/srv/ResetRun; refused while a run is going). A reset builds the new
run's plant (scenario, overrides, car, faults; the noise and stepping parameters
persist), forwards the request, with the cars resolved, to every node's ``~/reset``,
answers once all succeeded, and starts stepping from step 0. If a node refuses or does
not answer, the answer says which and the plant keeps waiting (a reset with a larger run
id repairs it). At the end the plant waits until every reader acknowledged
everything, with one deadline for all publishers (ACK_DEADLINE_S): a reader that died
without unmatching (SIGKILL: DDS notices only after its 20 s lease) cannot hold the exit.
Live readers acknowledge within about 0.1 s because the plant's writers send a heartbeat
every 0.1 s (esc_ros.ros_node.WRITER_PROFILE, every node's; Fast DDS's default is 3 s,
and a reader acknowledges the last samples only in answer to a heartbeat).
"""
import json
import math
from pathlib import Path
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
import yaml

from esc_common import topics
from esc_common.signals import BrakeTargets, MasterRelative
from esc_common.validation import ConfigError
from esc_interfaces.msg import BrakeCommand, PlantTruth, SensorData
from esc_interfaces.srv import ResetRun
from esc_plant_sim.faults import check_within, describe, faults_from_text
from esc_plant_sim.offline import make_plant
from esc_plant_sim.scenario import load_scenario
from esc_plant_sim.sensors import CHANNELS, PROFILES, SensorNoise, noise_profile
from esc_ros.bag_analysis import PLANT_DIAGNOSTICS
from esc_ros.conversions import brakes_from_msg, pose_message, sensor_message, step_stamp, truth_message
from esc_ros.esc_node import DIAGNOSTIC_EVERY, HEARTBEAT_S
from esc_ros.ros_node import (
    OK,
    WARN,
    Diagnostics,
    StopFlag,
    TimingLog,
    declare,
    publisher_qos,
    run_node,
    stack_qos,
)

ACK_DEADLINE_S = 0.5    # wall s for all readers to acknowledge everything at the end
RESET_SERVICE = 'esc/reset'
#: the nodes a reset is forwarded to (their ~/reset and ~/end_run services)
RESET_NODES = ['estimator', 'tire_identifier', 'supervisor', 'coordinator', 'recorder']
#: end of a run: the nodes in the order of the control chain, each group after the one
#: before it acknowledged its outputs, so every node has its inputs of the last step when
#: it reports, and the recorder everything when it closes the bag (others in reset_nodes
#: go before the recorder)
END_RUN_ORDER = (('estimator',), ('tire_identifier', 'supervisor'), ('coordinator',))


def mapping_parameter(name: str, text: str) -> dict | None:
    """A string parameter holding a YAML mapping, read (None when empty)."""
    parsed = yaml.safe_load(text) if text else None
    if parsed is not None and not isinstance(parsed, dict):
        raise ValueError(f'parameter {name}: {text!r} is not a YAML mapping')
    return parsed


class PlantSimNode(Node):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('plant_sim')
        self.stop = stop
        scenario = declare(self, 'scenario', 'paper_high_mu_turn_brake',
                           'scenario name (installed scenarios/) or path to a scenario YAML')
        overrides = declare(self, 'scenario_overrides', '',
                            'YAML mapping of dotted scenario fields to values, e.g. '
                            '"{driver.steering.amplitude_deg: 180}"')
        vehicle = declare(self, 'vehicle', '', "the plant's car: name, car folder or plant.yaml "
                          "path; '' = the scenario's car")
        self._declare_stepping()
        rate = declare(self, 'integration_rate_hz', 1000.0,
                       'fixed RK4 rate of the plant, a multiple of 50 Hz', 50.0, 20000.0)
        noise = self._declare_noise()
        self._declare_outputs()
        self._declare_series()
        self.rate, self.noise = rate, noise
        self.plant = self._build(scenario, overrides, vehicle, self._declare_faults_text(),
                                 'parameter faults')
        self.period_ns = int(round(self.plant.period * 1e9))
        self.run_id = 0
        self.state = 'starting'            # starting | running | idle | resetting
        self._next: tuple | None = None    # (plant, summary path) of the run a reset accepted
        self._create_endpoints()
        self._init_counters()
        self._announce()

    def _build(self, scenario: str, overrides: str, vehicle: str, faults: str, source: str):
        """The plant of a run, warmed up; raises ValueError/ConfigError/OSError naming
        what is wrong."""
        parsed = mapping_parameter('scenario_overrides', overrides)
        fault_list = faults_from_text(faults, source)
        plant = make_plant(scenario, vehicle or None, self.rate, self.noise, parsed, fault_list)
        check_within(fault_list, plant.scenario.duration, source)
        plant.warm_up()
        return plant

    def _announce(self) -> None:
        self.get_logger().info(
            f'run {self.run_id}: scenario {self.plant.scenario.name} ({self.plant.scenario.duration} s), '
            f'vehicle {self.plant.model.vehicle.name}, {self.mode}, {self.rate:.0f} Hz internal'
            + (f'; faults: {describe(self.plant.faults)}' if self.plant.faults else ''))

    # ---- set-up --------------------------------------------------------------------
    def _declare_stepping(self) -> None:
        """How steps are paced, and what must be up before the first one."""
        self.mode = declare(self, 'mode', 'lockstep', 'lockstep | realtime')
        if self.mode not in ('lockstep', 'realtime'):
            raise ValueError(f"parameter mode: {self.mode!r} is not 'lockstep' or 'realtime'")
        self.time_scale = declare(self, 'time_scale', 1.0,
                                  'realtime only: sim seconds per wall second', 0.01, 100.0)
        self.command_timeout = declare(self, 'command_timeout_s', 1.0,
                                       'lockstep: wall time to wait for the brake command', 0.001, 60.0)
        self.max_age = declare(self, 'command_max_age_steps', 5,
                               'realtime: steps a brake command stays valid', 0, 1000)
        self.wait_subscribers = declare(self, 'wait_for_subscribers', 1,
                                        'matched subscriptions needed on the sensor topic '
                                        'before the first step (the recorder counts)', 0, 100)
        self.extra_readers = declare(self, 'extra_readers', 0,
                                     'readers beyond the stack\'s on every plant topic (a viewer '
                                     'such as foxglove_bridge), added to what the first step '
                                     'waits for', 0, 100)
        self.wait_recorder = declare(self, 'wait_for_recorder', True,
                                     'wait for a matched subscription on every plant topic '
                                     '(clock, truth, diagnostics) before the first step')
        self.wait_controller = declare(self, 'wait_for_controller', True,
                                       'lockstep: wait for a brake-command publisher at start')
        self.discovery_timeout = declare(self, 'discovery_timeout_s', 20.0,
                                         'wall time allowed for discovery at start', 0.1, 600.0)

    def _declare_noise(self) -> SensorNoise:
        seed = declare(self, 'noise_seed', 0, 'seed of the sensor noise', 0, 2**31 - 1)
        profile = declare(self, 'noise_profile', '',
                          "named sensor set replacing the noise_* lists: '' (the lists), "
                          f'{" or ".join(PROFILES)} (esc_plant_sim/sensors.py, production_noise)')
        std = declare(self, 'noise_std', [0.0] * len(CHANNELS),
                      f'sensor noise standard deviation, SI, in the order {list(CHANNELS)}')
        bias = declare(self, 'noise_bias', [0.0] * len(CHANNELS),
                       f'sensor bias, SI, in the order {list(CHANNELS)}')
        resolution = declare(self, 'noise_resolution', [0.0] * len(CHANNELS),
                             f'sensor quantisation step, SI (0: none), in the order {list(CHANNELS)}')
        teeth = declare(self, 'encoder_teeth', 0,
                        'wheel speeds from the tooth edges of a ring of this many teeth (0: ideal)',
                        0, 1000)
        if profile:
            if any(any(v) for v in (std, bias, resolution)) or teeth:
                raise ValueError(f'parameter noise_profile: {profile!r} replaces noise_std, '
                                 'noise_bias, noise_resolution and encoder_teeth; leave those '
                                 'at their zero defaults or set noise_profile to empty')
            return noise_profile(profile, seed)
        for name, values in (('noise_std', std), ('noise_bias', bias),
                             ('noise_resolution', resolution)):
            if len(values) != len(CHANNELS):
                raise ValueError(f'parameter {name}: needs {len(CHANNELS)} values, got {len(values)}')
        return SensorNoise(dict(zip(CHANNELS, std, strict=True)),
                           dict(zip(CHANNELS, bias, strict=True)), seed,
                           dict(zip(CHANNELS, resolution, strict=True)), teeth)

    def _declare_faults_text(self) -> str:
        return declare(self, 'faults', '',
                       'fault injection: YAML/JSON list of fault mappings added to the '
                       "scenario's, e.g. '[{channel: yaw_rate, kind: dropout, start_s: 3.0, "
                       "end_s: 3.5}]' (kinds and fields: esc_plant_sim/faults.py; '' = none)")

    def _declare_series(self) -> None:
        """A series of runs in the same processes (service esc/reset)."""
        self.keep_alive = declare(self, 'keep_alive', False,
                                  'after a run, wait for esc/reset (a new run in the same '
                                  'processes) instead of exiting')
        self.reset_nodes = declare(self, 'reset_nodes', list(RESET_NODES),
                                   'nodes whose ~/reset a reset is forwarded to, in order '
                                   '(names relative to this namespace)')
        self.reset_timeout = declare(self, 'reset_timeout_s', 10.0,
                                     'wall time for every node to answer a reset', 0.1, 600.0)

    def _declare_outputs(self) -> None:
        """The run summary and the timing log, written at the end."""
        self.summary_path = declare(self, 'summary_path', '',
                                    'write a JSON run summary here at the end (optional)')
        self.timing = TimingLog(declare(self, 'timing_log', '',
                                        'write per-step wall times (sensor published, brake '
                                        'command arrived) as CSV here at the end (benchmark)'),
                                ('sensor_published', 'command_arrived'))
        self._published_at: dict[int, float] = {}
        self._command_at: dict[int, float] = {}

    def _create_endpoints(self) -> None:
        # DDS-level matching (not graph discovery) decides when the first step may go out;
        # the writers are transient-local, so a recorder whose side of the matching
        # completes after step 0 went out still receives it (ros_node.publisher_qos).
        self.matched: dict[str, int] = {}
        self.clock_pub = self._publisher(Clock, topics.CLOCK, publisher_qos())
        self.sensor_pub = self._publisher(SensorData, topics.SENSORS, publisher_qos())
        self.truth_pub = self._publisher(PlantTruth, topics.PLANT_TRUTH, publisher_qos())
        self.pose_pub = self._publisher(PoseStamped, topics.PLANT_POSE, publisher_qos())
        self.diag = Diagnostics(
            self, PLANT_DIAGNOSTICS, 'plant',
            PublisherEventCallbacks(matched=self._matched(topics.DIAGNOSTICS)))
        self.create_subscription(
            BrakeCommand, topics.BRAKE_COMMAND, self._on_command, stack_qos(),
            event_callbacks=SubscriptionEventCallbacks(matched=self._matched(topics.BRAKE_COMMAND)))
        self.create_service(ResetRun, RESET_SERVICE, self._on_reset)
        self._reset_client_node = None
        if self.keep_alive:
            # the calls to the nodes: a node of its own, spun inside the service callback
            # by its own executor (the plant's executor is busy with that callback); only
            # for a series, so a single run announces no extra endpoints in discovery
            self._reset_client_node = rclpy.create_node(
                f'{self.get_name()}_reset_client', namespace=self.get_namespace(),
                context=self.context)
            self._reset_executor = SingleThreadedExecutor(context=self.context)
            self._reset_executor.add_node(self._reset_client_node)
            self._run_clients = {
                (name, kind): self._reset_client_node.create_client(srv, f'{name}/{kind}')
                for name in self.reset_nodes for kind, srv in (('reset', ResetRun), ('end_run', Trigger))}

    # ---- reset: a new run in the same processes --------------------------------------
    def _on_reset(self, request: ResetRun.Request, response: ResetRun.Response) -> ResetRun.Response:
        response.success = False
        if self.state != 'idle':
            why = 'a run is going' if self.state == 'running' else f'the plant is {self.state}'
            response.message = (f'plant_sim: reset refused: {why}'
                                + ('' if self.keep_alive else ' (start plant_sim with keep_alive:=true '
                                   'to run a series)') + '; call esc/reset after the run ends')
            return response
        if request.run_id <= self.run_id:
            response.message = (f'plant_sim: run id {request.run_id} is not after the current run '
                                f'{self.run_id}; give a larger run_id')
            return response
        self.state = 'resetting'
        try:
            response.message = self._reset(request)
            response.success = not response.message
        finally:
            self.state = 'idle'
        if response.success:
            self.run_id = request.run_id
            response.message = (f'run {self.run_id}: {self._next[0].scenario.name}, vehicle '
                                f'{self._next[0].model.vehicle.name}; stepping from step 0')
            self.get_logger().info(f'reset: {response.message}')
        else:
            self._next = None
            self.get_logger().error(f'reset to run {request.run_id} failed: {response.message}')
        return response

    def _reset(self, request: ResetRun.Request) -> str:
        """Build the run's plant and forward the request to every node; '' on success,
        else the one line saying what failed."""
        scenario = request.scenario or self.plant.scenario.name
        try:
            overrides = mapping_parameter('scenario_overrides', request.scenario_overrides)
            esc_car = request.vehicle or load_scenario(scenario, overrides).vehicle
            plant = self._build(scenario, request.scenario_overrides,
                                request.plant_vehicle or esc_car, request.faults, 'request faults')
        except (ValueError, ConfigError, OSError, yaml.YAMLError) as err:
            return f'plant_sim: {err}'
        forwarded = ResetRun.Request(
            run_id=request.run_id, scenario=scenario, scenario_overrides=request.scenario_overrides,
            vehicle=esc_car, plant_vehicle=request.plant_vehicle or esc_car,
            variant=request.variant, faults=request.faults, bag=request.bag,
            summary_path=request.summary_path)
        problem = self._forward('reset', forwarded)
        if not problem:
            self._next = (plant, request.summary_path)
        return problem

    def _forward(self, kind: str, request) -> str:
        """Call service ``kind`` of every node in reset_nodes: for ``end_run`` group by
        group in END_RUN_ORDER, for ``reset`` the ESC nodes together; the recorder last in
        both (so the ESC nodes' final diagnostics reach its bag). '' if all succeeded,
        else the one line saying which did not; a failed group does not stop the later
        ones (the recorder still closes its bag)."""
        chained = [n for group in END_RUN_ORDER for n in group]
        others = [n for n in self.reset_nodes if n not in chained and n != 'recorder']
        if kind == 'end_run':
            groups = [[n for n in group if n in self.reset_nodes] for group in END_RUN_ORDER]
            groups.append(others)
        else:
            groups = [[n for n in self.reset_nodes if n != 'recorder']]
        groups.append([n for n in self.reset_nodes if n == 'recorder'])
        problems = [self._call(names, kind, request) for names in groups if names]
        return '; '.join(p for p in problems if p)

    def _call(self, names: list[str], kind: str, request) -> str:
        missing = [n for n in names if not self._run_clients[n, kind].service_is_ready()]
        if missing:
            return (f'no {kind} service on {missing}: start those nodes, or leave them out of '
                    'the plant\'s reset_nodes')
        futures = {n: self._run_clients[n, kind].call_async(request) for n in names}
        deadline = time.monotonic() + self.reset_timeout
        while not all(f.done() for f in futures.values()) and time.monotonic() < deadline:
            self._reset_executor.spin_once(timeout_sec=0.02)
        late = [n for n, f in futures.items() if not f.done()]
        if late:
            return f'{late} did not answer {kind} within {self.reset_timeout} s'
        refused = [f.result().message for f in futures.values() if not f.result().success]
        return '; '.join(refused)

    def destroy_node(self) -> None:
        if self._reset_client_node is not None:
            self._reset_executor.shutdown()
            self._reset_client_node.destroy_node()
        super().destroy_node()

    def _start_next(self) -> None:
        """Make the run a reset accepted the current one."""
        self.plant, self.summary_path = self._next
        self._next = None
        self._init_counters()
        self.diag.count = 0
        self._published_at.clear()
        self._command_at.clear()
        self._announce()

    def _init_counters(self) -> None:
        # step -> the first brake command received for that step
        self._commands: dict[int, BrakeTargets] = {}
        self._commands_seen = False
        self.published = {t: 0 for t in (topics.CLOCK, topics.SENSORS, topics.PLANT_TRUTH, topics.PLANT_POSE)}
        self.timeouts = 0
        self.deadline_misses = 0
        self.stale_fallbacks = 0
        self.rejected_commands = 0
        self.safe_state_steps = 0
        self.overruns = 0
        self._step_time = 0.0

    def _matched(self, topic: str):
        self.matched[topic] = 0

        def record(info) -> None:
            self.matched[topic] = info.current_count
        return record

    def _publisher(self, msg_type, topic: str, qos):
        return self.create_publisher(
            msg_type, topic, qos, event_callbacks=PublisherEventCallbacks(matched=self._matched(topic)))

    # ---- inputs --------------------------------------------------------------------
    def _on_command(self, msg: BrakeCommand) -> None:
        step = self.plant.step_index
        if self.diag.wrong_version(topics.BRAKE_COMMAND, msg, step_stamp(step, self.period_ns),
                                   {'step': step}):
            self.rejected_commands += 1
            return
        self._commands.setdefault(msg.step, brakes_from_msg(msg))
        self._commands_seen = True
        if self.timing.enabled:
            self._command_at.setdefault(msg.step, time.time())

    def _command_for(self, step: int) -> np.ndarray | MasterRelative | None:
        """The brake target for ``step``: its command, in realtime else the newest one at
        most ``command_max_age_steps`` old; None (the driver's pressure) without one or
        in the safe state."""
        entry = self._commands.get(step)
        if entry is None and self.mode == 'realtime':
            older = [s for s in self._commands if 0 < step - s <= self.max_age]
            entry = self._commands[max(older)] if older else None
        if entry is None:
            self.stale_fallbacks += int(self._commands_seen)
            return None
        if entry.safe_state:
            self.safe_state_steps += 1
        return entry.hydraulics_target()

    # ---- outputs -------------------------------------------------------------------
    def _publish_sample(self) -> None:
        started = time.perf_counter()
        sensor, truth = self.plant.sample()
        step = sensor.step
        # a command answers the samples of its step published from now on: keep only older
        # ones (realtime may use them), not one ahead from a faulty counter
        self._commands = {s: c for s, c in self._commands.items() if step - self.max_age - 1 <= s < step}
        clock = Clock()
        clock.clock = step_stamp(step, self.period_ns)
        # the sensor samples first: they start the control chain; clock and truth follow
        for delivered in self.plant.deliveries(sensor):
            self.sensor_pub.publish(sensor_message(delivered, self.period_ns))
            self.published[topics.SENSORS] += 1
        if self.timing.enabled:
            self._published_at[step] = time.time()
        self.clock_pub.publish(clock)
        self.truth_pub.publish(truth_message(truth, self.period_ns))
        self.pose_pub.publish(pose_message(truth, self.period_ns))
        for topic in (topics.CLOCK, topics.PLANT_TRUTH, topics.PLANT_POSE):
            self.published[topic] += 1
        if step % DIAGNOSTIC_EVERY == 0:
            problems = self.timeouts + self.deadline_misses + self.rejected_commands
            self.diag.publish(clock.clock, WARN if problems else OK,
                              'commands late or missing' if problems else 'running', self._counters())
        self._step_time += time.perf_counter() - started

    def _counters(self) -> dict[str, int]:
        return {'step': self.plant.step_index, 'lockstep_timeouts': self.timeouts,
                'deadline_misses': self.deadline_misses, 'stale_fallbacks': self.stale_fallbacks,
                'realtime_overruns': self.overruns, 'rejected_commands': self.rejected_commands,
                'safe_state_steps': self.safe_state_steps,
                'invalid_brake_targets': self.plant.invalid_targets}

    # ---- run -----------------------------------------------------------------------
    def _wait_for_peers(self, executor: SingleThreadedExecutor) -> bool:
        """Wait until the needed readers (and the controller) are matched; meanwhile say
        what is missing on /diagnostics once a second (when a reader of it is matched, so
        the published count stays what the readers got)."""
        deadline = time.monotonic() + self.discovery_timeout
        need_controller = self.mode == 'lockstep' and self.wait_controller
        need = {topics.SENSORS: self.wait_subscribers}
        if self.wait_recorder:
            need.update({t: 1 for t in (topics.CLOCK, topics.PLANT_TRUTH, topics.PLANT_POSE,
                                        topics.DIAGNOSTICS)})
        need = {t: n + self.extra_readers for t, n in need.items()}
        if need_controller:
            need[topics.BRAKE_COMMAND] = 1
        heartbeat = time.monotonic() + HEARTBEAT_S
        matched_at = None
        while not self.stop.set and time.monotonic() < deadline:
            missing = {t: n for t, n in need.items() if self.matched[t] < n}
            if missing:
                matched_at = None
            elif matched_at is None:
                matched_at = time.monotonic()
            elif time.monotonic() - matched_at >= topics.MATCH_SETTLE_S:
                return True             # the readers' side of discovery settled meanwhile
            if time.monotonic() >= heartbeat:
                heartbeat += HEARTBEAT_S
                if self.matched[topics.DIAGNOSTICS] and missing:
                    self._publish_waiting(missing)
            executor.spin_once(timeout_sec=0.05)
        if not self.stop.set:
            self.get_logger().error(
                f'peers missing after {self.discovery_timeout} s: matched {self.matched}, '
                f'needed {need}; start the recorder/stack in the same ROS_DOMAIN_ID, or set '
                'wait_for_subscribers / wait_for_recorder / wait_for_controller')
        return False

    def _publish_waiting(self, missing: dict[str, int]) -> None:
        what = ', '.join(f'{t} {self.matched[t]}/{n} '
                         + ('publishers' if t == topics.BRAKE_COMMAND else 'subscribers')
                         for t, n in missing.items())
        self.diag.publish(step_stamp(0, self.period_ns), WARN, f'waiting for peers: {what}',
                          {f'matched[{t}]': f'{self.matched[t]}/{n}' for t, n in missing.items()})

    def _wait_for_acks(self) -> list[str]:
        """Wait until every matched reader acknowledged everything, one deadline for all
        publishers; the topics still unacknowledged then."""
        deadline = time.monotonic() + ACK_DEADLINE_S
        unacknowledged = []
        for topic, pub in ((topics.CLOCK, self.clock_pub), (topics.SENSORS, self.sensor_pub),
                           (topics.PLANT_TRUTH, self.truth_pub), (topics.PLANT_POSE, self.pose_pub),
                           (topics.DIAGNOSTICS, self.diag.pub)):
            remaining = max(0.0, deadline - time.monotonic())
            if not pub.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9))):
                unacknowledged.append(topic)
        if unacknowledged:
            self.get_logger().warn(f'not acknowledged within {ACK_DEADLINE_S} s on {unacknowledged}: '
                                   'a reader died or is stuck; exiting anyway')
        return unacknowledged

    def run(self, executor: SingleThreadedExecutor, stop: StopFlag) -> int:
        if not self._wait_for_peers(executor):
            return 0 if stop.set else 1
        self.get_logger().info(f'peers matched {self.matched}; stepping')
        while True:
            self.state = 'running'
            self._first_step_at = time.time()
            started = time.monotonic()
            if self.mode == 'lockstep':
                self._run_lockstep(executor)
            else:
                self._run_realtime(executor)
            wall = time.monotonic() - started
            unacknowledged = self._wait_for_acks()
            self._ack_wait_s = time.monotonic() - started - wall
            if self.keep_alive:
                problem = self._forward('end_run', Trigger.Request())
                if problem:
                    self.get_logger().error(f'end of run {self.run_id}: {problem}')
            self._write_summary(wall, unacknowledged)
            if not self.keep_alive or self.stop.set:
                return 0
            self.state = 'idle'
            self.get_logger().info(f'run {self.run_id} done; waiting for {RESET_SERVICE}')
            while self._next is None and not self.stop.set:
                executor.spin_once(timeout_sec=0.05)
            if self.stop.set:
                return 0
            self._start_next()

    def _run_lockstep(self, executor: SingleThreadedExecutor) -> None:
        while not self.stop.set:
            self._publish_sample()
            if self.plant.done:
                return
            step = self.plant.step_index
            if not self.wait_controller and not self.matched[topics.BRAKE_COMMAND]:
                executor.spin_once(timeout_sec=0.0)       # no ESC: nothing to wait for
                self.plant.advance(self._command_for(step))
                continue
            deadline = time.monotonic() + self.command_timeout
            while step not in self._commands and time.monotonic() < deadline and not self.stop.set:
                executor.spin_once(timeout_sec=max(0.0, deadline - time.monotonic()))
            if step not in self._commands:
                self.timeouts += 1
                self.get_logger().warn(f'lockstep: no brake command for step {step} within '
                                       f'{self.command_timeout} s; applying driver pressures',
                                       throttle_duration_sec=1.0)
            self.plant.advance(self._command_for(step))

    def _run_realtime(self, executor: SingleThreadedExecutor) -> None:
        period = self.plant.period / self.time_scale
        next_tick = time.monotonic()
        self._publish_sample()
        while not self.stop.set and not self.plant.done:
            next_tick += period
            if time.monotonic() - next_tick > period:
                next_tick = time.monotonic()       # overrun: re-anchor instead of bursting
                self.overruns += 1
            while not self.stop.set:
                remaining = next_tick - time.monotonic()
                if remaining <= 0.0:
                    break
                executor.spin_once(timeout_sec=remaining)
            step = self.plant.step_index
            if step not in self._commands:
                self.deadline_misses += 1
            self.plant.advance(self._command_for(step))
            self._publish_sample()

    def _write_summary(self, wall: float, unacknowledged: list[str]) -> None:
        sim = self.plant.time
        summary = {
            'run_id': self.run_id, 'scenario': self.plant.scenario.name,
            'vehicle': self.plant.model.vehicle.name,
            'mode': self.mode, 'faults': describe(self.plant.faults),
            'first_step_unix_s': self._first_step_at,
            'steps': self.plant.step_index + 1, 'sim_time_s': sim,
            'wall_time_s': wall, 'real_time_factor': sim / wall if wall > 0 else None,
            'published': {**self.published, topics.DIAGNOSTICS: self.diag.count},
            'unacknowledged_topics': unacknowledged,
            'end_of_run_ack_wait_s': self._ack_wait_s,
            **{k: v for k, v in self._counters().items() if k != 'step'},
            'sample_publish_ms_mean': 1e3 * self._step_time / max(1, self.plant.step_index + 1),
        }
        self.get_logger().info(f'done: {summary["steps"]} steps, {sim:.2f} s sim in {wall:.2f} s '
                               f'wall, {self.timeouts} lockstep timeouts')
        if self.summary_path:               # whole or not at all: a series waits for it
            path = Path(self.summary_path)
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_name(path.name + '.partial')
            partial.write_text(json.dumps(summary, indent=2))
            partial.replace(path)
        for k, t in sorted(self._published_at.items()):
            self.timing.add(k, t, self._command_at.get(k, math.nan))
        self.timing.close()


def main(args=None) -> int:
    return run_node(PlantSimNode, args, loop=lambda node, ex, stop: node.run(ex, stop))


if __name__ == '__main__':
    raise SystemExit(main())
