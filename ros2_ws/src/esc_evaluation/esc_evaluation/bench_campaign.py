"""Campaign throughput on Ray: runs/s on 1 and 2 workers, Ray's own per-task cost and the
driver's CPU per row.

    python -m esc_evaluation.bench_campaign --output results/bench_campaign.json

One local Ray with 2 CPUs serves every measurement. A batch is ``--batch`` copies of one
fixed run (the CI spec's first: an 8 s closed loop, about 0.3-0.6 s of worker time) with
at most k tasks in flight (k = 1 or 2 workers), through the campaign's own loop (task,
row record, Parquet store); batches alternate 1, 2, 1, 2, ... ``--repeats`` times each,
after a warm-up batch on both workers that is not counted. Scaling efficiency =
(runs/s at 2) / (2 x runs/s at 1), per adjacent pair and as the median. The no-op task:
its round trip alone, and many at once. The driver's CPU per row is its process CPU time
over the 2-worker batches divided by their rows; then the same with 4 runs per task
(``campaign --chunk 4``), the lever for a large cluster. The release campaign's wall time comes
from its ``campaign.json`` when it has been run (``scripts/campaign release``).
"""
import argparse
import json
from pathlib import Path
import statistics
import tempfile
import time

from esc_common.reports import emit_json, load_average, machine
from esc_evaluation.campaign import drive, plan, provenance, start_ray
from esc_evaluation.campaign_spec import load_spec
from esc_evaluation.campaign_store import RowStore, make_record

TARGET_EFFICIENCY = 0.8
#: runs per task of the chunked batches (``campaign --chunk``)
CHUNK = 4


def batch(ray, remote, inputs: dict, count: int, window: int, store: RowStore,
          meta: dict, chunk: int = 1) -> dict[str, float]:
    """``count`` copies of ``inputs`` with ``window`` tasks of ``chunk`` runs in flight:
    wall and driver CPU, and each run's own wall time (as its row gives it)."""
    tasks: list[float] = []

    def finished(n: int, item: dict, result: dict) -> None:
        store.add(make_record('bench', item, result, n, meta))
        tasks.append(result['wall_time_s'])
    cpu, wall = time.process_time(), time.perf_counter()
    drive(ray, remote, [(n, inputs) for n in range(count)], window, finished, chunk)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    store.flush()
    return {'runs_per_s': count / wall, 'wall_s': wall, 'driver_cpu_s': cpu, 'task_s': tasks}


def noop_costs(ray, count: int) -> dict[str, float]:
    from esc_evaluation import campaign_worker
    noop = ray.remote(num_cpus=1)(campaign_worker.noop)
    ray.get([noop.remote() for _ in range(20)])                     # warm-up
    start = time.perf_counter()
    for _ in range(count):
        ray.get(noop.remote())
    round_trip = (time.perf_counter() - start) / count
    start = time.perf_counter()
    ray.get([noop.remote() for _ in range(10 * count)])
    many = (time.perf_counter() - start) / (10 * count)
    return {'round_trip_ms': 1e3 * round_trip, 'per_task_when_many_in_flight_ms': 1e3 * many}


def release_wall_time(folder: Path) -> dict | None:
    summary = folder / 'campaign.json'
    return json.loads(summary.read_text()) if summary.is_file() else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--batch', type=int, default=32, help='runs per measurement')
    parser.add_argument('--release', default='results/campaigns/release',
                        help="the release campaign's folder (its campaign.json)")
    args = parser.parse_args(argv)
    load_before = load_average()
    inputs = plan(load_spec('ci'))[0][0]
    meta = provenance(inputs['code_version'])
    ray, remote, reaper = start_ray(2, None)
    try:
        with tempfile.TemporaryDirectory(prefix='bench_campaign_') as scratch:
            store = RowStore(Path(scratch))
            warm = batch(ray, remote, inputs, 4, 2, store, meta)
            series: dict[int, list[dict]] = {1: [], 2: []}
            for _ in range(args.repeats):
                for workers in (1, 2):
                    series[workers].append(batch(ray, remote, inputs, args.batch, workers, store, meta))
            chunked = [batch(ray, remote, inputs, args.batch, 2, store, meta, CHUNK)
                       for _ in range(args.repeats)]
        noop = noop_costs(ray, 200)
    finally:
        ray.shutdown()
        reaper.terminate()
        reaper.wait()
    rate = {w: [b['runs_per_s'] for b in series[w]] for w in series}
    pairs = [two / (2.0 * one) for one, two in zip(rate[1], rate[2], strict=True)]
    cpu_per_row = sum(b['driver_cpu_s'] for b in series[2]) / (args.batch * args.repeats)
    task = {w: statistics.median(t for b in series[w] for t in b.pop('task_s')) for w in series}
    report = {
        'benchmark': 'campaign', 'machine': machine(), 'load_before': load_before,
        'task': {'scenario': inputs['scenario'], 'variant': inputs['variant'],
                 'worker_wall_median_s': {f'{w}_workers': task[w] for w in task},
                 'warm_up_s': warm.pop('task_s')},
        'runs_per_s': {f'{w}_workers': rate[w] for w in rate},
        'runs_per_s_median': {f'{w}_workers': statistics.median(rate[w]) for w in rate},
        'scaling_efficiency_2_workers': {'pairs': pairs, 'median': statistics.median(pairs)},
        'ray_noop_task': noop,
        'driver_cpu_per_row_ms': 1e3 * cpu_per_row,
        f'driver_cpu_per_row_ms_chunk_{CHUNK}':
            1e3 * sum(b['driver_cpu_s'] for b in chunked) / (args.batch * args.repeats),
        f'runs_per_s_2_workers_chunk_{CHUNK}': [b['runs_per_s'] for b in chunked],
        'driver_ceiling_rows_per_s': 1.0 / cpu_per_row if cpu_per_row else None,
        'warm_up_batch': warm,
        'release': release_wall_time(Path(args.release)),
        'load_after': load_average(),
        'targets': {'scaling_efficiency_2_workers': TARGET_EFFICIENCY},
    }
    report['meets_targets'] = {
        'scaling_efficiency_2_workers': report['scaling_efficiency_2_workers']['median'] >= TARGET_EFFICIENCY}
    emit_json(report, args.output)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
