"""One campaign run, from a design point to a row. Pure Python: no ROS, no Ray.

``resolve`` (on the driver) turns an expanded run into its fully resolved inputs: the
scenario file's contents and the run's overrides, both car descriptions after the
perturbation (plant.yaml with mass / I_z / C.G. scaled, esc.yaml with the tire priors
changed), every ESC block's configuration, the sensor set and seed, the code version.
``execute`` (on a worker) needs nothing but those inputs and the code: it writes the
files into a scratch folder, runs the offline closed loop and returns the row. The same
inputs give the same row on any machine with the same code version.
"""
import dataclasses
import hashlib
import json
import os
from pathlib import Path
import platform
import subprocess
import tempfile
import time
import traceback
from typing import Any

import numpy as np
import yaml

from esc_common.config import load_config
from esc_common.validation import load_yaml
from esc_common.vehicle import ESC_CALIBRATION, FILE_NAMES, PLANT_PHYSICS, vehicle_path
from esc_coordinator.coordinator import CoordinatorConfig
from esc_estimators.state_estimator import EstimatorConfig
from esc_estimators.tire_identifier import IdentifierConfig
from esc_evaluation import campaign_metrics
from esc_evaluation import fmvss126 as fm
from esc_evaluation.campaign_spec import SWD, CampaignSpec
from esc_evaluation.run_data import RunData, from_closed_loop
from esc_pipeline.closed_loop import ClosedLoopRun, run_closed_loop
from esc_pipeline.oracle import run_oracle
from esc_plant_sim.scenario import scenario_path
from esc_plant_sim.sensors import SensorNoise, noise_profile
from esc_supervisor.supervisor import SupervisorConfig

SIS = 'fmvss126_slowly_increasing_steer'
#: the ESC's blocks and where their configuration lives (package, file, node)
BLOCKS = {'estimator': (EstimatorConfig, 'esc_estimators', 'estimator.yaml', 'estimator'),
          'identifier': (IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml', 'tire_identifier'),
          'supervisor': (SupervisorConfig, 'esc_supervisor', 'supervisor.yaml', 'supervisor'),
          'coordinator': (CoordinatorConfig, 'esc_coordinator', 'coordinator.yaml', 'coordinator')}


def source_root() -> Path:
    """The workspace's ``src`` folder (the packages' sources, where the workers get the
    code from)."""
    import esc_common
    return Path(esc_common.__file__).resolve().parents[2]


def code_version(root: Path | None = None) -> str:
    """Hash of every package source and configuration file (relative path and contents;
    tests and campaign specs excluded: a spec is the campaign's input, and adding a family
    to it must not make the runs already done stale): equal on every machine holding the
    same code."""
    root = root or source_root()
    digest = hashlib.sha256()
    for path in sorted(root.glob('esc_*/**/*')):
        rel = path.relative_to(root)
        if path.is_file() and path.suffix in ('.py', '.yaml', '.msg', '.srv') \
                and not {'test', 'campaigns'} & set(rel.parts):
            digest.update(str(rel).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def git_commit(root: Path) -> str:
    try:
        out = subprocess.run(['git', '-C', str(root), 'rev-parse', '--short', 'HEAD'],
                             capture_output=True, text=True, timeout=10, check=False)
        dirty = subprocess.run(['git', '-C', str(root), 'status', '--porcelain', '--', '.'],
                               capture_output=True, text=True, timeout=10, check=False)
    except OSError:
        return ''
    return out.stdout.strip() + ('+dirty' if dirty.stdout.strip() else '') if out.returncode == 0 else ''


def package_versions() -> dict[str, str]:
    import numba
    import scipy
    return {'python': platform.python_version(), 'numpy': np.__version__,
            'scipy': scipy.__version__, 'numba': numba.__version__}


def esc_configuration(variant: str) -> dict[str, dict[str, Any]]:
    """Every field of every ESC block's configuration for ``variant`` (the packages'
    config files as installed here), JSON-ready."""
    out = {}
    for block, (cls, package, filename, node) in BLOCKS.items():
        extra = {'variant': variant} if block == 'supervisor' and variant != 'none' else None
        cfg = dataclasses.asdict(load_config(cls, package, filename, node, extra))
        out[block] = {k: list(v) if isinstance(v, tuple) else v for k, v in cfg.items()}
    return out


class Files:
    """The files a plan reads, each parsed once (a campaign resolves thousands of runs
    from a few scenarios, two cars and four block configurations); callers get copies."""

    def __init__(self) -> None:
        self._yaml: dict[Path, str] = {}
        self._config: dict[str, str] = {}

    def yaml(self, path: Path) -> dict:
        if path not in self._yaml:
            self._yaml[path] = json.dumps(load_yaml(path))
        return json.loads(self._yaml[path])

    def esc_configuration(self, variant: str) -> dict[str, dict[str, Any]]:
        if variant not in self._config:
            self._config[variant] = json.dumps(esc_configuration(variant))
        return json.loads(self._config[variant])


def _perturbed_plant(files: Files, car: str, factors: dict) -> dict:
    data = files.yaml(vehicle_path(car, PLANT_PHYSICS))
    body = data['body']
    mass = factors.get('mass', 1.0)
    body['mass'] *= mass
    body['sprung_mass'] *= mass
    body['yaw_inertia'] *= factors.get('yaw_inertia', 1.0)
    body['cg_to_front_axle'] *= factors.get('cg', 1.0)
    return data


def _perturbed_calibration(files: Files, car: str, factors: dict) -> dict:
    data = files.yaml(vehicle_path(car, ESC_CALIBRATION))
    priors = data['tire_priors']
    scale = factors.get('c_prior', 1.0)
    priors['cornering_stiffness_front'] *= scale
    priors['cornering_stiffness_rear'] *= scale
    if 'mu_prior' in factors:
        priors['mu_prior'] = factors['mu_prior']
    return data


def resolve(run: dict[str, Any], spec: CampaignSpec, version: str,
            files: Files | None = None) -> dict[str, Any]:
    """The fully resolved inputs of an expanded run (see the module's doc); ``files``
    keeps what was read for the next run of the same plan."""
    files = files or Files()
    factors = run['factors']
    scenario = files.yaml(scenario_path(run['scenario']))
    car = factors.get('vehicle', scenario['vehicle'])
    noise = factors.get('noise', 'ideal')
    inputs = {
        'family': run['family'], 'scenario': run['scenario'],
        'direction': run['direction'], 'variant': run['variant'], 'point': run['point'],
        'factors': factors, 'design': run['design'], 'normal_driving': run['normal_driving'],
        'scenario_data': scenario, 'scenario_overrides': run['scenario_overrides'],
        'car': car, 'plant_vehicle': _perturbed_plant(files, car, factors),
        'esc_vehicle': _perturbed_calibration(files, car, factors),
        'esc_config': files.esc_configuration(run['variant']),
        'noise': {'profile': noise, 'seed': int(factors.get('noise_seed', 0))},
        'criteria': dataclasses.asdict(spec.criteria),
        'classify_failures': spec.classify_failures, 'code_version': version}
    if run['scenario'] == SWD:
        inputs['sis_data'] = files.yaml(scenario_path(SIS))
        inputs['amplitude_A'] = factors.get('amplitude_A', 5.0)
    return inputs


def run_id(inputs: dict[str, Any]) -> str:
    """The row's key: a hash of the resolved inputs (code version included)."""
    text = json.dumps(inputs, sort_keys=True, separators=(',', ':'), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


# ---- on the worker -------------------------------------------------------------------
def write_inputs(inputs: dict[str, Any], folder: Path) -> dict[str, Path]:
    paths = {}
    for key, description, side in (('plant_vehicle', PLANT_PHYSICS, 'plant'),
                                   ('esc_vehicle', ESC_CALIBRATION, 'esc')):
        car = folder / side / inputs['car'].replace('/', '_')
        car.mkdir(parents=True)
        (car / FILE_NAMES[description]).write_text(yaml.safe_dump(inputs[key]))
        paths[side] = car
    for key in ('scenario_data', 'sis_data'):
        if key in inputs:
            paths[key] = folder / f'{inputs[key]["name"]}.yaml'
            paths[key].write_text(yaml.safe_dump(inputs[key]))
    return paths


def _noise(inputs: dict[str, Any]) -> SensorNoise | None:
    spec = inputs['noise']
    return None if spec['profile'] == 'ideal' else noise_profile(spec['profile'], spec['seed'])


def _characteristic_angle(inputs: dict, paths: dict[str, Path]) -> float:
    """A (deg) of the run's plant: the slowly increasing steer left and right on the
    regulation's surface and speed (the file's), the car without ESC (nothing intervenes
    below 0.3 g), rounded to 0.1 deg as the FMVSS command does."""
    angles = [fm.sis_angle_deg(from_closed_loop(run_closed_loop(
        paths['sis_data'], None, plant_vehicle=paths['plant'],
        scenario_overrides={'driver.steering.direction': d}, noise=_noise(inputs))))
        for d in ('left', 'right')]
    return round(float(np.mean(angles)), 1)


def closed_loop(inputs: dict[str, Any], paths: dict[str, Path], variant: str,
                scenario_overrides: dict, oracle: bool = False) -> ClosedLoopRun:
    """The run's closed loop with ``variant`` ('none': no ESC; ``oracle``: the oracle ESC)."""
    args = dict(scenario_overrides=scenario_overrides, noise=_noise(inputs))
    if oracle:
        return run_oracle(paths['scenario_data'], variant, paths['esc'], paths['plant'],
                          inputs['esc_config'], **args)
    return run_closed_loop(paths['scenario_data'], None if variant == 'none' else variant,
                           esc_vehicle=paths['esc'], plant_vehicle=paths['plant'],
                           overrides=inputs['esc_config'], **args)


def simulate(inputs: dict[str, Any], paths: dict[str, Path], variant: str,
             scenario_overrides: dict, oracle: bool = False) -> RunData:
    return from_closed_loop(closed_loop(inputs, paths, variant, scenario_overrides, oracle))


def run_overrides(inputs: dict[str, Any], paths: dict[str, Path]) -> tuple[dict, dict]:
    """The scenario overrides the run is driven with, and what was determined on the way
    (a sine with dwell's A and amplitude)."""
    overrides = dict(inputs['scenario_overrides'])
    found: dict[str, Any] = {}
    if 'sis_data' in inputs:
        a_deg = _characteristic_angle(inputs, paths)
        amplitude = round(min(inputs['amplitude_A'] * a_deg, 300.0), 1)
        overrides['driver.steering.amplitude_deg'] = amplitude
        found = {'a_deg': a_deg, 'amplitude_deg': amplitude}
    return overrides, found


def evaluate(data: RunData, inputs: dict[str, Any], found: dict[str, Any]) -> dict[str, Any]:
    """The row's metrics and verdicts of one simulated run."""
    swd = None
    if 'sis_data' in inputs:
        steer_start = inputs['scenario_data']['driver']['steering']['start_s']
        swd = fm.swd_result(data, found['amplitude_deg'], found['a_deg'], steer_start)
    return campaign_metrics.row_metrics(data, inputs, swd)


def execute(inputs: dict[str, Any]) -> dict[str, Any]:
    """The row of one run: its metrics, or its error; never raises."""
    started = time.perf_counter()
    row: dict[str, Any] = {'run_id': run_id(inputs), 'error': ''}
    try:
        with tempfile.TemporaryDirectory(prefix='esc_campaign_') as scratch:
            paths = write_inputs(inputs, Path(scratch))
            overrides, found = run_overrides(inputs, paths)
            row.update(found)
            result = evaluate(simulate(inputs, paths, inputs['variant'], overrides), inputs, found)
            row.update(result)
            if inputs['classify_failures'] and not result['passed'] and inputs['variant'] != 'none':
                row.update(classify(inputs, paths, overrides, found))
    except Exception as err:       # a run that raises is a row with its error
        last = traceback.extract_tb(err.__traceback__)[-1]
        row['error'] = (f'{type(err).__name__}: {err} '
                        f'({os.path.basename(last.filename)}:{last.lineno})')
    row['wall_time_s'] = time.perf_counter() - started
    return row


def failure_class(no_esc_passed: bool, oracle_passed: bool) -> str:
    """The class of a failing run: caused by the ESC when the car without ESC passes
    (whatever the oracle does); else out of physical reach when the oracle fails too;
    else not prevented by the ESC."""
    if no_esc_passed:
        return 'caused by the ESC'
    return 'out of physical reach' if not oracle_passed else 'not prevented by the ESC'


def classify(inputs: dict, paths: dict[str, Path], overrides: dict, found: dict) -> dict:
    """A failing run paired with the same run without ESC and with the oracle ESC (true
    state, true tire parameters), classified by ``failure_class``."""
    none = evaluate(simulate(inputs, paths, 'none', overrides), inputs, found)
    oracle = evaluate(simulate(inputs, paths, inputs['variant'], overrides, oracle=True),
                      inputs, found)
    return {'failure_class': failure_class(none['passed'], oracle['passed']),
            'no_esc_passed': none['passed'],
            'no_esc_peak_abs_beta_deg': none['peak_abs_beta_deg'],
            'oracle_passed': oracle['passed'],
            'oracle_peak_abs_beta_deg': oracle['peak_abs_beta_deg']}


def record(inputs: dict[str, Any], bag: Path) -> Path:
    """The run recorded as a bag with the bus's topics (offline, the row's own inputs)."""
    from esc_ros.adapters import ESC_TOPICS, offline_messages
    from esc_ros.offline_bag import write_recording
    with tempfile.TemporaryDirectory(prefix='esc_campaign_') as scratch:
        paths = write_inputs(inputs, Path(scratch))
        overrides, _ = run_overrides(inputs, paths)
        run = closed_loop(inputs, paths, inputs['variant'], overrides)
    with_esc = inputs['variant'] != 'none'
    return write_recording(run.recording, bag, extra_topics=ESC_TOPICS if with_esc else (),
                           extra=offline_messages(run.outputs),
                           custom_data={'recorder': 'esc_evaluation campaign rerun',
                                        'scenario': inputs['scenario'], 'variant': inputs['variant'],
                                        'vehicle': inputs['car'], 'run_id': run_id(inputs)})
