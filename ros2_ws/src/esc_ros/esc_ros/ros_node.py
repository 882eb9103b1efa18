"""rclpy helpers shared by every node: QoS, declared parameters, diagnostics (with the
check of a message's version), timing logs, a clean main loop."""
from collections.abc import Callable, Iterator, Sequence
import contextlib
import dataclasses
import gc
import importlib
import math
import os
from pathlib import Path
import re
import signal
import sys
import tempfile
import threading
import time
import typing
from typing import Any, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
import yaml

from esc_common.config import constraint_text, from_mapping, node_parameters
from esc_common.topics import DIAGNOSTICS, STACK_DEPTH
from esc_common.validation import ConfigError
from esc_ros.node_cli import (
    ParameterDoc,
    RosArgs,
    closest_hint,
    command_line_problem,
    given_parameters,
    help_text,
    parse_ros_args,
    static_node_name,
    undeclared,
    yaml_culprit,
)

T = TypeVar('T')
OK, WARN, ERROR = 0, 1, 2          # DiagnosticStatus levels
THROTTLE_S = 1.0                   # wall s between two reports of the same refusal
#: every node's service for a new run in the same process (esc_interfaces/srv/ResetRun)
RESET_SERVICE = '~/reset'
#: every node's service ending a run of a series (std_srvs/Trigger; its final diagnostics)
END_RUN_SERVICE = '~/end_run'
#: what building a node raises for a bad parameter or file: one line and exit 2
NODE_ERRORS = (ValueError, OSError, ParameterException, yaml.YAMLError)
STRICT_DESCRIPTION = ('refuse (exit 2) a parameter given to this node by name that it does not '
                      'declare, instead of warning; run_stack sets it')
STANDARD_DOCS = (ParameterDoc('strict_parameters', STRICT_DESCRIPTION),
                 ParameterDoc('use_sim_time', 'follow /clock instead of the wall clock (rclpy)'))
TYPE_ERROR = re.compile(r"Trying to set parameter '(?P<name>[^']*)' to '(?P<value>.*)' of type "
                        r"'(?P<got>\w+)', expecting type '(?P<want>\w+)'")
RANGE_ERROR = re.compile(r'Invalid parameter value \((?P<value>.*)\) for parameter\. Reason: .*'
                         r'Min: (?P<low>[^,]+), Max: (?P<high>[^,]+), value: [^:]*: (?P<name>.+)$')


#: Fast DDS default profile of every node's writers (ROS QoS still apply on top): a
#: heartbeat every 0.1 s (Fast DDS's default is 3 s), so a reader acknowledges the last
#: samples within about 0.1 s and waiting for acknowledgements (the end of a run, a
#: node's final diagnostics) costs that, not up to 3 s
WRITER_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <data_writer profile_name="esc_writer" is_default_profile="true"><times>
    <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
  </times></data_writer>
</profiles></dds>
"""


@contextlib.contextmanager
def writer_profile() -> Iterator[None]:
    """WRITER_PROFILE as this process's Fast DDS profile file while rclpy starts, unless a
    profile file is set already (then that one counts) or XML QoS would replace the ROS QoS."""
    if 'FASTRTPS_DEFAULT_PROFILES_FILE' in os.environ \
            or os.environ.get('RMW_FASTRTPS_USE_QOS_FROM_XML') == '1':
        yield
        return
    with tempfile.NamedTemporaryFile('w', prefix='esc_dds_', suffix='.xml') as f:
        f.write(WRITER_PROFILE)
        f.flush()
        os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = f.name
        yield



def take_queued(subscriptions: Sequence[tuple[Any, Callable[[Any], None]]]) -> int:
    """Take every message already in the given subscriptions' reader queues and pass it to
    its callback, until a whole pass takes none (outside the executor: for a service
    callback that must see everything acknowledged before it); the number taken."""
    taken = 0
    while True:
        before = taken
        for subscription, callback in subscriptions:
            got = subscription.handle.take_message(subscription.msg_type, subscription.raw)
            if got is not None:
                callback(got[0])
                taken += 1
        if taken == before:
            return taken


def message_class(type_name: str) -> type:
    """Python class of ``pkg/msg/Name`` (rosidl_runtime_py is not installable here)."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def stack_qos() -> QoSProfile:
    """Reliable, volatile, keep-last STACK_DEPTH: what every ESC node's reader asks for.

    Reliable so the recorder (reliable) matches every publisher and can count what
    they sent; volatile because a late joiner must not act on stale vehicle data.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=STACK_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def publisher_qos() -> QoSProfile:
    """Reliable, transient-local, keep-last STACK_DEPTH: every stack publisher.

    A publisher's "matched" event says that it has found the reader, not that the
    reader has found it; a volatile reader that completes discovery after the first
    samples were sent never gets them. Transient-local lets the recorder (which asks
    for it) fetch those samples from the writer's history; readers that ask for
    volatile (every ESC node, a viewer) still get no history.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=STACK_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def recorder_qos() -> QoSProfile:
    """Reliable keep-all: the recorder's reader never replaces a sample it has not taken
    yet, so a stall of the recorder (disk, scheduling) cannot lose messages;
    transient-local, so samples sent before its side of discovery completed reach it
    from the publisher's history (see :func:`publisher_qos`)."""
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def declare(node: Node, name: str, default: Any, description: str,
            low: float | None = None, high: float | None = None, read_only: bool = True) -> Any:
    """Declare a parameter with a descriptor (and range for numbers); return its value."""
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if low is not None and high is not None:
        if isinstance(default, int) and not isinstance(default, bool):
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(low),
                                                                  to_value=float(high), step=0.0)]
    return node.declare_parameter(name, default, descriptor).value


def declare_config(node: Node, cls: type[T], package: str, filename: str,
                   mutable: tuple[str, ...] = ()) -> T:
    """Declare every field of a core's config dataclass as a parameter (description and
    range from the field's ``spec``; default from the package's installed YAML), then
    build and validate the config from the values in effect. Fields in ``mutable`` may
    be changed at run time (the node handles the change)."""
    defaults = node_parameters(package, filename, node.get_name())
    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if f.name not in defaults:
            raise ValueError(f'{package}/config/{filename}: {node.get_name()}.{f.name} is missing')
        default = defaults[f.name]
        kind = hints[f.name]
        if kind is float:
            default = float(default)
        elif kind in (tuple[float, ...], list[float]):
            default = [float(x) for x in default]
        low, high = meta.get('low'), meta.get('high')
        ranged = kind in (float, int) and low is not None and abs(low) != float('inf') \
            and abs(high) != float('inf')
        rule = constraint_text(meta)
        text = meta['description'] + (f' (one of {list(meta["choices"])})' if meta.get('choices')
                                      else '') + (f' ({rule})' if rule else '')
        values[f.name] = declare(node, f.name, default, text, low if ranged else None,
                                 high if ranged else None, read_only=f.name not in mutable)
    return from_mapping(cls, values, '')


class Diagnostics:
    """Publishes this node's DiagnosticStatus on /diagnostics (reliable, stack depth);
    ``event_callbacks`` go to its publisher."""

    def __init__(self, node: Node, name: str, hardware_id: str = 'esc',
                 event_callbacks: Any = None) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        self.node = node
        self.name = name
        self.hardware_id = hardware_id
        self.pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, publisher_qos(),
                                         event_callbacks=event_callbacks)
        self.count = 0
        self._refused_at: dict[str, float] = {}     # topic -> wall time of its last report

    def publish(self, stamp, level: int, message: str, values: dict[str, Any]) -> None:
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        status = DiagnosticStatus(level=bytes([level]), name=self.name, message=message,
                                  hardware_id=self.hardware_id)
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp
        self.pub.publish(array)
        self.count += 1

    def wrong_version(self, topic: str, msg: Any, stamp, values: dict[str, Any]) -> bool:
        """True if ``msg`` (received on ``topic``) does not carry its class's VERSION: it
        was built against other esc_interfaces and the caller drops it. Said as an ERROR,
        in the log and on /diagnostics (with ``values``), naming the topic, the version got
        and the one expected; at most once per THROTTLE_S per topic."""
        expected = type(msg).VERSION
        if msg.version == expected:
            return False
        now = time.monotonic()
        if now - self._refused_at.get(topic, -math.inf) >= THROTTLE_S:
            self._refused_at[topic] = now
            text = (f'{topic}: message version {msg.version}, expected {expected}; dropped: '
                    'rebuild esc_interfaces for every node')
            self.node.get_logger().error(text)
            self.publish(stamp, ERROR, text, {**values, 'topic': topic,
                                              'version': msg.version, 'expected_version': expected})
        return True


class Stopwatch:
    """Processing-time statistics of a node's step (s)."""

    def __init__(self) -> None:
        self.last = 0.0
        self.total = 0.0
        self.count = 0
        self._start = 0.0

    def __enter__(self) -> 'Stopwatch':
        self._start = time.perf_counter()
        return self

    def __exit__(self, *exc) -> None:
        self.last = time.perf_counter() - self._start
        self.total += self.last
        self.count += 1

    @property
    def mean(self) -> float:
        return self.total / self.count if self.count else 0.0


class StopFlag:
    """Set by SIGINT/SIGTERM; nodes poll it so they can finish work before exiting."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self.signal_name = ''

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum: int, _frame: Any) -> None:
        self.signal_name = signal.Signals(signum).name
        self.event.set()

    @property
    def set(self) -> bool:
        return self.event.is_set()


def make_executor():
    """rclpy's EventsExecutor (Jazzy >= 7.1.4; several times less overhead per callback
    than the SingleThreadedExecutor), else the SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except ImportError:
        return SingleThreadedExecutor()


def _declared_names(node: Node) -> list[str]:
    return list(node.list_parameters([], 0).names)


def check_parameter_names(node: Node, ros: RosArgs) -> None:
    """Warn about every parameter given to this node by name that it does not declare,
    with the closest declared name; with ``strict_parameters`` refuse it instead."""
    strict = declare(node, 'strict_parameters', False, STRICT_DESCRIPTION)
    given = given_parameters(ros, node.get_name(), node.get_namespace())
    for name, close in undeclared(given, _declared_names(node)):
        if strict:
            raise ConfigError(f'{name}: {given[name]!r} is not a parameter of {node.get_name()}'
                              f'{closest_hint(close)}; fix the name or remove it (strict_parameters '
                              'refuses unknown names)')
        node.get_logger().warn(f'parameter {name} is not declared by this node{closest_hint(close)}: '
                               'it has no effect')


def _type_text(kind: str) -> str:
    """'an integer', 'a list of doubles', ... for rclpy's type name (INTEGER, DOUBLE_ARRAY)."""
    word = kind.removesuffix('_ARRAY').lower()
    if kind.endswith('_ARRAY'):
        return f'a list of {word}s'
    return f'{"an" if word[0] in "aeiou" else "a"} {word}'


def type_error_text(name: str, value: str, got: str, want: str) -> str:
    """One line for a parameter given with the wrong type, saying how to write it."""
    if want == 'STRING':
        advice = f"quote it: -p \"{name}:='{value}'\""
        if got == 'BOOL':
            advice += ' (YAML reads true/false/yes/no/on/off as a bool)'
    elif want.startswith('DOUBLE') and got.startswith('INTEGER'):
        advice = 'write numbers with a decimal point, e.g. 1.0'
    elif want == 'BOOL':
        advice = 'write true or false'
    else:
        advice = f'give {_type_text(want)}'
    return f'{name}: {value} is {_type_text(got)}, the parameter is {_type_text(want)}; {advice}'


def parameter_error_text(err: ParameterException, texts: dict[str, str]) -> str:
    """rclpy's refusal of a parameter as one line; ``texts``: the -p values as typed."""
    message = str(err)
    found = TYPE_ERROR.search(message)
    if found:
        name = found['name']
        return type_error_text(name, texts.get(name, found['value']), found['got'], found['want'])
    found = RANGE_ERROR.search(message)
    if found:
        name = found['name']
        return (f'{name}: {texts.get(name, found["value"])} is outside [{found["low"]}, '
                f'{found["high"]}]; choose a value in that range')
    reason, _, names = message.rpartition(': ')
    return f'{names}: {reason}; see --help for the parameters'


def error_text(err: Exception, ros: RosArgs, node: str, namespace: str) -> str:
    """One line for what building a node raised for a bad parameter or file."""
    if isinstance(err, ParameterException):
        return parameter_error_text(err, {name: text for _, name, text in ros.params})
    if isinstance(err, yaml.YAMLError):
        given = given_parameters(ros, node, namespace)
        culprit = yaml_culprit(given)
        reason = getattr(err, 'problem', None) or 'not valid YAML'
        if culprit:
            return (f'{culprit}: {given[culprit]!r} is not valid YAML ({reason}); '
                    f'write a YAML mapping, e.g. -p "{culprit}:=\'{{a.b: 1}}\'"')
        return f'invalid YAML in a parameter ({reason}); check the string parameters'
    return str(err)


@contextlib.contextmanager
def held_stderr() -> Iterator[None]:
    """Hold back what C code writes to fd 2 inside the block; pass it on only if the
    block succeeds (rcl logs its own lines before raising: the node's one line replaces
    them)."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        ok = False
        try:
            yield
            ok = True
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            if ok:
                held.seek(0)
                sys.stderr.write(held.read().decode(errors='replace'))


def init_rclpy(argv: Sequence[str]) -> str:
    """rclpy.init on ``argv`` without rclpy's signal handlers; why it failed ('' if not)."""
    try:
        with held_stderr():
            rclpy.init(args=list(argv), signal_handler_options=SignalHandlerOptions.NO)
    except _rclpy.UnknownROSArgsError as err:
        return (f'--ros-args: unknown argument(s) {err}; remove them (ROS arguments: -p, -r, '
                '--params-file, --log-level, ...)')
    except (_rclpy.RCLError, _rclpy.RCLInvalidROSArgsError) as err:
        text = re.sub(r', at [^,]*:\d+', '', str(err)).replace('failed to initialize rcl: ', '')
        return f'{text}; check the --ros-args (see --help)'
    return ''


def fail(node: str, text: str) -> int:
    """Print the one error line of a node and return its exit code (2)."""
    print(f'[{node}] error: {text}', file=sys.stderr)
    return 2


def spin_node(node: Node, loop: Callable | None, stop: StopFlag) -> int:
    """Spin until SIGINT/SIGTERM (or ``loop`` returns), then ``node.finish()`` if any."""
    executor = make_executor()
    executor.add_node(node)
    code = 0
    if loop is not None:
        code = loop(node, executor, stop)
    else:
        while not stop.set and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finish = getattr(node, 'finish', None)
    if finish is not None:
        finish(executor)
    return code


def run_node(factory: Callable[[StopFlag], Node], args: Sequence[str] | None = None,
             loop: Callable[[Node, SingleThreadedExecutor, StopFlag], int] | None = None) -> int:
    """The whole life of a node process; ``args`` as sys.argv (program name first).

    ``-h``/``--help`` prints usage, the node module's docstring and its parameters, and
    exits 0 without starting ROS. Otherwise the command line is checked, rclpy initialised
    without its signal handlers, the node built, its parameter names checked, and it spins
    until SIGINT/SIGTERM (or ``loop`` returns), finishes (``node.finish()`` if it has one),
    is destroyed and rclpy shut down. A bad parameter, parameters file or argument gives
    one line ``[<node>] error: <parameter>: <value> <what is wrong>; <what to do>`` and
    exit 2. Returns the process exit code."""
    argv = list(sys.argv if args is None else args)
    ros = parse_ros_args(argv[1:])
    name = ros.remaps.get('__node') or static_node_name(factory, Path(argv[0]).stem)
    if ros.wants_help:
        print(help_text(factory, factory.__module__.split('.')[0], Path(argv[0]).name, STANDARD_DOCS))
        return 0
    stop = StopFlag()       # before rclpy.init: a signal during start-up is not lost (and a
    stop.install()          # SIGINT inherited as ignored, e.g. in a background job, is heard)
    with writer_profile():
        return _run(factory, argv, ros, name, loop, stop)


def _run(factory: Callable[[StopFlag], Node], argv: list[str], ros: RosArgs, name: str,
         loop: Callable[[Node, SingleThreadedExecutor, StopFlag], int] | None, stop: StopFlag) -> int:
    problem = command_line_problem(ros, name) or init_rclpy(argv)
    if problem:
        return fail(name, problem)
    node = None
    try:
        node = factory(stop)
        check_parameter_names(node, ros)
        jit = sys.modules.get('esc_common.jit')     # (a node without compiled code: no numba)
        if jit is not None:
            jit.load_cached()       # compiled code in memory before the first step, not in it
        # what start-up built (modules, compiled code, the core) lives for the whole run:
        # out of the cyclic collector's sight, a collection during a step scans only what
        # the run itself allocates (a full collection otherwise cost ~0.1 ms in a step)
        gc.freeze()
        return spin_node(node, loop, stop)
    except NODE_ERRORS as err:      # configuration errors: one line naming the parameter
        return fail(node.get_name() if node else name,
                    error_text(err, ros, name, ros.remaps.get('__ns', '/')))
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


class TimingLog:
    """Per-step wall-clock timings of a node (CSV: step, then ``columns`` in s), for the bus
    benchmark. Disabled when the path is empty."""

    def __init__(self, path: str, columns: Sequence[str] = ('received', 'published', 'processing')
                 ) -> None:
        self.path = path
        self.columns = tuple(columns)
        self.rows: list[str] = []

    @property
    def enabled(self) -> bool:
        return bool(self.path)

    def add(self, step: int, *values: float) -> None:
        if self.path:
            self.rows.append(','.join([str(step), *(f'{v:.9f}' for v in values)]))

    def close(self) -> None:
        """Write the rows (a series' runs overwrite the file: it holds the last run)."""
        if self.path and self.rows:
            with open(self.path, 'w') as f:
                f.write(','.join(('step', *self.columns)) + '\n' + '\n'.join(self.rows) + '\n')
        self.rows = []
