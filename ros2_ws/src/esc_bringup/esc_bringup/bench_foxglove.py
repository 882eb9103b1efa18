"""Foxglove live-view benchmark (JSON): what a viewer costs the stack, served by the
recorder (``run_stack --foxglove``) or by the foxglove_bridge node (``--served-by bridge``).

- Lockstep real-time factor on the 100 m circle (``--steps`` steps, proposed ESC), the
  stack alone and the stack served live to a connected client that reads every message,
  run in turn ``--repeats`` times; the median of the pairs' ratios (the target >= 0.9 is
  judged on the blinking viewer below when it runs, on this otherwise).
- The same in one run (``--blink-steps``): a viewer that reads for 2 s and is away for
  2 s, again and again; the median over its reading periods of the step rate while it
  reads over the rate in the gaps around (``blink_ratios``). Adjacent seconds share the
  machine's phase, so this resolves a few per cent where separate runs differ by 20 %.
  (The bridge node's DDS readers stay in the gaps too: for ``--served-by bridge`` this
  measures the client's part only; the pairs of runs hold the whole.)
- Real time (``--realtime-seconds`` on the circle, ``--realtime-repeats`` pairs in
  turn): missed 20 ms deadlines and p99 period jitter, alone and served live to a
  reading client (target: no more missed deadlines, the median of the pairs' jitter p99
  differences at most 0.5 ms). The reading client is ``CountingViewer`` (it receives and
  counts every message, keeps none: a viewer on another machine would leave only the
  server's part here), at niceness 10, as the recorder and the bridge run.
- The high-mu paper scenario in lockstep, alone, with a client that subscribes and then
  reads nothing, and with one that leaves mid-run: every topic but /diagnostics is the
  run alone's in the bag (byte for byte; field by field without the wall-clock
  ``solve_time`` of the supervisor's debug), and the plant's end-of-run wait for
  acknowledgements (``end_of_run_ack_wait_s``) is the same.

    python -m esc_bringup.bench_foxglove --output results/bench_foxglove.json
"""
import argparse
import contextlib
import math
import os
from pathlib import Path
import shutil
import sys
import tempfile

import numpy as np
import yaml

from esc_bringup.bench_bus import read_csv, realtime, spread
from esc_bringup.bus_testing import free_port
from esc_bringup.foxglove_client import CountingViewer, FoxgloveClient
from esc_bringup.run_stack import run_once
from esc_common import topics
from esc_common.reports import emit_json, load_average, machine
from esc_ros.bag_io import recorded_payloads

#: fields that hold a wall-clock measurement, so differ between any two runs
WALL_CLOCK_FIELDS = {'/esc/supervisor/debug': ('solve_time',)}
#: the benchmark's client runs at the bridge's niceness: a viewer is not part of the ESC
CLIENT_NICENESS = 10
#: s cut from both ends of a blinking viewer's reading periods and gaps (its connecting,
#: subscribing and leaving)
BLINK_TRIM_S = 0.25


def client_for(kind: str, port: int) -> contextlib.AbstractContextManager:
    """'none': no client; 'reading' (a lean viewer that counts every message:
    CountingViewer), 'silent' (subscribes, never reads), 'leaving' (reads 0.3 s, then
    disconnects)."""
    if kind == 'none':
        return contextlib.nullcontext()
    if kind == 'reading':
        return CountingViewer(port, niceness=CLIENT_NICENESS)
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
              'client_messages': None if viewer is None else
              viewer.frames if isinstance(viewer, CountingViewer) else len(viewer.received.messages)}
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


def blink_ratios(published: np.ndarray, reading: list[tuple[float, float]],
                 trim_s: float = BLINK_TRIM_S) -> dict:
    """The stack's pace while a blinking viewer reads against its pace just before and
    after, in one run: ``published`` the wall time (s) each step's sensors went out,
    ``reading`` the viewer's reading periods (wall s). Each period and each gap between
    two is trimmed by ``trim_s`` at both ends (connecting and leaving); a period's ratio
    is its steps per second over the mean of the two gaps' around it. The machine's
    speed drifts over minutes: neighbours seconds apart share its phase."""
    t = np.sort(np.asarray(published, dtype=float))

    def rate(a: float, b: float) -> float:
        a, b = a + trim_s, b - trim_s
        return float(np.count_nonzero((t >= a) & (t < b)) / (b - a)) if b - a > 0.2 else math.nan
    on = [rate(a, b) for a, b in reading]
    gaps = [rate(reading[i][1], reading[i + 1][0]) for i in range(len(reading) - 1)]
    ratios = [on[i] / (0.5 * (gaps[i - 1] + gaps[i])) for i in range(1, len(reading) - 1)]
    ratios = [r for r in ratios if math.isfinite(r)]
    return {'periods': len(reading), 'ratios': ratios,
            'ratio': float(np.median(ratios)) if ratios else math.nan}


def blinking_viewer(work: Path, domain: int, steps: int, source: str, on_s: float,
                    off_s: float) -> dict:
    """One lockstep run of the circle with a viewer that reads for ``on_s`` and leaves
    for ``off_s``, again and again; ``blink_ratios`` of the plant's step times."""
    port = free_port()
    log = work / 'plant_blink.csv'
    with CountingViewer(port, niceness=CLIENT_NICENESS, leave_after_s=on_s,
                        come_back_after_s=off_s) as viewer:
        code, summary = run_once('steady_state_circle', 'proposed', 'lockstep', work / 'bag_blink',
                                 domain, {'duration': (steps - 1) * 0.02},
                                 extra={'plant_sim': {'timing_log': str(log)}},
                                 foxglove_port=port, foxglove_from=source)
    if code != 0:
        raise RuntimeError(f'blinking-viewer run failed: {summary}')
    shutil.rmtree(work / 'bag_blink')
    published = read_csv(log)['sensor_published']
    return {'steps': steps, 'read_s': on_s, 'away_s': off_s,
            'real_time_factor': summary['real_time_factor'],
            **blink_ratios(published, viewer.reading)}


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
        with CountingViewer(port, niceness=CLIENT_NICENESS) as viewer:
            viewed = realtime(work, domain, seconds, foxglove_port=port, foxglove_from=source)
        pairs.append({'alone': {k: alone[k] for k in keys},
                      'with_reading_client': {**{k: viewed[k] for k in keys},
                                              'client_messages': viewer.frames},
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
    parser.add_argument('--blink-steps', type=int, default=15000,
                        help='steps of the run with a blinking viewer (0: skip it)')
    parser.add_argument('--blink-s', type=float, nargs=2, default=(2.0, 2.0),
                        metavar=('READ', 'AWAY'), help='the blinking viewer reads, then is away')
    parser.add_argument('--served-by', choices=('recorder', 'bridge'), default='recorder',
                        help="who serves the view: the recorder (run_stack --foxglove's "
                             'default) or the foxglove_bridge node')
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix='bench_foxglove_'))
    source = args.served_by
    report = {'benchmark': 'foxglove_bridge', 'foxglove_sdk': version('foxglove-sdk'),
              'served_by': source, 'machine': machine(), 'load_before': load_average(),
              'lockstep': real_time_factor(work, args.domain_id, args.steps, args.repeats, source),
              'lockstep_blinking_viewer': blinking_viewer(
                  work, args.domain_id, args.blink_steps, source, *args.blink_s)
              if args.blink_steps else None,
              'realtime': realtime_pairs(work, args.domain_id, args.realtime_seconds,
                                         args.realtime_repeats, source),
              'viewers_that_misbehave': viewers_leave_the_run_alone(work, args.domain_id, source),
              'load_after': load_average()}
    odd = report['viewers_that_misbehave']
    wait_alone = odd['alone']['end_of_run_ack_wait_s']
    report['targets'] = {'lockstep_rtf_ratio': 0.9, 'extra_missed_deadlines': 0,
                         'jitter_p99_worse_ms': 0.5}
    blink = report['lockstep_blinking_viewer']
    report['meets_targets'] = {
        # judged on the blinking viewer when it ran (one run: no drift between the two
        # sides), else on the pairs of runs
        'lockstep_rtf_at_least_0.9x': (blink['ratio'] if blink else report['lockstep']['ratio'])
        >= 0.9,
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
