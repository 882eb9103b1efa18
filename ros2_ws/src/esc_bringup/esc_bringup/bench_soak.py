"""Soak benchmark (JSON, not in CI): memory of every node over >= 1 h of sim time in
lockstep, in one stack (no process restart).

Phase 1 is one long run (``--long-seconds`` of the 100 m circle, the proposed ESC): a
per-step table that is never trimmed grows in it. Phase 2 is a series of the shipped
manoeuvres (``--series-seconds`` in all, each started by esc/reset): state that a reset
leaks grows in it. Every node's resident set size (VmRSS) is sampled every
``--sample-s`` wall seconds; the report gives each node's RSS after warm-up (the first
sample after ``--warm-up-s``), at the end of phase 1 and at the end, the growth (target
< 5 MB per node over the whole soak) and the machine load.

    python -m esc_bringup.bench_soak --output results/bench_soak.json   # ~15-25 min
"""
import argparse
import itertools
import os
from pathlib import Path
import shutil
import sys
import tempfile
import threading
import time

from esc_bringup.bus_session import BusSession
from esc_common.reports import emit_json, load_average, machine

#: phase 2: the manoeuvres repeated (scenario, variant)
SERIES = (('paper_high_mu_turn_brake', 'proposed'), ('paper_low_mu_slalom_brake', 'proposed'),
          ('iso3888_2_double_lane_change', 'proposed'), ('fmvss126_sine_with_dwell', 'proposed'),
          ('split_mu_straight_brake', 'proposed'), ('mu_step_turn', 'conventional'))
GROWTH_TARGET_MB = 5.0


def rss_mb(pid: int) -> float | None:
    """Resident set size of process ``pid`` in MB (None once it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


class Sampler(threading.Thread):
    """RSS of every process of a session, every ``period`` wall seconds."""

    def __init__(self, session: BusSession, period: float) -> None:
        super().__init__(daemon=True)
        self.session = session
        self.period = period
        self.samples: list[tuple[float, dict[str, float]]] = []
        self.stop = threading.Event()
        self.started = time.monotonic()

    def run(self) -> None:
        while not self.stop.is_set():
            sup = self.session.sup
            if sup is not None:
                now = {name: rss_mb(m.process.pid) for name, m in list(sup.processes.items())}
                self.samples.append((time.monotonic() - self.started,
                                     {k: v for k, v in now.items() if v is not None}))
            self.stop.wait(self.period)

    def at(self, t: float) -> dict[str, float]:
        """The first sample at or after wall time ``t`` (s since start)."""
        return next((s for when, s in self.samples if when >= t), self.samples[-1][1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--long-seconds', type=float, default=1800.0,
                        help='sim s of the long run (phase 1)')
    parser.add_argument('--series-seconds', type=float, default=1800.0,
                        help='sim s of the series of runs (phase 2)')
    parser.add_argument('--sample-s', type=float, default=5.0)
    parser.add_argument('--warm-up-s', type=float, default=30.0,
                        help='wall s after the start before the first RSS counted')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix='bench_soak_'))
    load_before = load_average()
    runs, sim = [], 0.0
    started = time.monotonic()
    with BusSession(args.domain_id, timeout=4 * 3600.0) as session:
        sampler = Sampler(session, args.sample_s)
        sampler.start()
        code, summary = session.run('steady_state_circle', 'proposed', work / 'long',
                                    {'duration': args.long_seconds})
        if code:
            raise RuntimeError(f'long run failed: {summary}')
        phase1_end = time.monotonic() - started
        sim += args.long_seconds
        runs.append({'scenario': 'steady_state_circle', 'sim_s': args.long_seconds,
                     'real_time_factor': summary['real_time_factor']})
        for k, (scenario, variant) in enumerate(itertools.cycle(SERIES), 1):
            if sim >= args.long_seconds + args.series_seconds:
                break
            bag = work / f'series_{k}'
            code, summary = session.run(scenario, variant, bag, {})
            if code:
                raise RuntimeError(f'{scenario} failed: {summary}')
            sim += summary['truth_messages'] * 0.02
            runs.append({'scenario': scenario, 'sim_s': summary['truth_messages'] * 0.02,
                         'real_time_factor': summary['real_time_factor']})
            for old in work.glob('series_*'):        # keep the disk flat too
                if old != bag:
                    shutil.rmtree(old, ignore_errors=True)
            print(f'[bench_soak] {sim:.0f} s of sim time, {time.monotonic() - started:.0f} s wall',
                  file=sys.stderr, flush=True)
        end = time.monotonic() - started
        sampler.stop.set()
        sampler.join()
    first, middle, last = sampler.at(args.warm_up_s), sampler.at(phase1_end - args.sample_s), \
        sampler.at(end - 2 * args.sample_s)
    nodes = {name: {'rss_start_mb': round(first[name], 1),
                    'rss_end_of_long_run_mb': round(middle.get(name, float('nan')), 1),
                    'rss_end_mb': round(last.get(name, float('nan')), 1),
                    'growth_mb': round(last.get(name, float('nan')) - first[name], 2)}
             for name in first}
    report = {'benchmark': 'soak', 'machine': machine(), 'load_before': load_before,
              'load_after': load_average(), 'sim_seconds': round(sim, 1),
              'wall_seconds': round(end, 1), 'runs': len(runs),
              'long_run_real_time_factor': runs[0]['real_time_factor'],
              'nodes': nodes, 'targets': {'rss_growth_mb': GROWTH_TARGET_MB},
              'meets_targets': {'rss_growth_below_5mb': all(
                  n['growth_mb'] < GROWTH_TARGET_MB for n in nodes.values())}}
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
