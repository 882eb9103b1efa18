"""reproduce_paper: the comparisons of Choi & Choi 2014 Sec. VII as numbers and plots.

    ros2 run esc_evaluation reproduce_paper            # on the bus (lockstep), ~1 min
    ros2 run esc_evaluation reproduce_paper --offline  # same topics, no ROS graph, ~30 s

Runs the high-mu (turn + braking) and low-mu (slalom + braking) paper scenarios for the
car without ESC and each controller (Fig. 7 ablations on high mu), records every run to a
bag, computes the shared metrics from the bags, and writes a Markdown and JSON table,
Fig. 6- and Fig. 7-like plots and the paper's claims checked one by one.
"""
import argparse
from datetime import UTC, datetime
import json
import os
from pathlib import Path
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from esc_evaluation.run_data import RunData, run_metrics  # noqa: E402
from esc_evaluation.runs import execute, load, runner, vehicle_names  # noqa: E402
from esc_plant_sim.scenario import load_scenario  # noqa: E402

HIGH, LOW = 'paper_high_mu_turn_brake', 'paper_low_mu_slalom_brake'
RUNS = {HIGH: [None, 'conventional', 'proposed', 'lag_only', 'betad_only', 'rule_based'],
        LOW: [None, 'conventional', 'proposed', 'rule_based']}
LABEL = {None: 'no ESC', 'conventional': 'conventional MPC', 'proposed': 'proposed MPC',
         'lag_only': 'lag only (no beta_d)', 'betad_only': 'beta_d only (no lag)',
         'rule_based': 'rule-based ESC'}


def plot(runs: dict, variants: list, path: Path, title: str) -> None:
    """Steering, r vs r_d, beta vs beta_d, M_z, ESC brake pressure: all on one figure."""
    fig, ax = plt.subplots(5, 1, figsize=(10, 13), sharex=True)
    for variant in variants:
        run: RunData = runs[variant]
        t = run.time
        moving = np.hypot(run.truth['vx'], run.truth['vy']) >= 2.0
        line = ax[1].plot(t, run.truth['yaw_rate'], label=LABEL[variant])[0]
        ax[2].plot(t, np.where(moving, np.degrees(run.truth['beta']), np.nan), color=line.get_color())
        if variant is None:
            ax[0].plot(t, np.degrees(run.truth['steering_wheel_angle']), color='k')
            continue
        n = len(run.command['step'])
        ax[1].plot(t[:n], run.command['yaw_rate_desired'], ls='--', color=line.get_color(), lw=0.8)
        ax[2].plot(t[:n], np.degrees(run.command['beta_desired']), ls='--', color=line.get_color(),
                   lw=0.8)
        ax[3].plot(t[:n], run.command['mz'], color=line.get_color())
        ax[4].plot(t[:n], run.brakes['esc_pressure'].sum(axis=1) / 1e5, color=line.get_color())
    labels = ('steering-wheel angle [deg]', 'yaw rate r (solid), r_d (dashed) [rad/s]',
              'side slip beta (solid), beta_d (dashed) [deg]', 'corrective moment M_z [N m]',
              'ESC brake pressure, 4 wheels summed [bar]')
    for a, text in zip(ax, labels, strict=True):
        a.set_ylabel(text, fontsize=8)
        a.grid(True, alpha=0.3)
    ax[2].set_ylim(-20, 20)
    ax[1].legend(fontsize=8, loc='best')
    ax[-1].set_xlabel('time [s]')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def claims(m: dict) -> list[dict]:
    """The paper's qualitative claims (digest Sec. 6), checked on the metrics."""
    h, lo = m[HIGH], m[LOW]
    p, c = h['proposed'], h['conventional']
    out = [
        ('high mu: without ESC the car spins out', h['none']['spin_out']),
        ('high mu: the conventional MPC keeps the car from spinning out', not c['spin_out']),
        ('high mu: proposed peak |beta| well below the conventional (>= 25 %)',
         p['peak_abs_beta_deg'] <= 0.75 * c['peak_abs_beta_deg']),
        ('high mu: nearly equal integral |M_z| (within 25 %)',
         abs(p['integral_abs_mz'] - c['integral_abs_mz']) <= 0.25 * c['integral_abs_mz']),
        ('high mu: the conventional deviates more from r_d',
         c['rms_yaw_rate_error'] > p['rms_yaw_rate_error']),
        ('Fig. 7: lag only stabilises better than the conventional (smaller peak |beta|)',
         h['lag_only']['peak_abs_beta_deg'] < c['peak_abs_beta_deg']),
        ('Fig. 7: lag only needs a smaller peak M_z than the proposed with beta_d',
         h['lag_only']['peak_abs_mz'] < p['peak_abs_mz']),
        ('Fig. 7: beta_d only stabilises better than the conventional',
         h['betad_only']['peak_abs_beta_deg'] < c['peak_abs_beta_deg']),
        ('low mu: without ESC excessive side slip (> 6 deg)',
         lo['none']['peak_abs_beta_deg'] > 6.0),
        ('low mu: the conventional leaves excessive beta (> 6 deg)',
         lo['conventional']['peak_abs_beta_deg'] > 6.0),
        ('low mu: proposed tracks r_d better than the conventional',
         lo['proposed']['rms_yaw_rate_error'] < lo['conventional']['rms_yaw_rate_error']),
        ('low mu: proposed uses a smaller |M_z| (peak and integral)',
         lo['proposed']['peak_abs_mz'] <= lo['conventional']['peak_abs_mz']
         and lo['proposed']['integral_abs_mz'] <= lo['conventional']['integral_abs_mz']),
    ]
    return [{'claim': text, 'reproduces': bool(ok)} for text, ok in out]


def markdown(m: dict, checked: list[dict]) -> str:
    cols = ('peak_abs_beta_deg', 'spin_out', 'rms_yaw_rate_error', 'peak_yaw_rate_error',
            'peak_abs_mz', 'integral_abs_mz', 'speed_lost_mps', 'path_deviation_m',
            'activation_time_s')
    head = ('run', 'peak abs(beta) deg', 'spin-out', 'RMS r-r_d rad/s', 'peak r-r_d rad/s',
            'peak abs(M_z) N m', 'int abs(M_z) N m s', 'speed lost m/s', 'path dev m',
            'activation s')
    lines = []
    for scenario, rows in m.items():
        lines += [f'### {scenario}', '', '| ' + ' | '.join(head) + ' |',
                  '|' + '---|' * len(head)]
        for variant, r in rows.items():
            cells = []
            for c in cols:
                v = r.get(c)
                cells.append('-' if v is None or (isinstance(v, float) and np.isnan(v)) else
                             ('yes' if v is True else 'no' if v is False else f'{v:.3g}'))
            lines.append(f'| {LABEL[None if variant == "none" else variant]} | ' + ' | '.join(cells)
                         + ' |')
        lines.append('')
    lines += ['### Claims', ''] + [f'- {"reproduces" if c["reproduces"] else "does NOT reproduce"}: '
                                   f'{c["claim"]}' for c in checked]
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--offline', action='store_true', help='no ROS graph (faster)')
    parser.add_argument('--vehicle', help="car name or folder of the ESC and the plant (default: "
                                          "the paper scenarios' d_class_sedan)")
    parser.add_argument('--plant-vehicle', help='car name, folder or plant.yaml path of the plant '
                                                'only (model mismatch; default: --vehicle)')
    parser.add_argument('--out', help='report directory (default results/paper[_<vehicle>]'
                                      '[_plant_<plant vehicle>])')
    parser.add_argument('--bags', help='bag directory (default bags/paper_<UTC time>)')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    args = parser.parse_args(argv)
    esc_car, plant_car = vehicle_names(parser, args.vehicle, args.plant_vehicle,
                                       load_scenario(HIGH).vehicle)
    label = ('paper' + (f'_{esc_car}' if args.vehicle else '')
             + (f'_plant_{plant_car}' if args.plant_vehicle else ''))
    stamp = datetime.now(UTC).strftime('%Y%m%dT%H%M%S')
    bags = Path(args.bags or f'bags/{label}_{stamp}')
    out = Path(args.out or f'results/{label}')
    out.mkdir(parents=True, exist_ok=True)
    total = sum(len(v) for v in RUNS.values())
    runs: dict = {scenario: {} for scenario in RUNS}
    metrics: dict = {scenario: {} for scenario in RUNS}
    # on the bus one stack for the car without ESC, one for every ESC variant
    order = sorted(((s, v) for s, variants in RUNS.items() for v in variants),
                   key=lambda run: run[1] is not None)
    with runner(not args.offline, args.domain_id) as session:
        for k, (scenario, variant) in enumerate(order, 1):
            name = f'{scenario}_{variant or "none"}'
            print(f'[reproduce_paper] {k}/{total} {name} ({"offline" if args.offline else "bus"})',
                  file=sys.stderr, flush=True)
            bag = execute(scenario, variant, {}, bags / name, session, args.vehicle,
                          args.plant_vehicle)
            runs[scenario][variant] = load(bag)
            metrics[scenario][variant or 'none'] = run_metrics(runs[scenario][variant])
    plot(runs[HIGH], RUNS[HIGH][:3] + ['rule_based'], out / 'fig6a_high_mu.png',
         'High mu 0.85, turn + driver braking at 4 s (cf. paper Fig. 6a)')
    plot(runs[LOW], RUNS[LOW], out / 'fig6b_low_mu.png',
         'Low mu 0.3, slalom + driver braking at 4 s (cf. paper Fig. 6b)')
    plot(runs[HIGH], ['conventional', 'proposed', 'lag_only', 'betad_only'], out / 'fig7_ablations.png',
         'High mu: lagged tire forces and beta_d tracking (cf. paper Fig. 7)')
    checked = claims(metrics)
    (out / 'metrics.json').write_text(json.dumps({'bags': str(bags), 'metrics': metrics,
                                                  'claims': checked}, indent=2) + '\n')
    (out / 'metrics.md').write_text(markdown(metrics, checked))
    print(markdown(metrics, checked))
    print(f'[reproduce_paper] report: {out}/metrics.md, figures in {out}, bags in {bags}',
          file=sys.stderr)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
