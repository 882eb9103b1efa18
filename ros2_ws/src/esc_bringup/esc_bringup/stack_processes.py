"""The stack's node processes: executables as ros2 run finds them, their command lines,
environment and niceness, and starting the recorder and the four ESC nodes connected
to each other before the plant starts (used by run_stack, the bus session, the bus
tests and the benchmark)."""
import json
import os
from pathlib import Path
import subprocess

from ament_index_python.packages import get_package_prefix, get_package_share_directory

from esc_bringup.process_supervisor import ProcessSupervisor
from esc_plant_sim.scenario import load_scenario

#: CPU niceness of the processes off the sensor -> brake critical path (the identifier's
#: result is only used one step later; the recorder only stores, the bridge only shows)
BACKGROUND_NICENESS = {'recorder': 10, 'tire_identifier': 5, 'foxglove_bridge': 10}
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
                extra: dict[str, dict], mode: str = 'realtime', vehicle: str | None = None,
                niceness: dict[str, int] | None = None,
                foxglove_port: int | None = None, foxglove_from: str = 'recorder') -> dict[str, dict]:
    """The recorder and, unless ``variant`` is 'none', the four ESC nodes for the plant's
    ``mode``, with the calibration of ``vehicle`` (None: their config's) and ``niceness``
    per process (default BACKGROUND_NICENESS); with ``foxglove_port`` the run is also
    served live to Foxglove on that port, ``foxglove_from`` the recorder (what it records:
    no DDS reader more) or 'bridge' (the foxglove_bridge node, one more reader of every
    topic, which every ESC node then waits for: ``extra_readers``). Returns the parameters
    given to each node.

    No wait for the graph: every ESC node subscribes to its driving input only once its
    outputs have all their readers (wait_for_readers, DDS matching), and the plant steps
    only once the estimator, the coordinator and the recorder read its sensors, so step 0
    goes out when every link of the stack, the recorder's included, is matched."""
    niceness = BACKGROUND_NICENESS if niceness is None else niceness
    env = node_env(domain)
    if foxglove_from not in ('recorder', 'bridge'):
        raise ValueError(f"foxglove_from: {foxglove_from!r}; give 'recorder' or 'bridge'")
    bridge = foxglove_port is not None and foxglove_from == 'bridge'
    live = {'foxglove_port': foxglove_port} if foxglove_port is not None and not bridge else {}
    node_params: dict[str, dict] = {'recorder': {'output': str(bag), **STRICT, **live,
                                                 **extra.get('recorder', {})}}
    sup.start('recorder', [executable('esc_ros', 'recorder'),
                           *ros_args(node_params['recorder'],
                                     params_file('esc_ros', 'recorder.yaml'))], env,
              niceness=niceness.get('recorder', 0))
    if bridge:
        node_params['foxglove_bridge'] = {'port': foxglove_port, **STRICT,
                                          **extra.get('foxglove_bridge', {})}
        sup.start('foxglove_bridge', [executable('esc_ros', 'foxglove_bridge'),
                                      *ros_args(node_params['foxglove_bridge'],
                                                params_file('esc_ros', 'foxglove_bridge.yaml'))],
                  env, niceness=niceness.get('foxglove_bridge', 0))
    if variant == 'none':
        return node_params
    for package, name, config in ESC_NODES:
        params = {'use_sim_time': True, 'wait_for_readers': True, **STRICT,
                  'extra_readers': int(bridge),
                  **({'vehicle': vehicle} if vehicle else {}),
                  **extra.get(name, {})}
        if mode == 'lockstep':
            params.setdefault('input_timeout_s', LOCKSTEP_INPUT_TIMEOUT_S)
        if name == 'supervisor':
            params['variant'] = variant
        node_params[name] = params
        sup.start(name, [executable(package, name),
                         *ros_args(params, params_file(package, config))], env,
                  niceness=niceness.get(name, 0))
    return node_params


def run_vehicles(scenario: str, overrides: dict, vehicle: str | None,
                 plant_vehicle: str | None) -> tuple[str, str]:
    """The ESC's and the plant's car of a run: ``vehicle`` (else the overridden
    scenario's) for both, unless ``plant_vehicle`` gives the plant another one."""
    vehicle = vehicle or load_scenario(scenario, overrides).vehicle
    return vehicle, plant_vehicle or vehicle
