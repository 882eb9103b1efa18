"""Golden outputs of the supervisor: recorded estimator states and tire estimates of
closed-loop runs, and every configuration's YawMoment for them, step by step.

The compiled supervisor must reproduce what the pure-Python one gave (issue 11: "same
results to 1e-9"); ``test_supervisor_golden.py`` replays the stored inputs open loop.
Regenerate only when the supervisor's behaviour changes on purpose, and say so in the
commit:

    python ros2_ws/src/esc_supervisor/test/supervisor_golden.py
"""
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from esc_common.signals import StateEstimate, StateStatus, TireEstimate, YawMoment

PATH = Path(__file__).with_name('supervisor_golden.npz')

#: (scenario, car) of the recorded inputs: high and low mu, a reversal on the SUV
RUNS = (('paper_high_mu_turn_brake', 'd_class_sedan'),
        ('paper_low_mu_slalom_brake', 'd_class_sedan'),
        ('fmvss126_sine_with_dwell', 'mid_size_suv'))

#: configurations replayed on every run's inputs: (name, SupervisorConfig changes)
CONFIGS = (('proposed', {}),
           ('proposed_per_tire', {'linearisation': 'per_tire'}),
           ('proposed_gate_errors', {'gate': 'errors'}),
           ('proposed_gate_none', {'gate': 'none', 'rate_limited': False}),
           ('conventional', {'variant': 'conventional'}),
           ('lag_only', {'variant': 'lag_only'}),
           ('betad_only', {'variant': 'betad_only'}),
           ('rule_based', {'variant': 'rule_based'}))

STATE_FIELDS = [f.name for f in fields(StateEstimate) if f.name != 'status_reason']
TIRE_FIELDS = [f.name for f in fields(TireEstimate)]
OUTPUT_FIELDS = [f.name for f in fields(YawMoment) if f.name != 'reason']


def inputs(data, run: str) -> list[tuple[StateEstimate, TireEstimate]]:
    """The stored (state, tires) pairs of ``run``."""
    states = {name: data[f'{run}/state/{name}'] for name in STATE_FIELDS}
    tires = {name: data[f'{run}/tires/{name}'] for name in TIRE_FIELDS}
    out = []
    for k in range(len(states['step'])):
        s = {name: (v[k].copy() if v.ndim > 1 else v[k].item()) for name, v in states.items()}
        s['status'] = StateStatus(s['status'])
        t = {name: v[k].item() for name, v in tires.items()}
        out.append((StateEstimate(status_reason='', **s), TireEstimate(**t)))
    return out


def replay(supervisor, pairs) -> dict[str, np.ndarray]:
    """Every YawMoment field (numbers) of ``supervisor`` stepped through ``pairs``."""
    moments = [supervisor.step(s, t) for s, t in pairs]
    return {name: np.array([float(getattr(m, name)) for m in moments]) for name in OUTPUT_FIELDS}


def supervisor_for(car: str, changes: dict):
    from esc_common.vehicle import load_vehicle
    from esc_pipeline.pipeline import EscPipeline
    from esc_supervisor.supervisor import Supervisor
    vehicle = load_vehicle(car)
    config = EscPipeline.from_config(vehicle, 'proposed').supervisor.cfg
    return Supervisor(vehicle, replace(config, **changes))


def record() -> None:
    from esc_pipeline.closed_loop import run_closed_loop
    data: dict[str, np.ndarray] = {}
    for scenario, car in RUNS:
        run = run_closed_loop(scenario, 'proposed', car)
        pairs = [(o.state, o.tires) for o in run.outputs]
        for name in STATE_FIELDS:
            data[f'{scenario}/state/{name}'] = np.array([getattr(s, name) for s, _ in pairs])
        for name in TIRE_FIELDS:
            data[f'{scenario}/tires/{name}'] = np.array([getattr(t, name) for _, t in pairs])
        for config, changes in CONFIGS:
            for name, values in replay(supervisor_for(car, changes), pairs).items():
                data[f'{scenario}/{config}/{name}'] = values
    np.savez_compressed(PATH, **data)
    print(f'wrote {PATH} ({PATH.stat().st_size / 1e3:.0f} kB)')


if __name__ == '__main__':
    record()
