"""fault_table: the fault-injection suite on the paper's high-mu scenario, from bags.

    ros2 run esc_evaluation fault_table                 # every case, offline, ~2 min
    ros2 run esc_evaluation fault_table --cases ci      # the representative subset
    ros2 run esc_evaluation fault_table --bus --cases bus   # a subset on the ROS 2 bus

Every case corrupts one thing the ESC receives (a sensor channel or the step counter,
esc_plant_sim.faults) over a window at one of three phases of paper_high_mu_turn_brake:
``before`` the ESC acts (from 1.0 s), at its ``onset`` (from 1.6 s) and ``during`` the
intervention while the driver brakes (from 4.2 s: the driver's ramp to 15 bar from 4.0 s
is under way). Each run is recorded to a bag; every
figure of the table is computed from the bags, against the fault-free run's bag:

- spin-out, peak |beta| (truth) and its excess over the fault-free run (limit 0.5 deg);
- opposite M_z: from the fault's start to 1 s after its end (later the two runs are on
  different paths and the recovery measure applies), the largest |M_z| of a step whose
  M_z has the opposite sign of the fault-free run's in that step (limit 200 N m);
- pressures: every commanded wheel pressure finite, >= 0 and <= the calibration's
  brake_max_pressure;
- driver pressure delivered: steps where a wheel's applied pressure (the command, plus the
  true master cylinder's difference for a master-relative command) is below the true
  master-cylinder pressure (by more than 0.5 bar) while the wheel's true slip has not
  exceeded the slip limiter's threshold in the last 0.5 s (safe-state steps count as
  delivered: the plant applies the master-cylinder pressure in them);
- detected: s from the fault's start to the first step the estimator flags the faulted
  channel (sensor_faults; for a counter fault: the first step with no state, the counter
  rejected); undetected steps: steps of the window in which the ESC used the faulted
  channel unflagged (none for counter faults: a duplicate or late message is ignored,
  its step handled once);
- recovery: the time after the fault window until, for the rest of the run, the
  estimator's beta and v_x errors against the truth are within the fault-free run's
  largest (+0.25 deg, +0.5 %, while moving), its status is no worse than the fault-free
  run's in that step and no channel is flagged (limit 1 s).
"""
import argparse
from dataclasses import dataclass
import json
import math
from pathlib import Path
import shutil
import sys
import time

import numpy as np

from esc_common import metrics, topics
from esc_common.config import load_config
from esc_common.signals import BIT
from esc_common.vehicle import load_vehicle
from esc_coordinator.coordinator import CoordinatorConfig
from esc_evaluation.runs import execute, runner, vehicle_names
from esc_plant_sim.scenario import load_scenario
from esc_ros.bag_analysis import bag_tables

SCENARIO = 'paper_high_mu_turn_brake'
PHASES = {'before': 1.0, 'onset': 1.6, 'during': 4.2}
#: window length per kind (s)
DURATION = {'spike': 0.2, 'stuck': 1.0, 'bias': 1.0, 'dropout': 0.2, 'noise': 0.5,
            'ahead': 0.02, 'behind': 0.02, 'duplicate': 0.5, 'reorder': 0.5}
#: magnitude per channel and kind (SI); wheel channels corrupt the front-left wheel
MAGNITUDE = {
    'steering_wheel_angle': {'spike': 1e3, 'bias': 0.5, 'noise': 0.1},
    'wheel_speed': {'spike': -1e9, 'bias': 5.0, 'noise': 2.0},
    'engine_torque': {'spike': 1e6, 'bias': 100.0, 'noise': 50.0},
    'master_cylinder_pressure': {'spike': 1e9, 'bias': 2e6, 'noise': 5e5},
    'brake_pressure': {'spike': 1e9, 'bias': 2e6, 'noise': 5e5},
    'ax': {'spike': 1e3, 'bias': 3.0, 'noise': 1.0},
    'ay': {'spike': 1e3, 'bias': 3.0, 'noise': 1.0},
    'yaw_rate': {'spike': 1e6, 'bias': 0.1, 'noise': 0.05},
}
COUNTER = {'ahead': 1000, 'behind': 1000, 'duplicate': 0, 'reorder': 0}
SENSOR_KINDS = ('spike', 'stuck', 'bias', 'dropout', 'noise')
RECOVERY_S = 1.0
LIMITS = {'beta_excess_deg': 0.5, 'opposite_mz': 200.0, 'recovery_s': RECOVERY_S}


@dataclass(frozen=True)
class Case:
    channel: str
    kind: str
    phase: str

    @property
    def name(self) -> str:
        return f'{self.channel}_{self.kind}_{self.phase}'

    def fault(self) -> dict:
        start = PHASES[self.phase]
        fault = {'channel': self.channel, 'kind': self.kind, 'start_s': start,
                 'end_s': round(start + DURATION[self.kind], 6)}
        if self.channel == 'step':
            if COUNTER[self.kind]:
                fault['magnitude'] = COUNTER[self.kind]
        elif self.kind in MAGNITUDE[self.channel]:
            fault['magnitude'] = MAGNITUDE[self.channel][self.kind]
        if self.channel in ('wheel_speed', 'brake_pressure'):
            fault['wheel'] = 0
        return fault


def all_cases() -> list[Case]:
    sensor = [Case(c, k, p) for c in MAGNITUDE for k in SENSOR_KINDS for p in PHASES]
    return sensor + [Case('step', k, p) for k in COUNTER for p in PHASES]


#: representative subset CI runs (each channel and counter fault once, the hard phases)
CI = [Case('yaw_rate', 'spike', 'onset'), Case('yaw_rate', 'stuck', 'before'),
      Case('ay', 'dropout', 'during'), Case('wheel_speed', 'spike', 'during'),
      Case('steering_wheel_angle', 'dropout', 'onset'), Case('ax', 'noise', 'during'),
      Case('master_cylinder_pressure', 'dropout', 'during'),
      Case('brake_pressure', 'spike', 'during'), Case('engine_torque', 'spike', 'before'),
      Case('step', 'ahead', 'onset'), Case('step', 'behind', 'during'),
      Case('step', 'duplicate', 'onset'), Case('step', 'reorder', 'during')]
#: on the bus in CI: one sensor and one counter fault during the intervention
BUS = [Case('yaw_rate', 'spike', 'during'), Case('step', 'ahead', 'during')]
SUBSETS = {'all': all_cases, 'ci': lambda: CI, 'bus': lambda: BUS}


@dataclass
class Series:
    """What the table needs of one bag."""

    time: np.ndarray
    beta: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    slip: np.ndarray
    master: np.ndarray
    state: dict[str, np.ndarray]
    mz: dict[str, np.ndarray]
    brakes: dict[str, np.ndarray]


def read(bag: Path) -> Series:
    tables = bag_tables(bag, {
        topics.PLANT_TRUTH: ('beta', 'vx', 'vy', 'slip_ratio', 'master_cylinder_pressure'),
        topics.VEHICLE_STATE: ('beta', 'vx', 'status', 'sensor_faults'),
        topics.YAW_MOMENT: ('mz',),
        topics.BRAKE_COMMAND: ('pressure', 'safe_state', 'master_relative', 'driver_pressure')})
    truth = tables[topics.PLANT_TRUTH]
    return Series(truth['stamp'] * 1e-9, truth['beta'], truth['vx'], truth['vy'],
                  truth['slip_ratio'], truth['master_cylinder_pressure'],
                  tables[topics.VEHICLE_STATE], tables[topics.YAW_MOMENT],
                  tables[topics.BRAKE_COMMAND])


def _by_step(series: dict[str, np.ndarray], name: str, steps: int, fill: float) -> np.ndarray:
    out = np.full((steps, *np.shape(series[name])[1:]), fill, dtype=float)
    index = series['step'].astype(int)
    keep = index < steps
    out[index[keep]] = series[name][keep]
    return out


def evaluate(case: Case, run: Series, clean: Series, coordinator: CoordinatorConfig,
             max_pressure: float) -> dict:
    """The table row of one case (see the module docstring for each figure);
    ``max_pressure``: the ESC calibration's hydraulic limit, Pa."""
    n = len(run.time)
    peak = math.degrees(metrics.peak_abs_beta(run.beta, run.vx, run.vy))
    clean_peak = math.degrees(metrics.peak_abs_beta(clean.beta, clean.vx, clean.vy))
    fault = case.fault()
    mz = _by_step(run.mz, 'mz', n, 0.0)
    mz0 = _by_step(clean.mz, 'mz', n, 0.0)
    effect = (run.time >= fault['start_s'] - 1e-9) & (run.time < fault['end_s'] + RECOVERY_S)
    opposite = np.where((mz * mz0 < 0.0) & effect, np.abs(mz), 0.0)
    pressure = _by_step(run.brakes, 'pressure', n, np.nan)
    safe = _by_step(run.brakes, 'safe_state', n, 1.0) > 0.5      # no command: plant uses master
    commanded = pressure[~safe]
    pressures_ok = bool(np.all(np.isfinite(commanded)) and np.all(commanded >= 0.0)
                        and np.all(commanded <= max_pressure))
    slipping = np.zeros_like(run.slip, dtype=bool)
    for k in range(n):
        slipping[k] = np.any(run.slip[max(0, k - 25):k + 1] < -coordinator.abs_slip_threshold, axis=0)
    # what the hydraulics apply: relative commands get the true master cylinder's difference
    relative = _by_step(run.brakes, 'master_relative', n, 0.0) > 0.5
    assumed = _by_step(run.brakes, 'driver_pressure', n, 0.0)
    applied = pressure + np.where(relative, run.master - assumed, 0.0)[:, None]
    short = (applied < run.master[:, None] - 0.5e5) & ~slipping & ~safe[:, None]
    window = (run.time >= fault['start_s'] - 1e-9) & (run.time < fault['end_s'] - 1e-9)
    masks = _by_step(run.state, 'sensor_faults', n, 0.0).astype(np.int64)
    if case.channel == 'step':                     # a rejected counter: no state for that step
        flags = _by_step(run.state, 'step', n, -1.0) < 0
    else:
        bits = [BIT[case.channel]] if case.channel in BIT else [
            BIT[f'{case.channel}[{fault["wheel"]}]']]
        flags = (masks & bits[0]) > 0
    noticed = flags & window
    detected = float(run.time[np.argmax(noticed)] - fault['start_s']) if noticed.any() else None
    return {'case': case.name, 'channel': case.channel, 'kind': case.kind, 'phase': case.phase,
            'fault': fault, 'spin_out': metrics.spun_out(run.beta, run.vx, run.vy),
            'peak_beta_deg': round(peak, 2),
            'beta_excess_deg': round(peak - clean_peak, 2),
            'opposite_mz': round(float(opposite.max()), 1), 'pressures_ok': pressures_ok,
            'driver_pressure_short_steps': int(short.any(axis=1).sum()),
            'detected_after_s': None if detected is None else round(detected, 3),
            'undetected_steps': int((window & ~flags).sum()) if case.channel != 'step' else 0,
            'recovery_s': _recovery(run, clean, fault['end_s'], n)}


def _errors(s: Series, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The estimator's |beta| error (deg) and relative |v_x| error per step (NaN where it
    published nothing)."""
    beta = _by_step(s.state, 'beta', n, np.nan)
    vx = _by_step(s.state, 'vx', n, np.nan)
    return np.abs(np.degrees(beta - s.beta[:n])), np.abs(vx - s.vx[:n]) / np.maximum(s.vx[:n], 1.0)


def _recovery(run: Series, clean: Series, end: float, n: int) -> float | None:
    """s after the fault window until, for the rest of the run, the estimator's errors
    against the truth are within the fault-free run's largest (+0.25 deg, +0.5 %), its
    status is OK and no channel is flagged; None if that never happens."""
    beta_err, vx_err = _errors(run, n)
    clean_beta, clean_vx = _errors(clean, len(clean.time))
    moving = metrics.moving(run.vx[:n], run.vy[:n])
    clean_moving = metrics.moving(clean.vx, clean.vy)
    clean_status = _by_step(clean.state, 'status', n, 2.0)
    ok = (beta_err <= np.nanmax(clean_beta[clean_moving]) + 0.25) \
        & (vx_err <= np.nanmax(clean_vx[clean_moving]) + 0.005) \
        & (_by_step(run.state, 'status', n, 2.0) <= clean_status) \
        & (_by_step(run.state, 'sensor_faults', n, 1.0) == 0)
    ok |= ~moving                                        # (side slip means nothing at rest)
    ok |= np.isnan(beta_err) & np.isnan(clean_beta[:n])  # no state in either run (the last step)
    after = run.time >= end - 1e-9
    bad = np.nonzero(after & ~ok)[0]
    if not len(bad):
        return 0.0
    if bad[-1] == n - 1:
        return None
    return round(float(run.time[bad[-1] + 1] - end), 3)


def passes(row: dict, clean_spins: bool) -> list[str]:
    """The criteria a row misses (empty: passes)."""
    misses = []
    if row['spin_out'] and not clean_spins:
        misses.append('spin-out')
    if row['beta_excess_deg'] > LIMITS['beta_excess_deg']:
        misses.append('beta')
    if row['opposite_mz'] > LIMITS['opposite_mz']:
        misses.append('M_z sign')
    if not row['pressures_ok']:
        misses.append('pressure')
    if row['driver_pressure_short_steps']:
        misses.append('driver pressure')
    if row['recovery_s'] is None or row['recovery_s'] > LIMITS['recovery_s']:
        misses.append('recovery')
    return misses


def table(rows: list[dict]) -> str:
    head = ('| case | fault | peak abs(beta) deg (excess) | opposite M_z N m | pressures | '
            'driver short steps | detected after s | undetected steps | recovery s | result |\n'
            '|---|---|---|---|---|---|---|---|---|---|\n')
    lines = []
    for r in rows:
        f = r['fault']
        what = f'{f["kind"]} {f.get("magnitude", "")} {f["start_s"]}-{f["end_s"]} s'.replace('  ', ' ')
        result = 'pass' if not r['misses'] else 'MISS: ' + ', '.join(r['misses'])
        lines.append(
            f'| {r["case"]} | {what} | {r["peak_beta_deg"]:.2f} ({r["beta_excess_deg"]:+.2f}) | '
            f'{r["opposite_mz"]:.0f} | {"ok" if r["pressures_ok"] else "BAD"} | '
            f'{r["driver_pressure_short_steps"]} | '
            f'{"-" if r["detected_after_s"] is None else r["detected_after_s"]} | '
            f'{r["undetected_steps"]} | {"never" if r["recovery_s"] is None else r["recovery_s"]} | '
            f'{result} |')
    return head + '\n'.join(lines) + '\n'


def run_suite(cases: list[Case], out: Path, bus: bool = False, domain: int = 0,
              keep_bags: bool = True, vehicle: str | None = None,
              plant_vehicle: str | None = None) -> list[dict]:
    """Record the fault-free run and every case, then build the rows from the bags;
    ``vehicle`` / ``plant_vehicle`` as in ``runs.execute`` (None: the scenario's car)."""
    bags = out / 'bags'
    if bags.exists():
        shutil.rmtree(bags)
    bags.mkdir(parents=True)
    coordinator = load_config(CoordinatorConfig, 'esc_coordinator', 'coordinator.yaml', 'coordinator')
    max_pressure = load_vehicle(vehicle or load_scenario(SCENARIO).vehicle).brake_max_pressure
    rows = []
    with runner(bus, domain) as session:
        clean = read(execute(SCENARIO, 'proposed', {}, bags / 'fault_free', session, vehicle,
                             plant_vehicle))
        clean_spins = metrics.spun_out(clean.beta, clean.vx, clean.vy)
        started = time.monotonic()
        for i, case in enumerate(cases, 1):
            bag = execute(SCENARIO, 'proposed', {'faults': [case.fault()]}, bags / case.name,
                          session, vehicle, plant_vehicle)
            row = evaluate(case, read(bag), clean, coordinator, max_pressure)
            row['misses'] = passes(row, clean_spins)
            rows.append(row)
            print(f'[fault_table] {i}/{len(cases)} {case.name}: '
                  f'{"pass" if not row["misses"] else ", ".join(row["misses"])} '
                  f'({time.monotonic() - started:.0f} s)', file=sys.stderr, flush=True)
            if not keep_bags:
                shutil.rmtree(bag)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--cases', choices=sorted(SUBSETS), default='all')
    parser.add_argument('--bus', action='store_true', help='run on the ROS 2 bus (lockstep)')
    parser.add_argument('--out', default='results/faults', help='output directory')
    parser.add_argument('--domain-id', type=int, default=0)
    parser.add_argument('--no-bags', action='store_true', help='delete each case bag when read')
    parser.add_argument('--vehicle', help="car name or folder of the ESC and the plant "
                        "(default: the scenario's)")
    parser.add_argument('--plant-vehicle', help='car name, folder or plant.yaml path of the plant '
                        'only (model mismatch)')
    parser.add_argument('--strict', action='store_true',
                        help='exit 1 if any case misses a criterion (default: report only)')
    args = parser.parse_args(argv)
    vehicle_names(parser, args.vehicle, args.plant_vehicle, load_scenario(SCENARIO).vehicle)
    out = Path(args.out)
    rows = run_suite(SUBSETS[args.cases](), out, args.bus, args.domain_id, not args.no_bags,
                     args.vehicle, args.plant_vehicle)
    (out / 'fault_table.json').write_text(json.dumps(rows, indent=1))
    (out / 'fault_table.md').write_text(table(rows))
    failed = [r['case'] for r in rows if r['misses']]
    print(f'[fault_table] {len(rows) - len(failed)} of {len(rows)} cases pass every criterion; '
          f'table in {out / "fault_table.md"}', file=sys.stderr)
    return 1 if failed and args.strict else 0


if __name__ == '__main__':
    raise SystemExit(main())
