"""Commands that behave: a bad parameter, parameters file or argument gives one line
naming the node and the parameter and exit 2, never a traceback; --help prints usage and
starts nothing; a misspelt parameter is warned about (refused in strict mode) while
shared /** sections stay valid; replay refuses damaged and implausible bags with one
line and stops within 0.5 s of SIGINT/SIGTERM; run_stack's accounting and wording.

The node commands run as real processes (each in an isolated ROS_DOMAIN_ID), all of one
test at once, so the file takes seconds, not a minute.
"""
import importlib
from pathlib import Path
import shutil
import signal
import struct
import subprocess
import sys
import time

from mcap.reader import make_reader
import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
import yaml

from esc_bringup.bus_testing import isolated_domain, node_env, wait_for_graph
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.stack_processes import params_file
from esc_common import topics
from esc_ros.bag_analysis import delivery_counts
from esc_ros.bag_io import BagWriter, typestore
from esc_ros.replay import main as replay

ROOT = Path(__file__).resolve().parents[4]
ROS2 = str(ROOT / 'scripts' / 'ros2')
REFERENCE = ROOT / 'bags' / 'reference' / 'high_mu_proposed'
#: (package, executable, --ros-args ..., the parameter or file the one error line names)
BAD_COMMANDS = [
    ('esc_supervisor', 'supervisor', ['-p', 'horizon:=0'], 'horizon: 0 is outside [1, 100]'),
    ('esc_supervisor', 'supervisor', ['-p', 'variant:=off'], "quote it: -p \"variant:='off'\""),
    ('esc_plant_sim', 'plant_sim', ['-p', 'time_scale:=1000'], 'time_scale: 1000 is an integer'),
    # the README's example as typed, unquoted: the shell splits it, rcl would take a map
    ('esc_plant_sim', 'plant_sim', ['-p', 'scenario_overrides:={driver.steering.amplitude_deg:', '180}'],
     "scenario_overrides: {driver.steering.amplitude_deg: 180} is a YAML mapping"),
    ('esc_plant_sim', 'plant_sim', ['-p', "scenario_overrides:='{a: 1'"],
     "scenario_overrides: '{a: 1' is not valid YAML"),
    ('esc_plant_sim', 'plant_sim', ['-p', 'noise_std:=[1, 2.0]'], 'noise_std: [1, 2.0] mixes item types'),
    ('esc_estimators', 'tire_identifier', ['-p', 'mu_bounds:=[1.3, 0.1]'],
     'mu_bounds: [1.3, 0.1] is not a [low, high] pair'),
    ('esc_estimators', 'estimator', ['--params-file', '/nonexistent/params.yaml'],
     '--params-file /nonexistent/params.yaml: file not found'),
    ('esc_estimators', 'estimator', ['--bogus'], "unknown argument(s) ['--bogus']"),
    ('esc_coordinator', 'coordinator', ['-p', 'use_sim_time:=1'], 'use_sim_time: 1 is an integer'),
    ('esc_coordinator', 'coordinator', ['-p', 'vehicle:=no_such_car'], "vehicle 'no_such_car' not found"),
    ('esc_ros', 'recorder', ['-p', 'drain_s:=-1.0'], 'drain_s: -1.0 is outside [0.0, 10.0]'),
]
HELP = [('esc_plant_sim', 'plant_sim', 'time_scale'), ('esc_ros', 'recorder', 'drain_s'),
        ('esc_ros', 'foxglove_bridge', 'decimation'),
        ('esc_estimators', 'estimator', 'lateral_gain'), ('esc_estimators', 'tire_identifier', 'mu_bounds'),
        ('esc_supervisor', 'supervisor', 'horizon'), ('esc_coordinator', 'coordinator', 'slip_limit'),
        ('esc_bringup', 'run_stack', '--scenario'), ('esc_ros', 'replay', '--rate'),
        ('esc_evaluation', 'fmvss126', '--variant'), ('esc_evaluation', 'reproduce_paper', '--offline'),
        ('esc_plant_sim', 'offline_run', 'scenario')]


def finished(p: subprocess.Popen, timeout: float) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``p`` once it has exited."""
    out, err = p.communicate(timeout=timeout)
    return p.returncode, out, err


def run_all(commands: list[list[str]], env: dict, cwd: Path, timeout: float = 60.0) -> list:
    """Run the commands at once; their CompletedProcess-like (returncode, stdout, stderr)."""
    procs = [subprocess.Popen(c, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for c in commands]
    try:
        return [finished(p, timeout) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()


@pytest.fixture(scope='module')
def bad_command_results(tmp_path_factory):
    with isolated_domain() as domain:
        commands = [[ROS2, 'run', package, exe, '--ros-args', *args]
                    for package, exe, args, _ in BAD_COMMANDS]
        return run_all(commands, node_env(domain), tmp_path_factory.mktemp('bad'))


@pytest.mark.bus
@pytest.mark.parametrize('index', range(len(BAD_COMMANDS)),
                         ids=[f'{c[1]} {" ".join(c[2])}' for c in BAD_COMMANDS])
def test_a_bad_parameter_gives_one_line_naming_it_and_exit_2(bad_command_results, index):
    _, exe, _, expected = BAD_COMMANDS[index]
    code, out, err = bad_command_results[index]
    errors = [line for line in (out + err).splitlines() if 'error' in line.lower()]
    assert 'Traceback' not in out + err, err
    assert code == 2 and len(errors) == 1, err
    assert errors[0].startswith(f'[{exe}] error: ') and expected in errors[0], errors[0]


@pytest.mark.bus
def test_help_on_every_executable_prints_usage_and_starts_nothing(tmp_path):
    with isolated_domain() as domain:
        outcomes = run_all([[ROS2, 'run', package, exe, '--help'] for package, exe, _ in HELP],
                           node_env(domain), tmp_path)
    for (_, exe, mentioned), (code, out, err) in zip(HELP, outcomes, strict=True):
        assert code == 0 and out.startswith('usage:') and mentioned in out, (exe, out[:300], err)
        assert 'Traceback' not in err, err
    assert list(tmp_path.iterdir()) == []           # no bag, no result directory


@pytest.mark.bus
def test_a_misspelt_parameter_is_warned_about_and_refused_in_strict_mode(tmp_path):
    shared = tmp_path / 'shared.yaml'             # keys of other nodes: not misspellings
    shared.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'output': 'bags/x',
                                                                  'use_sim_time': False}}}))
    files = ['--params-file', params_file('esc_supervisor', 'supervisor.yaml'), '--params-file', str(shared)]
    base = [ROS2, 'run', 'esc_supervisor', 'supervisor', '--ros-args', *files]
    with isolated_domain() as domain:
        env = node_env(domain)
        # the refused one first: its publisher, gone, must not count as one of the two below
        code, _, err = run_all([base + ['-p', 'horizn:=4', '-p', 'strict_parameters:=true']], env,
                               tmp_path)[0]
        running = [subprocess.Popen(c, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                   for c in (base + ['-p', 'horizn:=4'], base + ['-p', 'strict_parameters:=true'])]
        try:
            assert wait_for_graph(domain, {'/esc/yaw_moment_command': (2, 0)}, timeout=30.0)
            for p in running:
                assert p.poll() is None
                p.send_signal(signal.SIGINT)
            (warned_code, _, warned), (strict_code, _, strict_err) = [finished(p, 20) for p in running]
        finally:
            for p in running:
                if p.poll() is None:
                    p.kill()
    assert 'Traceback' not in err + warned + strict_err
    assert code == 2 and err.strip().splitlines()[-1].startswith(
        "[supervisor] error: horizn: 4 is not a parameter of supervisor (did you mean horizon?)"), err
    assert warned_code == 0 and 'parameter horizn is not declared by this node (did you mean horizon?)' \
        in warned, warned
    assert strict_code == 0 and 'error' not in strict_err.lower() and 'WARN' not in strict_err, strict_err


HIGH = 'paper_high_mu_turn_brake'
OPTION_ERRORS = [
    ('esc_plant_sim.offline_cli', [HIGH, '--set', 'a={'], "--set 'a={': '{' is not valid"),
    ('esc_plant_sim.offline_cli', [HIGH, '--rate', '-5'], 'rate_hz -5.0 must be'),
    ('esc_bringup.run_stack', ['--set', 'a={'], "[run_stack] error: --set 'a={'"),
    ('esc_bringup.run_stack', ['--variant', 'fancy'], "argument --variant: invalid choice: 'fancy'"),
    ('esc_pipeline.closed_loop', ['nope'], "closed_loop: scenario 'nope' not found"),
    ('esc_evaluation.fmvss', ['--variant', 'fancy', '--offline'], "invalid choice: 'fancy'"),
]


@pytest.mark.parametrize('module, args, expected', OPTION_ERRORS,
                         ids=[' '.join(a) for _, a, _ in OPTION_ERRORS])
def test_a_bad_option_gives_a_clear_last_line_and_exit_2(module, args, expected, tmp_path,
                                                         monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    try:
        code = importlib.import_module(module).main(args)
    except SystemExit as exit_:                  # argparse: usage, then the error line
        code = exit_.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and expected in err[-1], err
    assert list(tmp_path.iterdir()) == []        # refused before anything was written


# ---- replay ------------------------------------------------------------------------
def clock_message(t_ns: int) -> bytes:
    from rosgraph_msgs.msg import Clock
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(t_ns, 1_000_000_000)
    return serialize_message(clock)


def diagnostics_message(t_ns: int, name: str, message: str = 'ok', values: dict | None = None) -> bytes:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    status = DiagnosticStatus(name=name, message=message,
                              values=[KeyValue(key=k, value=str(v)) for k, v in (values or {}).items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp.sec, array.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    return serialize_message(array)


def small_bag(path: Path, diagnostics: list[tuple[int, bytes]]) -> Path:
    """/clock over 1 s plus the given (stamp, /diagnostics message)."""
    writer = BagWriter(path, {topics.CLOCK: 'rosgraph_msgs/msg/Clock',
                              topics.DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray'})
    for k in range(51):
        writer.write(topics.CLOCK, clock_message(k * 20_000_000))
    for _, data in sorted(diagnostics):
        writer.write(topics.DIAGNOSTICS, data)
    writer.close()
    return path


def test_replay_refuses_a_bag_whose_time_span_is_bogus(tmp_path, capsys):
    """A shutdown diagnostic stamped with wall time: the bag claims to last 57 years."""
    wall = 1_797_000_000_000_000_000
    bag = small_bag(tmp_path / 'bogus', [(0, diagnostics_message(0, 'a')),
                                         (wall, diagnostics_message(wall, 'a', 'shutdown'))])
    assert replay([str(bag), '--wait-subscribers', '0']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f'replay: {bag}: implausible time span'), err
    assert "['/diagnostics']" in err[0] and '--topics /clock' in err[0], err
    ok = small_bag(tmp_path / 'ok', [(980_000_000, diagnostics_message(980_000_000, 'a'))])
    assert replay([str(ok), '--topics', '/nothing']) == 2       # the check passes, the topic does not exist
    assert "['/nothing'] not in" in capsys.readouterr().err


def flipped(data: bytes, offset: int, mask: int) -> bytes:
    return data[:offset] + bytes([data[offset] ^ mask]) + data[offset + 1:]


def chunk_flips(mcap: Path) -> dict[str, tuple[int, int]]:
    """(offset, bit mask) of single-bit flips in the largest chunk of an MCAP file: in its
    compressed, CRC-checked data and in its record length."""
    with mcap.open('rb') as f:
        chunk = max(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_length)
    return {'chunk_data': (chunk.chunk_start_offset + chunk.chunk_length // 2, 0x01),
            'chunk_length': (chunk.chunk_start_offset + 3, 0x01)}


def damaged_copies(tmp_path: Path) -> dict[str, Path]:
    """Copies of the reference bag, each with its .mcap truncated, random, empty or
    bit-flipped (the committed bag itself is never touched)."""
    mcap = next(REFERENCE.glob('*.mcap'))
    data = mcap.read_bytes()
    variants = {'truncated': data[:len(data) // 2], 'random': bytes(range(256)) * (len(data) // 256),
                'empty': b''}
    variants.update({f'flipped_{name}': flipped(data, *flip) for name, flip in chunk_flips(mcap).items()})
    copies = {}
    for name, content in variants.items():
        copies[name] = tmp_path / name
        shutil.copytree(REFERENCE, copies[name])
        (copies[name] / mcap.name).write_bytes(content)
    return copies


def assert_refused_as_damaged(bag: Path, capsys) -> None:
    assert replay([str(bag), '--topics', topics.CLOCK, '--wait-subscribers', '0']) == 2, bag
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f'replay: {bag}') and 'damaged' in err[0], err
    assert 'bag_recover' in err[0], err


def test_replay_refuses_damaged_bags_with_one_line(tmp_path, capsys):
    mcap = next(REFERENCE.glob('*.mcap'))
    before = mcap.stat().st_mtime_ns
    copies = damaged_copies(tmp_path)
    assert len(copies) == 5
    for bag in copies.values():
        assert_refused_as_damaged(bag, capsys)
    assert mcap.stat().st_mtime_ns == before


def test_replay_refuses_a_flipped_stamp_in_a_bag_without_crcs(tmp_path, capsys):
    """rosbags' writer (older recordings) stores no CRCs and no compression: the high bit
    of one log time (an OverflowError part-way through a replay before) or of one header
    stamp is found by comparing the two."""
    path = tmp_path / 'plain'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topics.CLOCK, 'rosgraph_msgs/msg/Clock', typestore=typestore())
        for k in range(51):
            writer.write(conn, k * 20_000_000, clock_message(k * 20_000_000))
    mcap = next(path.glob('*.mcap'))
    data = mcap.read_bytes()
    at = data.find(struct.pack('<Q', 500_000_000))     # the log time of the message at 0.5 s
    for name, offset in (('log_time', at + 7), ('header_stamp', at + 16 + 4 + 3)):
        shutil.copytree(path, tmp_path / name)
        (tmp_path / name / mcap.name).write_bytes(flipped(data, offset, 0x40))
        assert_refused_as_damaged(tmp_path / name, capsys)


@pytest.mark.bus
@pytest.mark.parametrize('stop, code', [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_replay_stops_within_half_a_second_of_a_signal(stop, code):
    """--rate 0.001 puts the next message 20 s away: the wait must be sliced."""
    with isolated_domain() as domain:
        p = subprocess.Popen([sys.executable, '-m', 'esc_ros.replay', str(REFERENCE), '--topics',
                              topics.CLOCK, '--rate', '0.001', '--wait-subscribers', '0'],
                             env=node_env(domain), stderr=subprocess.PIPE, text=True)
        try:
            for line in p.stderr:
                if 'replaying' in line:
                    break
            time.sleep(0.3)
            sent = time.monotonic()
            p.send_signal(stop)
            assert p.wait(5) == code
            assert time.monotonic() - sent < 0.5
        finally:
            if p.poll() is None:
                p.kill()


# ---- run_stack ----------------------------------------------------------------------
def test_unreported_diagnostics_are_not_counted_as_received_too_many(tmp_path):
    """The plant wrote no summary (interrupted): its 6 diagnostics made '/diagnostics': -6."""
    node = 'esc_estimators: estimator'
    messages = [(k, diagnostics_message(k, 'esc_plant_sim: plant_sim')) for k in range(6)]
    messages += [(k, diagnostics_message(k, node)) for k in range(3)]
    messages.append((9, diagnostics_message(9, node, 'shutdown', {'published[/diagnostics]': 4,
                                                                  'published[esc/vehicle_state]': 0})))
    bag = small_bag(tmp_path / 'bag', messages)
    sent, recorded = delivery_counts(bag, {})
    assert sent == {'/diagnostics': 4, '/esc/vehicle_state': 0}
    assert recorded['/diagnostics'] == 4
    sent, recorded = delivery_counts(bag, {'published': {'/diagnostics': 6, '/clock': 51}})
    assert sent['/diagnostics'] == recorded['/diagnostics'] == 10 and sent['/clock'] == recorded['/clock']


def test_a_stop_we_asked_for_is_not_reported_as_a_death(tmp_path, capsys):
    with ProcessSupervisor(tmp_path / 'logs') as sup:
        sup.start('target', ['sleep', '30'])
        sup.start('stopped', ['sleep', '30'])
        sup.start('failing', ['sh', '-c', 'sleep 1; exit 3'])
        sup.stop('stopped')
        assert sup.wait_for('target', 10.0) is None       # returns when 'failing' exits
    err = capsys.readouterr().err
    assert 'stopped' not in err and 'died' not in err, err
    assert '[run_stack] failing exited with code 3 before target finished' in err, err
