"""A campaign's rows on disk: Parquet under ``results/campaigns/<name>/``.

Finished rows are appended as small part files (``rows/part-*.parquet``, each written to
a temporary name and renamed, so a killed driver leaves only whole files); at the end of
a campaign the parts are compacted into ``rows.parquet`` in the runs' order. Resuming
reads both and skips every run whose key is there. The schema is fixed, so every part
has the same column types whatever its rows hold.
"""
import json
import os
from pathlib import Path
import time
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from esc_evaluation.campaign_spec import FACTORS

_FLOAT, _INT, _STR, _BOOL = pa.float64(), pa.int64(), pa.string(), pa.bool_()

#: the inputs every row carries as columns (the fully resolved ones are in ``inputs``)
INPUT_COLUMNS = {'run_id': _STR, 'index': _INT, 'campaign': _STR, 'family': _STR,
                 'scenario': _STR, 'direction': _STR, 'variant': _STR, 'point': _INT,
                 'car': _STR, 'normal_driving': _BOOL}
FACTOR_COLUMNS = {name: (_STR if name in ('vehicle', 'noise', 'split_mu') else _FLOAT)
                  for name in FACTORS}
METRIC_COLUMNS = {
    'error': _STR, 'passed': _BOOL, 'peak_abs_beta_deg': _FLOAT, 'spin_out': _BOOL,
    'beta_margin_deg': _FLOAT, 'speed_lost_mps': _FLOAT, 'rms_yaw_rate_error': _FLOAT,
    'peak_abs_mz': _FLOAT, 'integral_abs_mz': _FLOAT, 'max_delta_mz': _FLOAT,
    'path_deviation_m': _FLOAT, 'steps_active_in_normal_driving': _INT,
    'a_deg': _FLOAT, 'amplitude_deg': _FLOAT, 'fmvss': _STR, 'fmvss_passed': _BOOL,
    'yaw_ratio_1000': _FLOAT, 'yaw_ratio_1750': _FLOAT, 'lateral_displacement_m': _FLOAT,
    'yaw_ratio_1000_margin': _FLOAT, 'yaw_ratio_1750_margin': _FLOAT,
    'displacement_margin_m': _FLOAT,
    'failure_class': _STR, 'no_esc_passed': _BOOL, 'no_esc_peak_abs_beta_deg': _FLOAT,
    'oracle_passed': _BOOL, 'oracle_peak_abs_beta_deg': _FLOAT}
RECORD_COLUMNS = {'code_version': _STR, 'git_commit': _STR, 'versions': _STR, 'inputs': _STR,
                  'wall_time_s': _FLOAT}
SCHEMA = pa.schema([pa.field(name, kind) for table in
                    (INPUT_COLUMNS, FACTOR_COLUMNS, METRIC_COLUMNS, RECORD_COLUMNS)
                    for name, kind in table.items()])
#: columns that differ between two computations of the same run (the commit's "+dirty"
#: also sees specs and tests, which the code version leaves out)
VOLATILE = ('wall_time_s', 'git_commit')
#: the error of a row whose worker died (lost node, OOM): computed again on resume
WORKER_ERROR = "worker: "


def factor_cell(name: str, value: Any) -> Any:
    if name == 'split_mu':
        return f'{value[0]:g}/{value[1]:g}'
    return value


def make_record(campaign: str, inputs: dict[str, Any], result: dict[str, Any], index: int,
                provenance: dict[str, str]) -> dict[str, Any]:
    """One row: the run's identity and factors, its result, its full inputs (JSON)."""
    record = {name: None for name in SCHEMA.names}
    record['campaign'] = campaign
    record.update({k: inputs[k] for k in INPUT_COLUMNS if k in inputs})
    record.update({k: factor_cell(k, v) for k, v in inputs['factors'].items()})
    record.update({k: v for k, v in result.items() if k in record})
    record.update(index=index, inputs=json.dumps(inputs, sort_keys=True), **provenance)
    return record


class RowStore:
    """The rows of one campaign folder."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.parts = self.folder / 'rows'
        self.parts.mkdir(parents=True, exist_ok=True)
        self._pending: list[dict[str, Any]] = []
        self._last_flush = time.monotonic()

    @property
    def compacted(self) -> Path:
        return self.folder / 'rows.parquet'

    def _files(self) -> list[Path]:
        files = sorted(self.parts.glob('part-*.parquet'))
        return ([self.compacted] if self.compacted.is_file() else []) + files

    def read(self) -> pa.Table:
        """Every finished row (the newest of any duplicate key: a run whose worker died,
        computed again), in the runs' order."""
        tables = [pq.read_table(f, schema=SCHEMA) for f in self._files()]
        if not tables:
            return SCHEMA.empty_table()
        table = pa.concat_tables(tables)
        keys = table.column('run_id').to_pylist()
        newest = sorted({k: i for i, k in enumerate(keys)}.values())
        return table.take(newest).sort_by('index')

    def done(self) -> set[str]:
        """Keys of the rows that need no new run: all but those whose worker died."""
        rows = self.read().select(['run_id', 'error']).to_pylist()
        return {r['run_id'] for r in rows if not r['error'].startswith(WORKER_ERROR)}

    def add(self, record: dict[str, Any], every_s: float = 2.0) -> None:
        self._pending.append(record)
        if time.monotonic() - self._last_flush >= every_s:
            self.flush()

    def flush(self) -> None:
        if not self._pending:
            return
        table = pa.Table.from_pylist(self._pending, schema=SCHEMA)
        name = f'part-{time.time_ns():020d}-{os.getpid()}.parquet'
        tmp = self.parts / f'.{name}.tmp'
        pq.write_table(table, tmp)
        tmp.rename(self.parts / name)
        self._pending.clear()
        self._last_flush = time.monotonic()

    def compact(self) -> None:
        """All rows into ``rows.parquet`` (written, then renamed), parts removed."""
        self.flush()
        files = self._files()
        if files == [self.compacted] or not files:
            return
        table = self.read()
        tmp = self.folder / '.rows.parquet.tmp'
        pq.write_table(table, tmp)
        tmp.rename(self.compacted)
        for f in files:
            if f != self.compacted:
                f.unlink()
