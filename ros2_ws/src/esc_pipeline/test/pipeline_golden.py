"""Golden outputs of the whole ESC pipeline (estimator, identifier, supervisor,
coordinator): the sensor samples of closed-loop runs and, per sample, every number the
pipeline gave (state, tire estimate, yaw moment, brake targets).

Written by the pure-Python cores before their maths was compiled (issue 11: "same
results to 1e-9"); ``test_pipeline_golden.py`` replays the stored samples open loop.
Regenerate only when the ESC's behaviour changes on purpose, and say so in the commit:

    python ros2_ws/src/esc_pipeline/test/pipeline_golden.py
"""
from dataclasses import fields
from pathlib import Path

import numpy as np

from esc_common.signals import SensorSample

PATH = Path(__file__).with_name('pipeline_golden.npz')

#: name: (scenario, car, production-noise sign or None, scenario overrides)
RUNS = {
    'high_mu_noisy': ('paper_high_mu_turn_brake', 'd_class_sedan', 1.0, None),
    'suv_sine_with_dwell': ('fmvss126_sine_with_dwell', 'mid_size_suv', None, None),
    'low_mu_faults': ('paper_low_mu_slalom_brake', 'd_class_sedan', -1.0, {'faults': [
        {'channel': 'ay', 'kind': 'bias', 'magnitude': 3.0, 'start_s': 1.6, 'end_s': 2.6},
        {'channel': 'yaw_rate', 'kind': 'spike', 'magnitude': 1.0e+6, 'start_s': 3.0,
         'end_s': 3.2},
        {'channel': 'wheel_speed', 'wheel': 'FL', 'kind': 'dropout', 'start_s': 4.0,
         'end_s': 4.3},
        {'channel': 'step', 'kind': 'ahead', 'magnitude': 1000, 'start_s': 5.0,
         'end_s': 5.02}]}),
}
SAMPLE_FIELDS = [f.name for f in fields(SensorSample)]
#: (PipelineOutput attribute, fields) compared; text (reasons) is not
PARTS = ('state', 'tires', 'command', 'brakes')


def numbers(obj) -> dict[str, np.ndarray]:
    """Every numeric field of a signal dataclass (text left out)."""
    out = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        if not isinstance(value, str):
            out[f.name] = np.asarray(value, dtype=float)
    return out


def samples(data, run: str) -> list[SensorSample]:
    columns = {name: data[f'{run}/sample/{name}'] for name in SAMPLE_FIELDS}
    return [SensorSample(**{name: (v[k].copy() if v.ndim > 1 else v[k].item())
                            for name, v in columns.items()})
            for k in range(len(columns['step']))]


def replay(pipeline, sensor_samples) -> dict[str, np.ndarray]:
    """'part/field' -> values per sample (NaN where the pipeline gave no output)."""
    rows: list[dict[str, np.ndarray] | None] = []
    for sample in sensor_samples:
        out = pipeline.step(sample)
        rows.append(None if out is None else {
            f'{part}/{name}': value for part in PARTS
            for name, value in numbers(getattr(out, part)).items()})
    template = next(r for r in rows if r is not None)
    return {key: np.array([row[key] if row is not None else np.full_like(value, np.nan)
                           for row in rows]) for key, value in template.items()}


def pipeline_for(car: str):
    from esc_pipeline.pipeline import EscPipeline
    return EscPipeline.from_config(car, 'proposed')


def record() -> None:
    from esc_plant_sim.offline import make_plant
    from esc_plant_sim.sensors import production_noise
    data: dict[str, np.ndarray] = {}
    for run, (scenario, car, noise, overrides) in RUNS.items():
        plant = make_plant(scenario, car, overrides=overrides,
                           noise=None if noise is None else production_noise(noise, seed=7))
        pipeline = pipeline_for(car)
        delivered: list[SensorSample] = []
        while not plant.done:
            target = None
            for sample in plant.deliveries(plant.sample()[0]):
                delivered.append(sample)
                out = pipeline.step(sample)
                target = None if out is None else out.brakes.hydraulics_target()
            plant.advance(target)
        for name in SAMPLE_FIELDS:
            data[f'{run}/sample/{name}'] = np.array([getattr(s, name) for s in delivered])
        for key, values in replay(pipeline_for(car), delivered).items():
            data[f'{run}/{key}'] = values
    np.savez_compressed(PATH, **data)
    print(f'wrote {PATH} ({PATH.stat().st_size / 1e3:.0f} kB)')


if __name__ == '__main__':
    record()
