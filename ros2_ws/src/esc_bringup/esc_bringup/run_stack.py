"""run_stack: run a scenario on the ROS 2 bus as separate node processes (plant_sim,
estimator, tire_identifier, supervisor, coordinator, recorder), record it to an MCAP bag
under bags/, and print a summary computed from the bag.

    ros2 run esc_bringup run_stack                      # high mu, ESC off and on, compared
    ros2 run esc_bringup run_stack --scenario paper_low_mu_slalom_brake --variant proposed
    ros2 run esc_bringup run_stack --variant none       # the plant and the driver only
    ros2 run esc_bringup run_stack --variant proposed --mode realtime --foxglove
                                   # and watch it in Foxglove at ws://127.0.0.1:8765
    ros2 run esc_bringup run_stack --variant proposed --plant-vehicle /tmp/heavy_sedan
                                   # model mismatch: the ESC keeps the scenario car's esc.yaml

Each run checks that the bag holds every message each node published.
"""
import argparse
from datetime import UTC, datetime
import json
import os
from pathlib import Path
import sys

from esc_bringup.bus_session import BusSession
from esc_bringup.stack_processes import run_vehicles
from esc_common.validation import ConfigError
from esc_common.vehicle import load_vehicle
from esc_plant_sim.offline_cli import parse_overrides
from esc_plant_sim.plant_model import load_plant_vehicle
from esc_supervisor.supervisor import VARIANTS

#: longest --foxglove-wait: well inside the plant's discovery_timeout_s (20 s), which also
#: counts the other nodes' start-up
FOXGLOVE_WAIT_MAX_S = 15.0


def run_once(scenario: str, variant: str, mode: str, bag: Path, domain: int,
             overrides: dict, time_scale: float = 1.0, timeout: float = 600.0,
             extra: dict[str, dict] | None = None, vehicle: str | None = None,
             plant_vehicle: str | None = None, niceness: dict[str, int] | None = None,
             foxglove_port: int | None = None, foxglove_from: str = 'recorder') -> tuple[int, dict]:
    """One run in a stack of its own (a BusSession of one run); ``variant`` 'none' starts
    no ESC node. ``vehicle`` (car name or folder; None: the scenario's) gives every ESC
    node its esc.yaml and the plant its plant.yaml; ``plant_vehicle`` (car name, folder or
    plant.yaml path) gives the plant another car (model mismatch). ``extra`` adds
    parameters per node, ``niceness`` sets each process's (default
    stack_processes.BACKGROUND_NICENESS); ``foxglove_port`` also serves the run live to
    Foxglove there, from the recorder or the bridge node (``foxglove_from``). The summary
    also has every process's exit code; a code other than 0 fails the run."""
    with BusSession(domain, mode, time_scale, timeout, extra, niceness, foxglove_port,
                    foxglove_from) as session:
        code, summary = session.run(scenario, variant, bag, overrides, vehicle, plant_vehicle)
        codes = session.close()
        interrupted = session.interrupted
    if summary:
        summary['exit_codes'] = codes
    failed = any(c != 0 for c in codes.values()) or interrupted
    if failed:
        print(f'[run_stack] run failed: exit codes {codes}'
              + (f', interrupted by {interrupted}' if interrupted else ''), file=sys.stderr)
    return (1 if failed or code else 0), summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='paper_high_mu_turn_brake')
    parser.add_argument('--variant', action='append', choices=(*VARIANTS, 'none'),
                        help="ESC variant, or 'none' for no ESC nodes; repeatable "
                             '(default: off and proposed)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='scenario override, e.g. driver.steering.amplitude_deg=180')
    parser.add_argument('--vehicle', help="car name or folder for the ESC (its esc.yaml) and the "
                                          "plant (its plant.yaml); default: the scenario's car")
    parser.add_argument('--plant-vehicle', help='car name, folder or plant.yaml path for the plant '
                                                'only (model mismatch; default: --vehicle)')
    parser.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    parser.add_argument('--time-scale', type=float, default=1.0,
                        help='realtime mode: sim seconds per wall second')
    parser.add_argument('--bags', default=os.environ.get('ESC_BAGS', 'bags'),
                        help='directory for the run bags')
    parser.add_argument('--name', help='bag name prefix (default: <scenario>_<UTC time>)')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    parser.add_argument('--timeout', type=float, default=600.0, help='wall-time limit per run, s')
    parser.add_argument('--foxglove', nargs='?', type=int, const=8765, metavar='PORT',
                        help='also serve the run live to Foxglove at ws://127.0.0.1:PORT '
                             '(default 8765); try --mode realtime to watch at the pace of the car')
    parser.add_argument('--foxglove-from', choices=('recorder', 'bridge'), default='recorder',
                        help='who serves it: the recorder, from what it records (default: no '
                             'further reader on the bus), or the foxglove_bridge node')
    parser.add_argument('--foxglove-wait', type=float, default=0.0, metavar='S',
                        help='with --foxglove from the recorder: start the run once a viewer '
                             'reads, or after S s (at most 15)')
    args = parser.parse_args(argv)
    variants = args.variant or ['off', 'proposed']
    if not 0.0 <= args.foxglove_wait <= FOXGLOVE_WAIT_MAX_S:
        parser.error(f'--foxglove-wait: {args.foxglove_wait:g}; give 0-{FOXGLOVE_WAIT_MAX_S:g} s '
                     "(the plant gives up on a recorder that has not subscribed after 20 s)")
    if args.foxglove_wait and (args.foxglove is None or args.foxglove_from != 'recorder'):
        parser.error('--foxglove-wait: only with --foxglove served by the recorder')
    extra = {'recorder': {'foxglove_wait_s': args.foxglove_wait}} if args.foxglove_wait else {}
    try:                                  # refuse a bad scenario or vehicle before any process
        overrides = parse_overrides(args.set)
        vehicle, plant_vehicle = run_vehicles(args.scenario, overrides, args.vehicle,
                                              args.plant_vehicle)
        load_vehicle(vehicle)
        load_plant_vehicle(plant_vehicle)
    except (ConfigError, FileNotFoundError) as err:
        print(f'[run_stack] error: {err}', file=sys.stderr)
        return 2
    stamp = datetime.now(UTC).strftime('%Y%m%dT%H%M%S')
    prefix = args.name or f'{args.scenario}_{stamp}'
    results, status = {}, 0
    for variant in variants:
        bag = Path(args.bags) / (f'{prefix}_{variant}' if len(variants) > 1 else prefix)
        if bag.exists():
            print(f'[run_stack] {bag} exists: pass another --name or delete it', file=sys.stderr)
            return 2
        print(f'[run_stack] {args.scenario}, ESC {variant}, {args.mode} -> {bag} '
              f'(ROS_DOMAIN_ID={args.domain_id})', file=sys.stderr, flush=True)
        code, summary = run_once(args.scenario, variant, args.mode, bag, args.domain_id,
                                 overrides, args.time_scale, args.timeout, extra=extra,
                                 vehicle=args.vehicle,
                                 plant_vehicle=args.plant_vehicle, foxglove_port=args.foxglove,
                                 foxglove_from=args.foxglove_from)
        status = status or code
        results[variant] = summary
    print(json.dumps(results if len(results) > 1 else next(iter(results.values())), indent=2))
    if len(results) > 1:
        print(f'\n{"ESC":12s} {"peak |beta|":>12s} {"peak |r-r_d|":>13s} {"spin-out":>9s}')
        for variant, s in results.items():
            print(f'{variant:12s} {s.get("peak_abs_beta_deg", float("nan")):>9.2f} deg '
                  f'{s.get("peak_yaw_rate_error", float("nan")):>8.3f} rad/s '
                  f'{"yes" if s.get("spin_out") else "no":>9s}')
    return status


if __name__ == '__main__':
    raise SystemExit(main())
