"""The ESC pipeline reproduces its golden outputs (``pipeline_golden.py``) to 1e-9.

The golden file was written by the pure-Python cores before their maths was compiled:
sensor samples of a noisy high-mu run, the SUV's sine with dwell and a low-mu run with
sensor and counter faults, replayed open loop through a fresh pipeline. Integer fields
(steps, status, flags, modes) must match exactly; every other number to 1e-9 of its own
scale (relative, and absolute against the field's largest magnitude in the run).
"""
import numpy as np
from pipeline_golden import PATH, RUNS, pipeline_for, replay, samples
import pytest

TOLERANCE = 1e-9
EXACT = ('step', 'status', 'sensor_faults', 'sensor_faults_latched', 'sensor_faults_cross_check',
         'degraded_causes', 'mode', 'saturation', 'excited', 'c_front_held', 'c_rear_held',
         'mu_held', 'c_front_clamped', 'c_rear_clamped', 'mu_clamped', 'slip_limited',
         'safe_state', 'master_relative', 'allocation_saturated')


@pytest.fixture(scope='module')
def golden():
    with np.load(PATH) as data:
        return {key: data[key] for key in data.files}


@pytest.mark.parametrize('run', RUNS)
def test_pipeline_matches_golden(golden, run):
    car = RUNS[run][1]
    got = replay(pipeline_for(car), samples(golden, run))
    stored = {key[len(run) + 1:]: v for key, v in golden.items()
              if key.startswith(f'{run}/') and '/sample/' not in key}
    assert sorted(got) == sorted(stored)
    for key, want in stored.items():
        if key.split('/')[-1] in EXACT:
            np.testing.assert_array_equal(got[key], want, err_msg=key)
            continue
        scale = max(float(np.nanmax(np.abs(want))), 1.0)
        np.testing.assert_allclose(got[key], want, rtol=TOLERANCE, atol=TOLERANCE * scale,
                                   err_msg=key)


def test_golden_runs_exercise_faults_and_interventions(golden):
    assert np.nanmax(np.abs(golden['high_mu_noisy/command/mz'])) > 500.0
    assert np.nanmax(np.abs(golden['suv_sine_with_dwell/command/mz'])) > 2000.0
    assert np.count_nonzero(golden['low_mu_faults/state/sensor_faults'] > 0) > 20
    assert np.isnan(golden['low_mu_faults/state/vx']).any()      # the counter fault's step
