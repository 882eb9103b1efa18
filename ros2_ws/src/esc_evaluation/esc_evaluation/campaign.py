"""campaign: the ESC over its operating envelope, from one spec file, on Ray.

    ros2 run esc_evaluation campaign ci                    # a shipped spec, local Ray
    ros2 run esc_evaluation campaign my_spec.yaml --workers 2 --bus-sample 2
    ros2 run esc_evaluation campaign release --address auto     # an existing cluster
    ros2 run esc_evaluation campaign rerun <row id> --bag       # one row again, bag + plot
    ros2 run esc_evaluation campaign report results/campaigns/ci

Expands the spec into runs, runs each as a Ray task on the offline closed loop (the cores
the nodes run) and writes one row per run to Parquet under ``results/campaigns/<name>/``.
Resumable: a row's key is a hash of its fully resolved inputs and the code version, and
a second start skips every key already there; Ctrl-C (or SIGTERM) stops after writing
every finished row and leaves no Ray process behind. A run that raises is a row with its
error. ``--bus-sample N`` re-runs N random rows on the ROS 2 bus (lockstep, each in its
own ROS_DOMAIN_ID) and checks that they equal the offline rows.
"""
import argparse
from collections.abc import Callable
from datetime import UTC, datetime
import json
import logging
import math
import os
from pathlib import Path
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any

from esc_common.reports import machine
from esc_common.validation import ConfigError
from esc_evaluation import campaign_run as cr
from esc_evaluation.campaign_spec import CampaignSpec, expand, load_spec
from esc_evaluation.campaign_store import METRIC_COLUMNS, VOLATILE, WORKER_ERROR, RowStore, make_record

#: tasks in flight per worker (keeps every worker busy without queueing the campaign)
WINDOW_PER_WORKER = 3
#: a bus row equals the offline one when every metric agrees to this (relative)
BUS_TOLERANCE = 1e-9


def _say(text: str) -> None:
    print(f'[campaign] {text}', file=sys.stderr, flush=True)


_SIGNALLED: list[str] = []


def _on_signal(signum, _frame) -> None:
    """Ctrl-C or SIGTERM: stop the campaign where it is (KeyboardInterrupt for both)."""
    _SIGNALLED.append(signal.Signals(signum).name)
    raise KeyboardInterrupt


def runtime_env(address: str | None) -> dict[str, Any]:
    """How the workspace reaches the workers: on a cluster the ``src`` folder is the
    job's working_dir (uploaded once per job, unpacked on each node); a local Ray's
    workers inherit the driver's sourced environment."""
    if not address:
        return {}
    return {'working_dir': str(cr.source_root()),
            'excludes': ['**/test/**', '**/__pycache__/**', '*.pyc']}


def start_ray(workers: int, address: str | None):
    """Ray, embedded and local (``workers`` CPUs) or joined at ``address``; a reaper
    process cleans a local instance up should this driver be killed."""
    import ray
    import ray.cloudpickle

    from esc_evaluation import campaign_worker
    ray.cloudpickle.register_pickle_by_value(campaign_worker)
    env = runtime_env(address)
    if address:
        ray.init(address=address, runtime_env=env, log_to_driver=False,
                 logging_level=logging.WARNING)
        reaper = None
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                 logging_level=logging.WARNING)
        reaper = subprocess.Popen([sys.executable, '-m', 'esc_evaluation.ray_reaper', str(os.getpid())],
                                  stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, start_new_session=True)
    return ray, ray.remote(num_cpus=1, max_retries=0)(campaign_worker.run_rows), reaper


def drive(ray, remote, items: list[tuple[int, dict]], window: int,
          finished: Callable[[int, dict, dict], None], chunk: int = 1) -> None:
    """Run every (index, inputs) of ``items`` as tasks of ``remote``, ``chunk`` runs per
    task, with at most ``window`` tasks in flight, handing each result to ``finished`` as
    its task returns; a task whose worker died gives rows with that error."""
    groups = [items[i:i + chunk] for i in range(0, len(items), chunk)]
    queue = list(reversed(groups))
    pending: dict[Any, list[tuple[int, dict]]] = {}
    while queue or pending:
        while queue and len(pending) < window:
            group = queue.pop()
            pending[remote.remote([item for _, item in group])] = group
        ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
        for ref in ready:
            group = pending.pop(ref)
            try:
                results = ray.get(ref)
            except Exception as err:           # the worker itself died
                results = [{'run_id': cr.run_id(item), 'error': f'{WORKER_ERROR}{type(err).__name__}: {err}'}
                           for _, item in group]
            for (n, item), result in zip(group, results, strict=True):
                finished(n, item, result)


def provenance(version: str) -> dict[str, str]:
    return {'code_version': version, 'git_commit': cr.git_commit(cr.source_root()),
            'versions': json.dumps(cr.package_versions(), sort_keys=True)}


def plan(spec: CampaignSpec) -> tuple[list[dict[str, Any]], str]:
    """Every run's resolved inputs, and the code version they carry."""
    version, files = cr.code_version(), cr.Files()
    return [cr.resolve(run, spec, version, files) for run in expand(spec)], version


def run_campaign(spec: CampaignSpec, out: Path, workers: int, address: str | None,
                 limit: int | None = None, progress: bool = True, chunk: int = 1) -> dict[str, Any]:
    """Run what is not yet in ``out``; returns counts (total, skipped, computed, errors,
    interrupted). ``limit``: stop after computing that many rows (a partial campaign);
    ``chunk``: runs per Ray task (fewer tasks: less driver CPU per row, for clusters)."""
    from tqdm import tqdm
    inputs, version = plan(spec)
    store = RowStore(out)
    done = store.done()             # a row whose worker died is not done: it runs again
    keys = [cr.run_id(i) for i in inputs]
    todo = [(n, i) for n, (i, k) in enumerate(zip(inputs, keys, strict=True)) if k not in done]
    if limit is not None:
        todo = todo[:limit]
    counts = {'total': len(inputs), 'skipped': len(inputs) - len(todo) if limit is None
              else len(set(keys) & done), 'computed': 0, 'errors': 0, 'interrupted': ''}
    _say(f'{spec.name}: {len(inputs)} runs, {counts["skipped"]} already in {out}, '
         f'{len(todo)} to run on {address or f"a local Ray with {workers} workers"}')
    if not todo:
        store.compact()
        return counts
    meta = provenance(version)
    stops = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.getsignal(s) for s in stops}
    ray = reaper = bar = None
    try:
        for s in stops:
            signal.signal(s, _on_signal)
        ray, remote, reaper = start_ray(workers, address)
        for s in stops:                 # ray.init installs its own SIGTERM handler (sys.exit)
            signal.signal(s, _on_signal)
        bar = tqdm(total=len(inputs), initial=len(inputs) - len(todo), unit='run', file=sys.stderr,
                   disable=not progress, smoothing=0.05, dynamic_ncols=True)
        window = WINDOW_PER_WORKER * max(1, int(ray.cluster_resources().get('CPU', workers)))

        def finished(n: int, item: dict, result: dict) -> None:
            store.add(make_record(spec.name, item, result, n, meta))
            counts['computed'] += 1
            counts['errors'] += bool(result.get('error'))
            bar.update(1)
            bar.set_postfix(errors=counts['errors'], refresh=False)
        drive(ray, remote, todo, window, finished, chunk)
    except KeyboardInterrupt:
        counts['interrupted'] = _SIGNALLED[-1] if _SIGNALLED else 'SIGINT'
        _say(f'{counts["interrupted"]}: stopping; every finished row is kept, a new start resumes')
    finally:
        for s in stops:                 # a second Ctrl-C must not cut the clean-up short
            signal.signal(s, signal.SIG_IGN)
        if bar is not None:
            bar.close()
        store.flush()
        if ray is not None:
            ray.shutdown()
        if reaper is not None:
            reaper.terminate()
            reaper.wait()
        for s, handler in previous.items():
            signal.signal(s, handler)
    if not counts['interrupted']:
        store.compact()
    return counts


# ---- bus sample ----------------------------------------------------------------------
def same_metrics(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """Names of the metric columns of ``a`` in which ``b`` differs."""
    out = []
    for name in METRIC_COLUMNS:
        if name not in a:               # e.g. the failure class: a bus run is not classified
            continue
        x, y = a.get(name), b.get(name)
        if isinstance(x, float) and isinstance(y, float):
            if not (math.isclose(x, y, rel_tol=BUS_TOLERANCE, abs_tol=1e-12)
                    or (math.isnan(x) and math.isnan(y))):
                out.append(name)
        elif x != y:
            out.append(name)
    return out


def bus_sample(out: Path, count: int, seed: int, domain: int | None = None) -> list[dict[str, Any]]:
    """Re-run ``count`` random rows of ``out`` on the bus, each in its own ROS_DOMAIN_ID
    (``domain``, ``domain`` + 1, ...; None: one no other stack on this machine holds);
    each result with the metrics that differ from the offline row (none: equal)."""
    import contextlib

    from esc_bringup.bus_session import BusSession
    from esc_bringup.bus_testing import isolated_domain
    from esc_evaluation.runs import load
    rows = [r for r in RowStore(out).read().to_pylist() if not r['error']]
    picked = random.Random(seed).sample(rows, min(count, len(rows)))
    results = []
    for i, row in enumerate(picked):
        inputs = json.loads(row['inputs'])
        _say(f'bus sample {i + 1}/{len(picked)}: {row["run_id"]} ({row["family"]}, {row["variant"]})')
        noise = inputs['noise']
        extra = {} if noise['profile'] == 'ideal' else {
            'plant_sim': {'noise_profile': noise['profile'], 'noise_seed': noise['seed']}}
        with tempfile.TemporaryDirectory(prefix='esc_bus_sample_') as scratch:
            paths = cr.write_inputs(inputs, Path(scratch))
            overrides = dict(inputs['scenario_overrides'])
            found = {k: row[k] for k in ('a_deg', 'amplitude_deg') if row[k] is not None}
            if 'amplitude_deg' in found:
                overrides['driver.steering.amplitude_deg'] = found['amplitude_deg']
            bag = out / 'bus_sample' / row['run_id']
            shutil.rmtree(bag, ignore_errors=True)         # an earlier sample's: made again
            held = isolated_domain() if domain is None else contextlib.nullcontext(domain + i)
            with held as domain_id, BusSession(domain_id, extra=extra) as session:
                code, _ = session.run(str(paths['scenario_data']), inputs['variant'], bag, overrides,
                                      str(paths['esc']), str(paths['plant']))
            if code != 0:
                results.append({'run_id': row['run_id'], 'error': 'bus run failed', 'differs': ['all']})
                continue
            bus = {'error': '', **found, **cr.evaluate(load(bag), inputs, found)}
        differs = same_metrics(bus, row)
        results.append({'run_id': row['run_id'], 'family': row['family'],
                        'variant': row['variant'], 'differs': differs,
                        'bus_peak_abs_beta_deg': bus['peak_abs_beta_deg'],
                        'offline_peak_abs_beta_deg': row['peak_abs_beta_deg']})
    (out / 'bus_sample.json').write_text(json.dumps(results, indent=1) + '\n')
    return results


# ---- command line --------------------------------------------------------------------
def find_row(row_id: str, folders: list[Path]) -> tuple[dict[str, Any], Path]:
    for folder in folders:
        if (folder / 'rows').is_dir() or (folder / 'rows.parquet').is_file():
            for row in RowStore(folder).read().to_pylist():
                if row['run_id'].startswith(row_id):
                    return row, folder
    raise ConfigError(f'no row {row_id!r} in {", ".join(map(str, folders)) or "results/campaigns"}; '
                      'give the campaign folder with --campaign-dir')


def rerun(row: dict[str, Any], folder: Path, bag: bool) -> tuple[dict[str, Any], list[str]]:
    """The row computed again from its stored inputs; the metrics that differ from the
    stored row. With ``bag``: its bag and a plot in ``<folder>/reruns/<run id>/``."""
    from esc_evaluation.campaign_report import plot_run
    from esc_evaluation.runs import load
    inputs = json.loads(row['inputs'])
    result = cr.execute(inputs)
    if bag:
        target = folder / 'reruns' / row['run_id']
        shutil.rmtree(target, ignore_errors=True)          # an earlier re-run's: made again
        cr.record(inputs, target / 'bag')
        plot_run(load(target / 'bag'), f'{row["family"]} {row["direction"]}, {row["variant"]}: '
                 f'{row["run_id"]}', target / 'run.png')
        _say(f'bag {target / "bag"}, plot {target / "run.png"}')
    keep = {k: v for k, v in result.items() if k not in VOLATILE}
    return keep, same_metrics(keep, row)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = argv.pop(0) if argv and argv[0] in ('run', 'rerun', 'report') else 'run'
    parser = argparse.ArgumentParser(prog=f'campaign {command}', description=__doc__.splitlines()[0])
    if command == 'run':
        parser.add_argument('spec', help='shipped spec name (ci, release) or a spec file')
        parser.add_argument('--workers', type=int, default=os.cpu_count() or 1,
                            help='CPUs of the local Ray (default: all)')
        parser.add_argument('--address', help="join an existing Ray cluster ('auto', "
                                              "'ray://host:10001', host:port)")
        parser.add_argument('--out', help='campaign folder (default results/campaigns/<name>)')
        parser.add_argument('--limit', type=int, help='compute at most this many new rows')
        parser.add_argument('--chunk', type=int, default=1,
                            help='runs per Ray task (default 1; a few per task halve the '
                                 "driver's CPU per row on a large cluster)")
        parser.add_argument('--bus-sample', type=int, default=0, metavar='N',
                            help='re-run N random rows on the ROS 2 bus and compare')
        parser.add_argument('--domain-id', type=int,
                            help='first ROS_DOMAIN_ID of the bus sample, one per row (default: '
                                 'free ones, held for the run)')
        parser.add_argument('--report', action='store_true', help='write the report at the end')
        parser.add_argument('--no-progress', action='store_true')
    elif command == 'rerun':
        parser.add_argument('row_id', help='run id (or its first characters)')
        parser.add_argument('--campaign-dir', help='campaign folder (default: search results/campaigns)')
        parser.add_argument('--bag', action='store_true', help='record its bag and a plot')
    else:
        parser.add_argument('folder', help='campaign folder (results/campaigns/<name>)')
        parser.add_argument('--worst', type=int, default=10, help='worst runs re-run with bag and plot')
    args = parser.parse_args(argv)
    try:
        if command == 'rerun':
            folders = [Path(args.campaign_dir)] if args.campaign_dir else \
                sorted(Path('results/campaigns').glob('*'))
            row, folder = find_row(args.row_id, folders)
            result, differs = rerun(row, folder, args.bag)
            print(json.dumps({'run_id': row['run_id'], 'differs': differs,
                              **{k: result.get(k) for k in ('passed', 'peak_abs_beta_deg', 'error')}}))
            return 1 if differs else 0
        if command == 'report':
            from esc_evaluation.campaign_report import write_report
            folder = Path(args.folder)
            if not (folder / 'rows.parquet').is_file() and not (folder / 'rows').is_dir():
                raise ConfigError(f'{folder}: no campaign rows there; run the campaign first '
                                  '(scripts/campaign <spec>) or give its folder')
            path = write_report(folder, args.worst)
            _say(f'report: {path}')
            return 0
        if args.workers < 1:
            parser.error(f'--workers {args.workers}: needs at least 1')
        if args.chunk < 1:
            parser.error(f'--chunk {args.chunk}: needs at least 1')
        spec = load_spec(args.spec)
    except ConfigError as err:
        print(f'campaign: {err}', file=sys.stderr)
        return 2
    out = Path(args.out or f'results/campaigns/{spec.name}')
    started, cpu = time.monotonic(), time.process_time()
    try:
        counts = run_campaign(spec, out, args.workers, args.address, args.limit, not args.no_progress,
                              args.chunk)
    except ConfigError as err:          # a car file or scenario the plan could not read
        print(f'campaign: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:           # before the first task (while planning)
        _say('interrupted before any run; nothing to keep')
        return 130
    counts.update(wall_time_s=time.monotonic() - started, driver_cpu_s=time.process_time() - cpu,
                  workers=args.workers if not args.address else None, address=args.address,
                  machine=machine(), finished_at=datetime.now(UTC).isoformat(timespec='seconds'))
    (out / 'campaign.json').write_text(json.dumps(counts, indent=1) + '\n')
    _say(f'{counts["computed"]} rows computed ({counts["errors"]} with an error), '
         f'{counts["skipped"]} skipped, in {counts["wall_time_s"]:.1f} s; rows: {out}')
    if counts['interrupted']:
        return 130
    code = 0
    if args.bus_sample:
        results = bus_sample(out, args.bus_sample, spec.seed, args.domain_id)
        bad = [r for r in results if r['differs']]
        _say(f'bus sample: {len(results) - len(bad)} of {len(results)} rows equal offline'
             + (f'; differ: {bad}' if bad else ''))
        code = 1 if bad else 0
    if args.report:
        from esc_evaluation.campaign_report import write_report
        _say(f'report: {write_report(out)}')
    return code


if __name__ == '__main__':
    raise SystemExit(main())
