"""The CI campaign on a local Ray: its rows, re-runs bit for bit, the report, resume after
Ctrl-C, SIGTERM and a killed driver (no run computed twice, same rows, no Ray process
left), a failing run as a row, and a bus sample equal to the offline rows."""
import json
import math
from pathlib import Path
import shutil
import signal
import subprocess
import sys

import pytest
import yaml

from esc_bringup.bus_testing import wait_until
from esc_common.vehicle import vehicle_dir
from esc_evaluation.campaign import bus_sample, rerun, run_campaign
from esc_evaluation.campaign_report import write_report
from esc_evaluation.campaign_run import run_id
from esc_evaluation.campaign_spec import load_spec, spec_path
from esc_evaluation.campaign_store import VOLATILE, RowStore

RAY_NAMES = ('raylet', 'gcs_server', 'ray::', 'dashboard.py', 'log_monitor.py', 'monitor.py')


def ray_processes() -> list[str]:
    out = []
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            try:
                cmd = (entry / 'cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace')
            except OSError:
                continue
            if cmd.startswith('ray::') or ('ray/' in cmd and any(n in cmd for n in RAY_NAMES)):
                out.append(f'{entry.name} {cmd[:80]}')
    return out


def stable(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in VOLATILE}


@pytest.fixture(scope='module')
def ci(tmp_path_factory):
    out = tmp_path_factory.mktemp('campaign') / 'ci'
    counts = run_campaign(load_spec('ci'), out, workers=2, address=None, progress=False)
    assert not ray_processes(), 'ray.shutdown() left processes'
    return out, counts, RowStore(out).read().to_pylist()


def test_the_ci_campaign_writes_one_checked_row_per_run(ci):
    out, counts, rows = ci
    assert counts['computed'] == counts['total'] == len(rows) >= 15
    assert (out / 'rows.parquet').is_file() and not list((out / 'rows').glob('part-*'))
    assert [r['index'] for r in rows] == list(range(len(rows)))
    for r in rows:
        assert r['error'] == '' and isinstance(r['passed'], bool)
        assert run_id(json.loads(r['inputs'])) == r['run_id']
        assert math.isfinite(r['peak_abs_beta_deg']) and r['wall_time_s'] > 0.0
        assert r['code_version'] and json.loads(r['versions'])['numpy']
    swd = [r for r in rows if r['scenario'] == 'fmvss126_sine_with_dwell']
    assert swd and all(r['fmvss'] == 'fmvss126' and 15.0 < r['a_deg'] < 35.0 for r in swd)
    failing = [r for r in rows if not r['passed']]
    assert all(r['failure_class'] for r in failing)


def test_a_row_reruns_bit_for_bit_with_its_bag_and_plot(ci):
    out, _, rows = ci
    for row in (rows[0], next(r for r in rows if r['scenario'] == 'fmvss126_sine_with_dwell')):
        result, differs = rerun(row, out, bag=row is rows[0])
        assert differs == [] and result['run_id'] == row['run_id']
    assert (out / 'reruns' / rows[0]['run_id'] / 'run.png').stat().st_size > 10000
    assert (out / 'reruns' / rows[0]['run_id'] / 'bag' / 'metadata.yaml').is_file()


def test_the_report_has_rates_pairs_classes_and_the_worst_runs(ci):
    out, _, rows = ci
    text = write_report(out, worst=2).read_text()
    for section in ('## Pass rate per variant', '## Per factor level', '## Peak side slip',
                    '## The proposed ESC against the others', '## Sensitivity', '## The 2 worst runs'):
        assert section in text
    assert (out / 'heat_beta.png').stat().st_size > 10000
    assert 'scripts/campaign rerun' in text


@pytest.mark.bus
def test_a_bus_sample_equals_the_offline_rows(ci):
    out, _, _ = ci
    results = bus_sample(out, 2, seed=1)
    assert len(results) == 2 and all(r['differs'] == [] for r in results), results


def _campaign(spec: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-m', 'esc_evaluation.campaign', str(spec), '--workers', '1',
                             '--out', str(out), '--no-progress'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def test_interrupted_and_killed_campaigns_resume_without_computing_a_run_twice(ci, tmp_path):
    _, _, reference = ci
    broken = tmp_path / 'broken_car'
    shutil.copytree(vehicle_dir() / 'd_class_sedan', broken)
    plant = yaml.safe_load((broken / 'plant.yaml').read_text())
    plant['body']['yaw_inertia'] = -5.0
    (broken / 'plant.yaml').write_text(yaml.safe_dump(plant))
    data = yaml.safe_load(spec_path('ci').read_text())
    data['families'].append({'name': 'broken_car', 'scenario': 'moderate_lane_change',
                             'factors': {'vehicle': {'values': [str(broken)]}}})
    spec_file = tmp_path / 'ci_plus.yaml'
    spec_file.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / 'out'
    parts = out / 'rows'
    for how in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        before = len(RowStore(out).read()) if out.exists() else 0
        proc = _campaign(spec_file, out)
        try:
            assert wait_until(lambda b=before: parts.is_dir() and len(RowStore(out).read()) > b, 120)
        finally:
            proc.send_signal(how)
            log = proc.communicate(timeout=60)[0]
        assert proc.returncode == (-signal.SIGKILL if how == signal.SIGKILL else 130), log
        if how != signal.SIGKILL:
            assert f'{how.name}: stopping' in log, log
        assert wait_until(lambda: not ray_processes(), 20), ray_processes()
    kept = RowStore(out).read().to_pylist()
    counts = run_campaign(load_spec(spec_file), out, workers=2, address=None, progress=False, chunk=3)
    rows = RowStore(out).read().to_pylist()
    assert counts['computed'] == len(rows) - len(kept) and counts['skipped'] == len(kept)
    assert len({r['run_id'] for r in rows}) == len(rows) == counts['total']
    errors = [r for r in rows if r['error']]
    assert len(errors) == 4 and all('yaw_inertia' in r['error'] for r in errors)
    assert all(r['family'] == 'broken_car' for r in errors)
    by_id = {r['run_id']: stable(r) for r in rows}
    for r in reference:          # same spec and seed: the same rows, whatever was resumed
        assert by_id[r['run_id']] == stable(r)


def test_no_ray_process_outlives_the_tests():
    assert wait_until(lambda: not ray_processes(), 20), ray_processes()
