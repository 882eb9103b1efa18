"""A campaign joining an existing Ray cluster (``--address``): a head that runs nothing
and a second node started with ``ray start --address`` from another working directory,
without a sourced workspace (its workers get the code through the job's runtime
environment and compile their own numba cache: about a minute, hence slow). The rows
equal the ones computed here."""
import json
import os
from pathlib import Path
import socket
import subprocess
import sys

import pytest

from esc_evaluation.campaign import main
from esc_evaluation.campaign_run import execute
from esc_evaluation.campaign_store import VOLATILE, RowStore


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def ray_cli(args: list[str], cwd: Path, env: dict[str, str]) -> None:
    ray = str(Path(sys.executable).with_name('ray'))
    subprocess.run([ray, *args, '--disable-usage-stats'], cwd=cwd, env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)


@pytest.mark.slow
def test_a_campaign_on_a_second_node_without_the_workspace_gives_the_same_rows(tmp_path):
    port = free_port()
    bare = {'HOME': os.environ['HOME'], 'PATH': f'{Path(sys.executable).parent}:/usr/bin:/bin',
            'LANG': 'C.UTF-8'}
    (tmp_path / 'head').mkdir()
    (tmp_path / 'node').mkdir()
    try:
        ray_cli(['start', '--head', f'--port={port}', '--num-cpus=0', '--include-dashboard=false'],
                tmp_path / 'head', {**os.environ})
        ray_cli(['start', f'--address=127.0.0.1:{port}', '--num-cpus=2'], tmp_path / 'node', bare)
        out = tmp_path / 'rows'
        assert main(['ci', '--address', f'127.0.0.1:{port}', '--out', str(out), '--limit', '3',
                     '--no-progress']) == 0
    finally:
        subprocess.run([str(Path(sys.executable).with_name('ray')), 'stop', '--force'],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    rows = RowStore(out).read().to_pylist()
    assert len(rows) == 3
    for row in rows:
        assert row['error'] == ''
        here = execute(json.loads(row['inputs']))
        assert {k: v for k, v in here.items() if k not in VOLATILE} == \
            {k: row[k] for k in here if k not in VOLATILE}
