"""Foxglove live-view benchmark (JSON): what a viewer costs the stack, served by the
recorder (``run_stack --foxglove``) or by the foxglove_bridge node (``--served-by bridge``).

- Lockstep real-time factor on the 100 m circle (``--steps`` steps, proposed ESC), the
  stack alone and the stack served live to a connected client that reads every message,
  run in turn ``--repeats`` times; the median of the pairs' ratios (target >= 0.9).
- Real time (``--realtime-seconds`` on the circle, ``--realtime-repeats`` pairs in
  turn): missed 20 ms deadlines and p99 period jitter, alone and served live to a
  reading client (target: no more missed deadlines, the median of the pairs' jitter p99
  differences at most 0.5 ms). The client runs at niceness 10, as the recorder and the bridge do.
- The high-mu paper scenario in lockstep, alone, with a client that subscribes and then
  reads nothing, and with one that leaves mid-run: every topic but /diagnostics is the
  run alone's in the bag (byte for byte; field by field without the wall-clock
  ``solve_time`` of the supervisor's debug), and the plant's end-of-run wait for
  acknowledgements (``end_of_run_ack_wait_s``) is the same.

    python -m esc_bringup.bench_foxglove --output results/bench_foxglove.json
"""
import argparse
import contextlib
import os
from pathlib import Path
import shutil
import sys
import tempfile

import yaml

from esc_bringup.bench_bus import realtime, spread
from esc_bringup.bus_testing import free_port
from esc_bringup.foxglove_client import FoxgloveClient
from esc_bringup.run_stack import run_once
from esc_common import topics
from esc_common.reports import emit_json, load_average, machine
from esc_ros.bag_io import recorded_payloads

#: fields that hold a wall-clock measurement, so differ between any two runs
WALL_CLOCK_FIELDS = {'/esc/supervisor/debug': ('solve_time',)}
#: the benchmark's client runs at the bridge's niceness: a viewer is not part of the ESC
CLIENT_NICENESS = 10


def client_for(kind: str, port: int) -> contextlib.AbstractContextManager:
    """'none': no client; 'reading', 'silent' (subscribes, never reads), 'leaving'
    (reads 0.3 s, then disconnects)."""
    if kind == 'none':
        return contextlib.nullcontext()
    return FoxgloveClient(port, read=kind != 'silent', niceness=CLIENT_NICENESS,
                          leave_after_s=0.3 if kind == 'leaving' else None)


def plant_summary(bag: Path) -> dict:
    return yaml.safe_load((bag / 'run_parameters.yaml').read_text())['plant_summary']


def lockstep_run(work: Path, domain: int, scenario: str, overrides: dict, client: str,
                 source: str, keep: bool = False) -> dict:
    """One lockstep run, served live by ``source`` ('recorder' or 'bridge') unless
    ``client`` is 'none'."""
    port = None if client == 'none' else free_port()
    bag = work / f'bag_{client}'
    with client_for(client, port) as viewer:
        code, summary = run_once(scenario, 'proposed', 'lockstep', bag, domain, overrides,
                                 foxglove_port=port, foxglove_from=source)
    if code != 0:
        raise RuntimeError(f'lockstep run ({client}) failed: {summary}')
    params = plant_summary(bag)
    result = {'client': client, 'steps': params['steps'],
              'real_time_factor': params['real_time_factor'],
              'end_of_run_ack_wait_s': params['end_of_run_ack_wait_s'],
              'lockstep_timeouts': params['lockstep_timeouts'],
              'client_messages': len(viewer.received.messages) if viewer else None}
    if keep:
        result['bag'] = bag
    else:
        shutil.rmtree(bag)
    return result


def real_time_factor(work: Path, domain: int, steps: int, repeats: int, source: str) -> dict:
    overrides = {'duration': (steps - 1) * 0.02}
    runs: dict[str, list[dict]] = {'none': [], 'reading': []}
    for i in range(repeats):
        for client in runs:
            print(f'[bench_foxglove] lockstep {i + 1}/{repeats}, client {client}', file=sys.stderr,
                  flush=True)
            runs[client].append(lockstep_run(work, domain, 'steady_state_circle', overrides, client,
                                             source))
    alone = [r['real_time_factor'] for r in runs['none']]
    viewed = [r['real_time_factor'] for r in runs['reading']]
    # each pair ran back to back: its ratio is what the view costs at that machine phase
    # (the machine's speed drifts between minutes by more than the view costs)
    pairs = [v / a for a, v in zip(alone, viewed, strict=True)]
    return {'steps': steps, 'repeats': repeats, 'alone': spread(alone),
            'with_reading_client': spread(viewed),
            'client_messages': [r['client_messages'] for r in runs['reading']],
            'pair_ratios': pairs, 'ratio': spread(pairs)['median'],
            'ratio_of_medians': spread(viewed)['median'] / spread(alone)['median']}


def viewers_leave_the_run_alone(work: Path, domain: int, source: str) -> dict:
    """The paper scenario alone, with a silent and with a leaving client."""
    runs = {c: lockstep_run(work, domain, 'paper_high_mu_turn_brake', {}, c, source, keep=True)
            for c in ('none', 'silent', 'leaving')}
    alone = recorded_payloads(runs['none']['bag'], WALL_CLOCK_FIELDS)
    out = {}
    for client in ('silent', 'leaving'):
        bag = recorded_payloads(runs[client]['bag'], WALL_CLOCK_FIELDS)
        differing = sorted(t for t in set(alone) | set(bag)
                           if t != topics.DIAGNOSTICS and alone.get(t) != bag.get(t))
        out[client] = {'topics_differing_from_alone': differing,
                       'diagnostics_count': len(bag.get(topics.DIAGNOSTICS, [])),
                       'end_of_run_ack_wait_s': runs[client]['end_of_run_ack_wait_s'],
                       'client_messages': runs[client]['client_messages']}
    out['alone'] = {'diagnostics_count': len(alone.get(topics.DIAGNOSTICS, [])),
                    'end_of_run_ack_wait_s': runs['none']['end_of_run_ack_wait_s']}
    for run in runs.values():
        shutil.rmtree(run['bag'])
    return out


def realtime_pairs(work: Path, domain: int, seconds: float, repeats: int, source: str) -> dict:
    """Real time alone and served by ``source`` to a reading client, in turn ``repeats``
    times; the differences per pair and their median."""
    keys = ('missed_deadlines', 'period_jitter_p99_ms', 'period_jitter_max_ms', 'lost_messages')
    pairs = []
    for i in range(repeats):
        print(f'[bench_foxglove] real time {i + 1}/{repeats}: alone, then with a reading client',
              file=sys.stderr, flush=True)
        alone = realtime(work, domain, seconds)
        port = free_port()
        with FoxgloveClient(port, niceness=CLIENT_NICENESS) as viewer:
            viewed = realtime(work, domain, seconds, foxglove_port=port, foxglove_from=source)
        pairs.append({'alone': {k: alone[k] for k in keys},
                      'with_reading_client': {**{k: viewed[k] for k in keys},
                                              'client_messages': len(viewer.received.messages)},
                      'extra_missed_deadlines': viewed['missed_deadlines'] - alone['missed_deadlines'],
                      'jitter_p99_worse_ms':
                          viewed['period_jitter_p99_ms'] - alone['period_jitter_p99_ms']})
    return {'sim_seconds': seconds, 'pairs': pairs,
            'extra_missed_deadlines': sum(p['extra_missed_deadlines'] for p in pairs),
            'jitter_p99_worse_ms': spread([p['jitter_p99_worse_ms'] for p in pairs])}


def main(argv: list[str] | None = None) -> int:
    from importlib.metadata import version
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--steps', type=int, default=3000)
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--realtime-seconds', type=float, default=20.0)
    parser.add_argument('--realtime-repeats', type=int, default=3)
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    parser.add_argument('--served-by', choices=('recorder', 'bridge'), default='recorder',
                        help="who serves the view: the recorder (run_stack --foxglove's "
                             'default) or the foxglove_bridge node')
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix='bench_foxglove_'))
    source = args.served_by
    report = {'benchmark': 'foxglove_bridge', 'foxglove_sdk': version('foxglove-sdk'),
              'served_by': source, 'machine': machine(), 'load_before': load_average(),
              'lockstep': real_time_factor(work, args.domain_id, args.steps, args.repeats, source),
              'realtime': realtime_pairs(work, args.domain_id, args.realtime_seconds,
                                         args.realtime_repeats, source),
              'viewers_that_misbehave': viewers_leave_the_run_alone(work, args.domain_id, source),
              'load_after': load_average()}
    odd = report['viewers_that_misbehave']
    wait_alone = odd['alone']['end_of_run_ack_wait_s']
    report['targets'] = {'lockstep_rtf_ratio': 0.9, 'extra_missed_deadlines': 0,
                         'jitter_p99_worse_ms': 0.5}
    report['meets_targets'] = {
        'lockstep_rtf_at_least_0.9x': report['lockstep']['ratio'] >= 0.9,
        'no_extra_missed_deadlines': report['realtime']['extra_missed_deadlines'] <= 0,
        'jitter_p99_within_0.5_ms': report['realtime']['jitter_p99_worse_ms']['median'] <= 0.5,
        'bag_unchanged_by_silent_and_leaving_clients': all(
            not odd[c]['topics_differing_from_alone'] for c in ('silent', 'leaving')),
        # the wait is ~1 heartbeat period; a viewer must not add one
        'end_of_run_wait_unchanged': all(
            abs(odd[c]['end_of_run_ack_wait_s'] - wait_alone) <= 0.1 for c in ('silent', 'leaving')),
    }
    emit_json(report, args.output)
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
