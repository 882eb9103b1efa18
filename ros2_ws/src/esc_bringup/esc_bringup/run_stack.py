"""run_stack: run a scenario on the ROS 2 bus as separate node processes (plant_sim,
estimator, tire_identifier, supervisor, coordinator, recorder), record it to an MCAP bag
under bags/, and print a summary computed from the bag.

    ros2 run esc_bringup run_stack                      # high mu, ESC off and on, compared
    ros2 run esc_bringup run_stack --scenario paper_low_mu_slalom_brake --variant proposed
    ros2 run esc_bringup run_stack --variant none       # the plant and the driver only
    ros2 run esc_bringup run_stack --variant proposed --plant-vehicle /tmp/heavy_sedan
                                   # model mismatch: the ESC keeps the scenario car's esc.yaml

Each run checks that the bag holds every message each node published.
"""
import argparse
from datetime import UTC, datetime
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import yaml

from esc_bringup.graph import wait_for_graph
from esc_bringup.process_supervisor import ProcessSupervisor
from esc_common import topics
from esc_common.validation import ConfigError
from esc_common.vehicle import load_vehicle
from esc_plant_sim.offline_cli import parse_overrides
from esc_plant_sim.plant_model import load_plant_vehicle
from esc_plant_sim.scenario import load_scenario
from esc_ros.bag_analysis import bag_summary, delivery_counts
from esc_ros.bag_io import topic_counts
from esc_supervisor.supervisor import VARIANTS

#: CPU niceness of the processes off the sensor -> brake critical path (the identifier's
#: result is only used one step later; the recorder only stores)
BACKGROUND_NICENESS = {'recorder': 10, 'tire_identifier': 5}
#: readers each ESC output must have before the plant starts (with the recorder)
ESC_GRAPH = {topics.absolute(topics.VEHICLE_STATE): (1, 4),
             topics.absolute(topics.TIRE_PARAMETERS): (1, 4),
             topics.absolute(topics.YAW_MOMENT): (1, 2),
             topics.absolute(topics.SUPERVISOR_DEBUG): (1, 1),
             topics.absolute(topics.BRAKE_COMMAND): (1, 1)}
#: lockstep: the ESC nodes' input_timeout_s. The plant waits for every step's command
#: (command_timeout_s, 1 s), so a slow input (a loaded machine, a niced identifier) must
#: not turn into a wall-clock-dependent fallback; half the plant's timeout still gives
#: a safe-state command before the plant gives up. Real time keeps the ECU's 0.1 s.
LOCKSTEP_INPUT_TIMEOUT_S = 0.5
#: every node refuses a parameter it does not declare (a misspelling in a run is an error)
STRICT = {'strict_parameters': True}
ESC_NODES = (('esc_estimators', 'estimator', 'estimator.yaml'),
             ('esc_estimators', 'tire_identifier', 'tire_identifier.yaml'),
             ('esc_supervisor', 'supervisor', 'supervisor.yaml'),
             ('esc_coordinator', 'coordinator', 'coordinator.yaml'))


def executable(package: str, name: str) -> str:
    """<prefix>/lib/<package>/<name>, as ros2 run resolves it."""
    return str(Path(get_package_prefix(package)) / 'lib' / package / name)


def params_file(package: str, name: str) -> str:
    return str(Path(get_package_share_directory(package)) / 'config' / name)


def ros_args(params: dict[str, object], file: str | None = None) -> list[str]:
    out = ['--ros-args']
    if file:
        out += ['--params-file', file]
    for key, value in params.items():
        if isinstance(value, str):
            # YAML-quoted, so 'off' stays a string and '' is a valid empty override
            text = "'" + value.replace("'", "''") + "'"
        else:
            text = json.dumps(value)
        out += ['-p', f'{key}:={text}']
    return out


def node_env(domain: int) -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), OPENBLAS_NUM_THREADS='1',
                OMP_NUM_THREADS='1', MKL_NUM_THREADS='1', NUMBA_NUM_THREADS='1',
                PYTHONUNBUFFERED='1')


def git_output(root: Path, *args: str) -> str:
    """What ``git <args>`` prints in ``root`` ('unknown' without git or a work tree)."""
    try:
        return subprocess.run(['git', '-C', str(root), *args], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return 'unknown'


def start_stack(sup: ProcessSupervisor, domain: int, variant: str, bag: Path,
                extra: dict[str, dict], mode: str = 'realtime', vehicle: str | None = None
                ) -> dict[str, dict]:
    """The recorder and, unless ``variant`` is 'none', the four ESC nodes for the plant's
    ``mode``, with the calibration of ``vehicle`` (None: their config's), connected to each
    other before the plant starts; returns the parameters given to each node."""
    env = node_env(domain)
    node_params: dict[str, dict] = {'recorder': {'output': str(bag), **STRICT,
                                                 **extra.get('recorder', {})}}
    sup.start('recorder', [executable('esc_ros', 'recorder'),
                           *ros_args(node_params['recorder'],
                                     params_file('esc_ros', 'recorder.yaml'))], env,
              niceness=BACKGROUND_NICENESS['recorder'])
    if variant == 'none':
        return node_params
    for package, name, config in ESC_NODES:
        params = {'use_sim_time': True, **STRICT, **({'vehicle': vehicle} if vehicle else {}),
                  **extra.get(name, {})}
        if mode == 'lockstep':
            params.setdefault('input_timeout_s', LOCKSTEP_INPUT_TIMEOUT_S)
        if name == 'supervisor':
            params['variant'] = variant
        node_params[name] = params
        sup.start(name, [executable(package, name),
                         *ros_args(params, params_file(package, config))], env,
                  niceness=BACKGROUND_NICENESS.get(name, 0))
    # the control chain and the recorder must be connected before step 0
    if not wait_for_graph(domain, ESC_GRAPH, timeout=60.0):
        print(f'[run_stack] the ESC nodes did not all connect within 60 s; logs in {sup.log_dir}',
              file=sys.stderr)
    return node_params


def run_vehicles(scenario: str, overrides: dict, vehicle: str | None,
                 plant_vehicle: str | None) -> tuple[str, str]:
    """The ESC's and the plant's car of a run: ``vehicle`` (else the overridden
    scenario's) for both, unless ``plant_vehicle`` gives the plant another one."""
    vehicle = vehicle or load_scenario(scenario, overrides).vehicle
    return vehicle, plant_vehicle or vehicle


def run_once(scenario: str, variant: str, mode: str, bag: Path, domain: int,
             overrides: dict, time_scale: float = 1.0, timeout: float = 600.0,
             extra: dict[str, dict] | None = None, vehicle: str | None = None,
             plant_vehicle: str | None = None) -> tuple[int, dict]:
    """One run; ``variant`` 'none' starts no ESC node. ``vehicle`` (car name or folder;
    None: the scenario's) gives every ESC node its esc.yaml and the plant its plant.yaml;
    ``plant_vehicle`` (car name, folder or plant.yaml path) gives the plant another car
    (model mismatch). ``extra`` adds parameters per node."""
    extra = extra or {}
    vehicle, plant_vehicle = run_vehicles(scenario, overrides, vehicle, plant_vehicle)
    env = node_env(domain)
    work = Path(tempfile.mkdtemp(prefix='run_stack_'))
    with_esc = variant != 'none'
    plant_params = {
        'scenario': scenario, 'vehicle': plant_vehicle, 'mode': mode, 'time_scale': time_scale,
        'scenario_overrides': json.dumps(overrides) if overrides else '',
        'wait_for_controller': with_esc, 'summary_path': str(work / 'plant_summary.json'),
        # sensor readers: the recorder, and the estimator and coordinator with the ESC
        'wait_for_subscribers': 3 if with_esc else 1, **STRICT,
        **extra.get('plant_sim', {})}
    plant_file = params_file('esc_plant_sim', 'plant_sim.yaml')
    with ProcessSupervisor(work / 'logs') as sup:
        node_params = start_stack(sup, domain, variant, bag, extra, mode, vehicle)
        node_params['plant_sim'] = plant_params
        sup.start('plant_sim', [executable('esc_plant_sim', 'plant_sim'),
                                *ros_args(plant_params, plant_file)], env)
        code = sup.wait_for('plant_sim', timeout)
        codes = {name: sup.stop(name) for _, name, _ in ESC_NODES if name in sup.processes}
        codes['recorder'] = sup.stop('recorder')
        codes['plant_sim'] = code
    if not (bag / 'metadata.yaml').is_file():
        print(f'[run_stack] no bag was written; logs in {work / "logs"}', file=sys.stderr)
        return 1, {}
    plant_summary = json.loads((work / 'plant_summary.json').read_text()) \
        if (work / 'plant_summary.json').is_file() else {}
    shutil.copytree(work / 'logs', bag / 'logs', dirs_exist_ok=True)
    root = Path(__file__).resolve().parents[3]
    (bag / 'run_parameters.yaml').write_text(yaml.safe_dump({
        'scenario': scenario, 'scenario_overrides': overrides, 'vehicle': vehicle,
        'plant_vehicle': plant_vehicle, 'variant': variant, 'mode': mode,
        'time_scale': time_scale, 'ros_domain_id': domain,
        'git_commit': git_output(root, 'rev-parse', 'HEAD'),
        'git_describe': git_output(root, 'describe', '--always', '--dirty'),
        'nodes': node_params, 'exit_codes': codes, 'plant_summary': plant_summary},
        sort_keys=False))
    shutil.rmtree(work, ignore_errors=True)
    sent, received = delivery_counts(bag, plant_summary)
    lost = {t: n - received.get(t, 0) for t, n in sent.items() if n != received.get(t, 0)}
    recorded = topic_counts(bag)
    summary = {'bag': str(bag), 'variant': variant, **bag_summary(bag),
               'lockstep_timeouts': plant_summary.get('lockstep_timeouts'),
               'deadline_misses': plant_summary.get('deadline_misses'),
               'real_time_factor': round(plant_summary.get('real_time_factor') or 0.0, 2),
               'published': sent, 'recorded': recorded, 'lost_messages': lost,
               'exit_codes': codes}
    failed = any(c != 0 for c in codes.values()) or sup.interrupted or lost
    if lost:
        print(f'[run_stack] recorder missed messages: {lost}', file=sys.stderr)
    if failed:
        print(f'[run_stack] run failed: exit codes {codes}'
              + (f', interrupted by {sup.interrupted}' if sup.interrupted else ''), file=sys.stderr)
    return (1 if failed else 0), summary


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
    args = parser.parse_args(argv)
    variants = args.variant or ['off', 'proposed']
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
                                 overrides, args.time_scale, args.timeout, vehicle=args.vehicle,
                                 plant_vehicle=args.plant_vehicle)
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
