"""Bus benchmark (JSON): the five-node stack on real DDS, against its floor.

Lockstep (high-mu paper scenario, proposed ESC): latency from the plant's sensor
publication to the brake command's arrival at the plant (median, p99), broken down per
hop (transport into a node, processing in it), per-node processing time, and the
real-time factor. Floor: the relay stand-ins of esc_bringup.relay_floor (the stack's
topology, topics, types and QoS, the real recorder, no ESC work) and the stack on the
100 m circle, each ``--floor-steps`` steps, run in turn (floor, stack, floor, ...)
``--repeats`` times; the stack's figures as ratios to the floor's (medians over the
repeats, with their spread). Real time (60 s on the 100 m circle, proposed ESC): missed
20 ms deadlines (a brake command for step k-1 not there at tick k) and p99 period
jitter. The machine's load average before and after, and the stack's start-up time
(processes started to step 0).

    python -m esc_bringup.bench_bus --output results/bench_bus.json
"""
import argparse
from collections.abc import Iterator
import contextlib
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import yaml

from esc_bringup.process_supervisor import ProcessSupervisor
from esc_bringup.run_stack import run_once
from esc_bringup.stack_processes import BACKGROUND_NICENESS, ESC_NODES, executable, node_env, ros_args
from esc_common.reports import emit_json, load_average, machine

CHAIN = ('estimator', 'supervisor', 'coordinator')


def read_csv(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=',', names=True)
    return {name: data[name] for name in data.dtype.names}


def stats_ms(values) -> dict:
    v = np.asarray(values, dtype=float) * 1e3
    v = v[np.isfinite(v)]
    return {'median_ms': float(np.median(v)), 'p99_ms': float(np.percentile(v, 99)),
            'n': int(v.size)}


def lockstep(work: Path, domain: int) -> dict:
    logs = {name: str(work / f'{name}.csv') for _, name, _ in ESC_NODES}
    extra = {name: {'timing_log': path} for name, path in logs.items()}
    extra['plant_sim'] = {'timing_log': str(work / 'plant.csv')}
    code, summary = run_once('paper_high_mu_turn_brake', 'proposed', 'lockstep', work / 'bag',
                             domain, {}, extra=extra)
    if code != 0:
        raise RuntimeError(f'lockstep run failed: {summary}')
    plant = read_csv(work / 'plant.csv')
    nodes = {name: read_csv(Path(path)) for name, path in logs.items()}
    steps = plant['step'].astype(int)

    def at(name, column):
        table = nodes[name]
        index = {int(s): i for i, s in enumerate(table['step'])}
        return np.array([table[column][index[s]] if s in index else np.nan for s in steps])
    published = plant['sensor_published']
    arrived = plant['command_arrived']
    hops = {}
    previous = published
    for name in CHAIN:
        received, sent = at(name, 'received'), at(name, 'published')
        hops[f'to_{name}'] = stats_ms(received - previous)
        hops[f'in_{name}'] = stats_ms(sent - received)
        previous = sent
    hops['to_plant'] = stats_ms(arrived - previous)
    params = yaml.safe_load((work / 'bag' / 'run_parameters.yaml').read_text())['plant_summary']
    return {
        'sensor_to_brake_command': stats_ms(arrived - published),
        'hops': hops,
        'processing': {name: stats_ms(nodes[name]['processing']) for name in nodes},
        'real_time_factor': params['real_time_factor'],
        'lockstep_timeouts': params['lockstep_timeouts'],
        'steps': params['steps'],
    }


def floor_run(work: Path, domain: int, steps: int) -> dict:
    """One run of the relay floor (esc_bringup.relay_floor)."""
    out = work / 'floor.json'
    env = node_env(domain)
    relay = [sys.executable, '-m', 'esc_bringup.relay_floor']
    with ProcessSupervisor(work / 'floor_logs') as sup:
        sup.start('recorder', [executable('esc_ros', 'recorder'),
                               *ros_args({'output': str(work / 'floor_bag')})], env, niceness=10)
        for _, name, _ in ESC_NODES:
            sup.start(name, [*relay, name], env)
        sup.start('plant', [*relay, 'plant', '--steps', str(steps), '--output', str(out)], env)
        code = sup.wait_for('plant', 600.0)
    if code != 0 or not out.is_file():
        raise RuntimeError(f'relay floor failed (exit {code}); logs in {work / "floor_logs"}')
    result = json.loads(out.read_text())
    for path in (out, work / 'floor_bag'):
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    return result


def stack_run(work: Path, domain: int, steps: int) -> dict:
    """The stack on the circle for ``steps`` steps, lockstep, as the floor measures it."""
    timing = work / 'plant_long.csv'
    code, summary = run_once('steady_state_circle', 'proposed', 'lockstep', work / 'bag_long',
                             domain, {'duration': (steps - 1) * 0.02},
                             extra={'plant_sim': {'timing_log': str(timing)}})
    if code != 0:
        raise RuntimeError(f'lockstep run failed: {summary}')
    plant = read_csv(timing)
    params = yaml.safe_load((work / 'bag_long' / 'run_parameters.yaml').read_text())['plant_summary']
    shutil.rmtree(work / 'bag_long')
    return {'steps': params['steps'], 'lockstep_timeouts': params['lockstep_timeouts'],
            'real_time_factor': params['real_time_factor'],
            'startup_s': summary.get('startup_s'),
            'sensor_to_brake_command': stats_ms(plant['command_arrived'] - plant['sensor_published'])}


def spread(values: list[float]) -> dict:
    return {'median': float(np.median(values)), 'min': float(np.min(values)),
            'max': float(np.max(values))}


def against_floor(work: Path, domain: int, steps: int, repeats: int) -> dict:
    """Floor and stack in turn, ``repeats`` times each; medians, spreads and ratios."""
    floors, stacks = [], []
    for i in range(repeats):
        print(f'[bench_bus] floor {i + 1}/{repeats}, stack {i + 1}/{repeats} ({steps} steps each)',
              file=sys.stderr, flush=True)
        floors.append(floor_run(work, domain, steps))
        stacks.append(stack_run(work, domain, steps))

    def summary(runs: list[dict]) -> dict:
        latency = [r['sensor_to_brake_command'] for r in runs]
        return {'real_time_factor': spread([r['real_time_factor'] for r in runs]),
                'sensor_to_brake_median_ms': spread([x['median_ms'] for x in latency]),
                'sensor_to_brake_p99_ms': spread([x['p99_ms'] for x in latency]),
                'lockstep_timeouts': sum(r['lockstep_timeouts'] for r in runs)}
    floor, stack = summary(floors), summary(stacks)
    return {'steps': steps, 'repeats': repeats, 'floor': floor, 'stack': stack,
            'stack_startup_s': spread([r['startup_s'] for r in stacks if r.get('startup_s')] or [np.nan]),
            'stack_over_floor': {
                'sensor_to_brake_median': stack['sensor_to_brake_median_ms']['median']
                / floor['sensor_to_brake_median_ms']['median'],
                'sensor_to_brake_p99': stack['sensor_to_brake_p99_ms']['median']
                / floor['sensor_to_brake_p99_ms']['median'],
                'real_time_factor': stack['real_time_factor']['median']
                / floor['real_time_factor']['median']}}


@contextlib.contextmanager
def cpu_hogs(count: int) -> Iterator[None]:
    """``count`` processes that each keep a core busy (pure Python loops), for the block."""
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(count)]
    try:
        yield
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


def realtime(work: Path, domain: int, seconds: float, hogs: int = 0,
             niceness: dict[str, int] | None = None, foxglove_port: int | None = None,
             foxglove_from: str = 'recorder') -> dict:
    """The circle in real time for ``seconds`` with ``hogs`` CPU hogs beside the stack
    (and a live view on ``foxglove_port`` from ``foxglove_from``, as in run_once)."""
    extra = {'plant_sim': {'timing_log': str(work / 'plant_rt.csv')}}
    with cpu_hogs(hogs):
        code, summary = run_once('steady_state_circle', 'proposed', 'realtime', work / 'bag_rt',
                                 domain, {'duration': seconds}, extra=extra, timeout=seconds + 120,
                                 niceness=niceness, foxglove_port=foxglove_port,
                                 foxglove_from=foxglove_from)
    if code != 0:
        raise RuntimeError(f'real-time run failed: {summary}')
    plant = read_csv(work / 'plant_rt.csv')
    period = np.diff(plant['sensor_published'])
    params = yaml.safe_load((work / 'bag_rt' / 'run_parameters.yaml').read_text())['plant_summary']
    jitter = np.abs(period - 0.02)
    shutil.rmtree(work / 'bag_rt')
    return {
        'sim_seconds': seconds, 'steps': params['steps'], 'cpu_hogs': hogs,
        'niceness': BACKGROUND_NICENESS if niceness is None else niceness,
        'missed_deadlines': params['deadline_misses'],
        'missed_deadline_percent': 100.0 * params['deadline_misses'] / max(1, params['steps'] - 1),
        'period_jitter_p99_ms': float(np.percentile(jitter, 99) * 1e3),
        'period_jitter_max_ms': float(np.max(jitter) * 1e3),
        'sensor_to_brake_command': stats_ms(plant['command_arrived'] - plant['sensor_published']),
        'lost_messages': summary['lost_messages'],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--realtime-seconds', type=float, default=60.0)
    parser.add_argument('--floor-steps', type=int, default=5000)
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--niceness-tradeoff', action=argparse.BooleanOptionalAction, default=True,
                        help='also run real time under load with the recorder not niced')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix='bench_bus_'))
    report = {'benchmark': 'bus', 'machine': machine(), 'load_before': load_average(),
              'lockstep': lockstep(work, args.domain_id),
              'against_floor': against_floor(work, args.domain_id, args.floor_steps, args.repeats),
              'realtime': realtime(work, args.domain_id, args.realtime_seconds),
              'realtime_two_cpu_hogs': realtime(work, args.domain_id, args.realtime_seconds, 2)}
    if args.niceness_tradeoff:
        # the same with the recorder at the ESC's priority: what its niceness trades
        report['realtime_two_cpu_hogs_recorder_not_niced'] = realtime(
            work, args.domain_id, args.realtime_seconds, 2, {**BACKGROUND_NICENESS, 'recorder': 0})
    report['load_after'] = load_average()
    floor = report['against_floor']
    report['targets'] = {'lockstep_real_time_factor': 10.0, 'realtime_missed_deadline_percent': 0.1,
                         'sensor_to_brake_median_over_floor': 1.5,
                         'sensor_to_brake_p99_over_floor': 2.0}
    report['meets_targets'] = {
        'real_time_factor_10x': floor['stack']['real_time_factor']['median'] >= 10.0,
        'median_within_1.5x_floor': floor['stack_over_floor']['sensor_to_brake_median'] <= 1.5,
        'p99_within_2x_floor': floor['stack_over_floor']['sensor_to_brake_p99'] <= 2.0,
        'missed_deadlines_below_0.1_percent':
            report['realtime']['missed_deadline_percent'] <= 0.1,
        'two_hogs_missed_deadlines_below_0.1_percent':
            report['realtime_two_cpu_hogs']['missed_deadline_percent'] <= 0.1,
        'two_hogs_no_message_lost': not report['realtime_two_cpu_hogs']['lost_messages'],
    }
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
