"""A series of runs on the bus in the same processes: the stack is started with the
first run, every later run is started by plant_sim's ``esc/reset`` (no process restart,
one bag per run), and each run is checked as a single run is: the bag holds every
message each publisher said it sent in that run.

    with BusSession(domain) as session:
        for amplitude in (90.0, 120.0):
            code, summary = session.run('fmvss126_sine_with_dwell', 'proposed', bags / f'a{amplitude}',
                                        {'driver.steering.amplitude_deg': amplitude})

A run that needs another set of nodes than the running stack (the ESC nodes, or only
the plant and the recorder for variant 'none') closes the stack and starts a new one.
"""
import json
from pathlib import Path
import shutil
import sys
import tempfile
import time

import yaml

from esc_bringup.process_supervisor import ProcessSupervisor, exit_text
from esc_bringup.stack_processes import (
    ESC_NODES,
    STRICT,
    executable,
    git_output,
    node_env,
    params_file,
    ros_args,
    run_vehicles,
    start_stack,
)
from esc_ros.bag_analysis import bag_summary, delivery_counts
from esc_ros.bag_io import topic_counts

#: wall s for plant_sim to answer esc/reset (it builds the plant and resets every node)
RESET_ANSWER_S = 60.0
RESET_SERVICE = '/esc/reset'


class BusSession:
    """The stack's processes, kept for a series of runs in one ROS_DOMAIN_ID."""

    def __init__(self, domain: int, mode: str = 'lockstep', time_scale: float = 1.0,
                 timeout: float = 600.0, extra: dict[str, dict] | None = None,
                 niceness: dict[str, int] | None = None, foxglove_port: int | None = None,
                 foxglove_from: str = 'recorder') -> None:
        """``timeout``: wall s per run; ``extra``: parameters per node at process start;
        ``niceness``: per process (default stack_processes.BACKGROUND_NICENESS);
        ``foxglove_port``: also serve the runs live to Foxglove on that port, from the
        recorder or the foxglove_bridge node (``foxglove_from``, as in start_stack)."""
        self.niceness = niceness
        self.foxglove_port = foxglove_port
        self.foxglove_from = foxglove_from
        self.domain = domain
        self.mode = mode
        self.time_scale = time_scale
        self.timeout = timeout
        self.extra = extra or {}
        self.work = Path(tempfile.mkdtemp(prefix='run_stack_'))
        self.sup: ProcessSupervisor | None = None
        self.with_esc: bool | None = None
        self.run_id = 0
        self.node_params: dict[str, dict] = {}
        self.exit_codes: dict[str, int | None] = {}
        self._bags: list[Path] = []
        self._client_node = None       # InProcessNode holding the esc/reset client
        self._client = None

    def __enter__(self) -> 'BusSession':
        return self

    def __exit__(self, *exc) -> None:
        self.close()
        shutil.rmtree(self.work, ignore_errors=True)

    @property
    def interrupted(self) -> str:
        return self.sup.interrupted if self.sup is not None else ''

    # ---- one run ---------------------------------------------------------------------
    def run(self, scenario: str, variant: str, bag: Path, overrides: dict,
            vehicle: str | None = None, plant_vehicle: str | None = None) -> tuple[int, dict]:
        """Run ``scenario`` with ``variant`` ('none': no ESC node) into ``bag``; the cars
        as in run_stack.run_once (faults: the overrides' ``faults``). Returns (0 or 1, the
        run's summary from its bag)."""
        vehicle, plant_vehicle = run_vehicles(scenario, overrides, vehicle, plant_vehicle)
        with_esc = variant != 'none'
        if self.sup is not None and (with_esc != self.with_esc or self._broken()):
            self.close()
        run = {'scenario': scenario, 'scenario_overrides': overrides, 'vehicle': vehicle,
               'plant_vehicle': plant_vehicle, 'variant': variant}
        if self.sup is None:
            problem = self._start(run, bag)
        else:
            problem = self._reset(run, bag)
        plant_summary = {} if problem else self._wait_for_summary()
        if problem or not plant_summary:
            self.close()
            shutil.copytree(self.work / 'logs', bag / 'logs', dirs_exist_ok=True)
            print(f'[run_stack] run {self.run_id} ({scenario}, {variant}) failed: '
                  f'{problem or "no run summary from plant_sim"}; logs in {bag / "logs"}',
                  file=sys.stderr)
            return 1, {}
        self._bags.append(bag)
        return self._report(bag, run, plant_summary)

    def _summary_path(self) -> Path:
        return self.work / f'plant_summary_{self.run_id}.json'

    def _start(self, run: dict, bag: Path) -> str:
        """Start the stack with ``run`` as its run 0; '' or what went wrong."""
        self.run_id = 0
        for stale in self.work.glob('plant_summary_*.json'):    # of a stack closed before
            stale.unlink()
        self._started_at = time.time()
        self.with_esc = run['variant'] != 'none'
        self.sup = ProcessSupervisor(self.work / 'logs').__enter__()
        self.node_params = start_stack(self.sup, self.domain, run['variant'], bag, self.extra,
                                       self.mode, run['vehicle'], self.niceness, self.foxglove_port,
                                       self.foxglove_from)
        plant = {
            'scenario': run['scenario'], 'vehicle': run['plant_vehicle'], 'mode': self.mode,
            'time_scale': self.time_scale,
            'scenario_overrides': json.dumps(run['scenario_overrides']) if run['scenario_overrides'] else '',
            'wait_for_controller': self.with_esc,
            'summary_path': str(self._summary_path()), 'keep_alive': True,
            'reset_nodes': [name for _, name, _ in ESC_NODES] * self.with_esc + ['recorder'],
            # sensor readers: the recorder, and the estimator and coordinator with the ESC
            'wait_for_subscribers': 3 if self.with_esc else 1, **STRICT,
            # the bridge node is one more reader of every topic
            'extra_readers': int(self.foxglove_port is not None and self.foxglove_from == 'bridge'),
            **self.extra.get('plant_sim', {})}
        self.node_params['plant_sim'] = plant
        self.sup.start('plant_sim', [executable('esc_plant_sim', 'plant_sim'),
                                     *ros_args(plant, params_file('esc_plant_sim', 'plant_sim.yaml'))],
                       node_env(self.domain))
        self._reset_client()       # discovered during the run, long before the first reset
        return ''

    def _reset(self, run: dict, bag: Path) -> str:
        """Start ``run`` in the running stack through esc/reset; '' or why not."""
        from esc_interfaces.srv import ResetRun
        self.run_id += 1
        request = ResetRun.Request(
            run_id=self.run_id, scenario=run['scenario'],
            scenario_overrides=json.dumps(run['scenario_overrides']) if run['scenario_overrides'] else '',
            vehicle=run['vehicle'], plant_vehicle=run['plant_vehicle'],
            variant=run['variant'] if self.with_esc else '', bag=str(bag),
            summary_path=str(self._summary_path()))
        client = self._reset_client()
        if not client.wait_for_service(timeout_sec=10.0):
            return f'no {RESET_SERVICE} service within 10 s'
        future = client.call_async(request)
        deadline = time.monotonic() + RESET_ANSWER_S
        while not future.done() and time.monotonic() < deadline and not self.interrupted:
            time.sleep(0.002)
        if not future.done():
            return f'{RESET_SERVICE} did not answer within {RESET_ANSWER_S} s'
        response = future.result()
        return '' if response.success else response.message

    def _reset_client(self):
        if self._client is None:
            from esc_bringup.graph import InProcessNode
            from esc_interfaces.srv import ResetRun
            self._client_node = InProcessNode('bus_session', self.domain).__enter__()
            self._client = self._client_node.node.create_client(ResetRun, RESET_SERVICE)
        return self._client

    def _broken(self) -> bool:
        return any(m.required and not m.stopping for m in self.sup.dead())

    def _wait_for_summary(self) -> dict:
        """The plant's summary of the current run, once written (it is written after the
        recorder closed the run's bag); {} if a process died or the time ran out."""
        path = self._summary_path()
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline and not self.interrupted:
            if path.is_file():
                return json.loads(path.read_text())
            for managed in self.sup.dead():
                if managed.required and not managed.stopping:
                    print(f'[run_stack] {managed.name} {exit_text(managed.returncode)} during run '
                          f'{self.run_id}' + (f'; log: {managed.log}' if managed.log else ''),
                          file=sys.stderr)
                    return {}
            time.sleep(0.005)
        return {}

    def _report(self, bag: Path, run: dict, plant_summary: dict) -> tuple[int, dict]:
        """The run's bag checked against what every publisher said it sent; its
        run_parameters.yaml and summary."""
        if not (bag / 'metadata.yaml').is_file():
            print(f'[run_stack] no bag was written; logs in {self.work / "logs"}', file=sys.stderr)
            return 1, {}
        shutil.copytree(self.work / 'logs', bag / 'logs', dirs_exist_ok=True)
        root = Path(__file__).resolve().parents[3]
        (bag / 'run_parameters.yaml').write_text(yaml.safe_dump({
            **run, 'mode': self.mode,
            'time_scale': self.time_scale, 'ros_domain_id': self.domain, 'run_id': self.run_id,
            'started_by': 'process start' if self.run_id == 0 else 'esc/reset',
            'git_commit': git_output(root, 'rev-parse', 'HEAD'),
            'git_describe': git_output(root, 'describe', '--always', '--dirty'),
            'nodes': self.node_params, 'plant_summary': plant_summary}, sort_keys=False))
        sent, received = delivery_counts(bag, plant_summary)
        lost = {t: n - received.get(t, 0) for t, n in sent.items() if n != received.get(t, 0)}
        summary = {'bag': str(bag), 'variant': run['variant'], 'run_id': self.run_id,
                   **bag_summary(bag),
                   'lockstep_timeouts': plant_summary.get('lockstep_timeouts'),
                   'deadline_misses': plant_summary.get('deadline_misses'),
                   'real_time_factor': round(plant_summary.get('real_time_factor') or 0.0, 2),
                   'published': sent, 'recorded': topic_counts(bag), 'lost_messages': lost}
        if self.run_id == 0 and plant_summary.get('first_step_unix_s'):
            summary['startup_s'] = round(plant_summary['first_step_unix_s'] - self._started_at, 3)
        if lost:
            print(f'[run_stack] recorder missed messages: {lost}', file=sys.stderr)
        return (1 if lost or self.interrupted else 0), summary

    # ---- end -------------------------------------------------------------------------
    def close(self) -> dict[str, int | None]:
        """Stop every process (the ESC nodes, the recorder, the bridge, then the plant); their exit
        codes (also in ``exit_codes``), the logs copied into the last bag."""
        if self.sup is None:
            return self.exit_codes
        if self._client_node is not None:
            self._client_node.__exit__(None, None, None)
            self._client_node = self._client = None
        codes = {name: self.sup.stop(name) for _, name, _ in ESC_NODES if name in self.sup.processes}
        codes['recorder'] = self.sup.stop('recorder')
        if 'foxglove_bridge' in self.sup.processes:
            codes['foxglove_bridge'] = self.sup.stop('foxglove_bridge')
        if 'plant_sim' in self.sup.processes:
            codes['plant_sim'] = self.sup.stop('plant_sim')
        self.sup.__exit__(None, None, None)
        if self._bags and self._bags[-1].is_dir():
            shutil.copytree(self.work / 'logs', self._bags[-1] / 'logs', dirs_exist_ok=True)
        self.exit_codes = codes
        self.sup = None
        self._bags = []
        return codes
