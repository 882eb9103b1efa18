"""offline_run: run a scenario with the plant core, no ROS graph; optional bag and plot.

    offline_run paper_high_mu_turn_brake --bag bags/offline_high_mu --plot high_mu.png
"""
import argparse
import json
from pathlib import Path
import sys

import numpy as np
import yaml

from esc_common.metrics import peak_abs_beta, speed_lost, spun_out
from esc_common.validation import ConfigError
from esc_plant_sim.offline import Recording, make_plant, run


def summary(rec: Recording) -> dict:
    t = rec.truth
    return {
        'scenario': rec.scenario.name, 'duration_s': float(t['time'][-1]),
        'peak_abs_beta_deg': float(np.degrees(peak_abs_beta(t['beta'], t['vx'], t['vy']))),
        'spin_out': spun_out(t['beta'], t['vx'], t['vy']),
        'peak_abs_ay': float(np.max(np.abs(t['ay']))),
        'peak_abs_yaw_rate': float(np.max(np.abs(t['yaw_rate']))),
        'speed_lost_mps': speed_lost(t['vx']),
        'final_lateral_displacement_m': float(t['lateral_displacement'][-1]),
    }


def parse_overrides(items: list[str]) -> dict:
    """``--set dotted.key=value`` items as a mapping (values YAML)."""
    out = {}
    for item in items:
        key, sep, value = item.partition('=')
        if not sep:
            raise ConfigError(f'--set {item!r}: use dotted.key=value')
        try:
            out[key] = yaml.safe_load(value)
        except yaml.YAMLError as err:
            reason = getattr(err, 'problem', None) or err
            raise ConfigError(f'--set {item!r}: {value!r} is not valid YAML ({reason}); '
                              'quote it, e.g. --set "a.b=[1, 2]"') from err
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('scenario', help='scenario name or YAML path')
    parser.add_argument('--vehicle', help="car name, car folder or plant.yaml path "
                                          "(default: the scenario's car)")
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a scenario field, e.g. driver.steering.amplitude_deg=180')
    parser.add_argument('--rate', type=float, default=1000.0, help='integration rate, Hz')
    parser.add_argument('--bag', help='write sensors and ground truth to this new bag directory')
    parser.add_argument('--plot', help='write a PNG of the run')
    args = parser.parse_args(argv)
    if args.bag and Path(args.bag).exists():
        parser.error(f'--bag {args.bag} exists already: choose another or delete it')
    try:
        plant = make_plant(args.scenario, args.vehicle, args.rate,
                           overrides=parse_overrides(args.set))
    except ValueError as err:          # ConfigError, or a rate that is no multiple of 50 Hz
        print(f'offline_run: {err}', file=sys.stderr)
        return 2
    rec = run(plant)
    if args.bag:
        from esc_ros.offline_bag import write_recording
        write_recording(rec, args.bag)
    if args.plot:
        from esc_plant_sim.plots import plot_run
        plot_run(rec, args.plot)
    print(json.dumps(summary(rec), indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
