"""fmvss126: the FMVSS 126 / UN GTR 8 ESC test for one controller variant.

    ros2 run esc_evaluation fmvss126 --variant proposed            # on the bus, ~2 min
    ros2 run esc_evaluation fmvss126 --variant none --offline      # the car without ESC

Slowly increasing steer left and right gives A (the steering-wheel angle at 0.3 g);
then the sine-with-dwell series 1.5A, 2A, ... up to the larger of 6.5A and 270 deg
(300 deg cap), counter-clockwise and clockwise. Every run is recorded to a bag and
evaluated from it (fmvss126.py: filters, zeroing, BOS/COS, peak yaw rate, lateral
displacement). Writes report.md, report.json and plots, with a verdict per run and
overall and the margins to each limit. The plant is deterministic, so one run per
direction stands for the standard's three.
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

from esc_evaluation import fmvss126 as f  # noqa: E402
from esc_evaluation.runs import execute, load, runner, vehicle_names  # noqa: E402
from esc_plant_sim.scenario import load_scenario  # noqa: E402
from esc_supervisor.supervisor import VARIANTS  # noqa: E402

SIS, SWD = 'fmvss126_slowly_increasing_steer', 'fmvss126_sine_with_dwell'


def plot(results: list[dict], a_deg: float, path: Path, title: str) -> None:
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for direction, marker in (('left', 'o'), ('right', 's')):
        rows = [r for r in results if r['direction'] == direction]
        amp = [r['amplitude_deg'] for r in rows]
        ax[0].plot(amp, [100 * r['yaw_ratio_1000'] for r in rows], marker=marker,
                   label=f'{direction}: COS + 1.000 s')
        ax[0].plot(amp, [100 * r['yaw_ratio_1750'] for r in rows], marker=marker, ls='--',
                   label=f'{direction}: COS + 1.750 s')
        ax[1].plot(amp, [r['lateral_displacement'] for r in rows], marker=marker, label=direction)
    ax[0].axhline(100 * f.YAW_RATIO_1000, color='r', lw=1, label=f'limit {100 * f.YAW_RATIO_1000:.0f} %')
    ax[0].axhline(100 * f.YAW_RATIO_1750, color='orange', lw=1, label=f'limit {100 * f.YAW_RATIO_1750:.0f} %')
    ax[0].set_ylabel('yaw rate / peak yaw rate [%]')
    ax[1].axhline(f.DISPLACEMENT_MIN, color='r', lw=1, label=f'limit {f.DISPLACEMENT_MIN} m')
    ax[1].axvline(f.RESPONSIVENESS_FROM * a_deg, color='gray', ls=':', label='5A')
    ax[1].set_ylabel(f'lateral displacement at BOS + {f.DISPLACEMENT_TIME} s [m]')
    for a in ax:
        a.set_xlabel('steering amplitude [deg]')
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--variant', default='proposed', choices=(*VARIANTS, 'none'),
                        help="ESC variant, or 'none'")
    parser.add_argument('--offline', action='store_true', help='no ROS graph (faster)')
    parser.add_argument('--vehicle', help="car name or folder of the ESC and the plant (default: "
                                          "the scenarios' d_class_sedan)")
    parser.add_argument('--plant-vehicle', help='car name, folder or plant.yaml path of the plant '
                                                'only (model mismatch; default: --vehicle)')
    parser.add_argument('--amplitudes', type=float, nargs='+',
                        help='run only these amplitudes (deg) instead of the series')
    parser.add_argument('--out', help='report directory (default results/fmvss126_<variant>'
                                      '[_<vehicle>][_plant_<plant vehicle>])')
    parser.add_argument('--bags', help='bag directory (default bags/fmvss126_<variant>_<time>)')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    args = parser.parse_args(argv)
    variant = None if args.variant == 'none' else args.variant
    esc_car, plant_car = vehicle_names(parser, args.vehicle, args.plant_vehicle,
                                       load_scenario(SWD).vehicle)
    label = (args.variant + (f'_{esc_car}' if args.vehicle else '')
             + (f'_plant_{plant_car}' if args.plant_vehicle else ''))
    stamp = datetime.now(UTC).strftime('%Y%m%dT%H%M%S')
    bags = Path(args.bags or f'bags/fmvss126_{label}_{stamp}')
    out = Path(args.out or f'results/fmvss126_{label}')
    out.mkdir(parents=True, exist_ok=True)
    bus = not args.offline

    def progress(text: str) -> None:
        print(f'[fmvss126] {text}', file=sys.stderr, flush=True)

    with runner(bus, args.domain_id) as session:     # one stack for the whole series
        angles = []
        for direction in ('left', 'right'):
            progress(f'slowly increasing steer, {direction}')
            run = load(execute(SIS, variant, {'driver.steering.direction': direction},
                               bags / f'sis_{direction}', session, args.vehicle, args.plant_vehicle))
            angles.append(f.sis_angle_deg(run))
        a_deg = round(float(np.mean(angles)), 1)
        amplitudes = args.amplitudes or f.amplitude_series(a_deg)
        steer_start = load_scenario(SWD).spec['steering']['start_s']
        results = []
        total = 2 * len(amplitudes)
        for direction in ('left', 'right'):
            for amp in amplitudes:
                progress(f'{len(results) + 1}/{total} sine with dwell {amp:.1f} deg {direction} '
                         f'(A = {a_deg} deg)')
                run = load(execute(SWD, variant, {'driver.steering.amplitude_deg': amp,
                                                  'driver.steering.direction': direction},
                                   bags / f'swd_{direction}_{amp:.1f}', session, args.vehicle,
                                   args.plant_vehicle))
                result = f.swd_result(run, amp, a_deg, steer_start)
                results.append(result.as_dict())
    required = [r for r in results if r['responsiveness_required']]
    margins = {
        'yaw_ratio_1000': f.YAW_RATIO_1000 - max(r['yaw_ratio_1000'] for r in results),
        'yaw_ratio_1750': f.YAW_RATIO_1750 - max(r['yaw_ratio_1750'] for r in results),
        'lateral_displacement_m': (min(r['lateral_displacement'] for r in required)
                                   - f.DISPLACEMENT_MIN) if required else None,
    }
    passed = all(r['passed'] for r in results)
    report = {'variant': args.variant, 'vehicle': esc_car,
              **({'plant_vehicle': plant_car} if args.plant_vehicle else {}),
              'mode': 'bus' if bus else 'offline',
              'A_deg': a_deg, 'A_runs_deg': angles, 'amplitudes_deg': amplitudes,
              'passed': passed, 'margins': margins, 'runs': results, 'bags': str(bags)}
    (out / 'report.json').write_text(json.dumps(report, indent=2) + '\n')
    plant = f' (plant: {plant_car})' if args.plant_vehicle else ''
    title = (f'FMVSS 126 sine with dwell, {esc_car}{plant}, ESC {args.variant}: '
             f'{"PASS" if passed else "FAIL"}')
    plot(results, a_deg, out / 'swd_criteria.png', title)
    lines = [f'# {title}', '', f'A = {a_deg} deg (SIS left/right: '
             f'{", ".join(f"{x:.2f}" for x in angles)} deg); {len(results)} runs, '
             f'{"bus, lockstep" if bus else "offline"}; bags: `{bags}`', '',
             'Margins (worst run; negative = limit exceeded): yaw rate at COS+1.000 s '
             f'{100 * margins["yaw_ratio_1000"]:+.1f} points to the {100 * f.YAW_RATIO_1000:.0f} % limit, '
             f'at COS+1.750 s {100 * margins["yaw_ratio_1750"]:+.1f} points to '
             f'{100 * f.YAW_RATIO_1750:.0f} %, lateral displacement '
             + (f'{margins["lateral_displacement_m"]:+.2f} m to {f.DISPLACEMENT_MIN} m' if required
                else 'not required (no run >= 5A)'), '',
             '| direction | amplitude deg | peak r rad/s | r(COS+1.0)/peak | r(COS+1.75)/peak | '
             'displacement m | verdict |', '|---|---|---|---|---|---|---|']
    for r in results:
        lines.append(f'| {r["direction"]} | {r["amplitude_deg"]:.1f} | {r["peak_yaw_rate"]:.3f} | '
                     f'{100 * r["yaw_ratio_1000"]:.1f} % | {100 * r["yaw_ratio_1750"]:.1f} % | '
                     f'{r["lateral_displacement"]:.2f}{"" if r["responsiveness_required"] else " (n/a)"}'
                     f' | {"pass" if r["passed"] else "FAIL"} |')
    (out / 'report.md').write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))
    progress(f'report: {out}/report.md; overall {"PASS" if passed else "FAIL"}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
