"""Bus benchmark (JSON): the five-node stack on real DDS.

Lockstep (high-mu paper scenario, proposed ESC): latency from the plant's sensor
publication to the brake command's arrival at the plant (median, p99), broken down per
hop (transport into a node, processing in it), per-node processing time, and the
real-time factor. Real time (60 s on the 100 m circle, proposed ESC): missed 20 ms
deadlines (a brake command for step k-1 not there at tick k) and p99 period jitter.

    python -m esc_bringup.bench_bus --output results/bench_bus.json
"""
import argparse
import os
from pathlib import Path
import tempfile

import numpy as np
import yaml

from esc_bringup.run_stack import run_once
from esc_bringup.stack_processes import ESC_NODES
from esc_common.reports import emit_json, machine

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


def realtime(work: Path, domain: int, seconds: float) -> dict:
    extra = {'plant_sim': {'timing_log': str(work / 'plant_rt.csv')}}
    code, summary = run_once('steady_state_circle', 'proposed', 'realtime', work / 'bag_rt',
                             domain, {'duration': seconds}, extra=extra, timeout=seconds + 120)
    if code != 0:
        raise RuntimeError(f'real-time run failed: {summary}')
    plant = read_csv(work / 'plant_rt.csv')
    period = np.diff(plant['sensor_published'])
    params = yaml.safe_load((work / 'bag_rt' / 'run_parameters.yaml').read_text())['plant_summary']
    jitter = np.abs(period - 0.02)
    return {
        'sim_seconds': seconds, 'steps': params['steps'],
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
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix='bench_bus_'))
    report = {'benchmark': 'bus', 'machine': machine(),
              'lockstep': lockstep(work, args.domain_id),
              'realtime': realtime(work, args.domain_id, args.realtime_seconds)}
    report['targets'] = {'lockstep_real_time_factor': 5.0, 'realtime_missed_deadline_percent': 0.1}
    report['meets_targets'] = {
        'real_time_factor_5x': report['lockstep']['real_time_factor'] >= 5.0,
        'missed_deadlines_below_0.1_percent':
            report['realtime']['missed_deadline_percent'] <= 0.1,
    }
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
