"""The supervisor reproduces its golden outputs (``supervisor_golden.py``) to 1e-9.

The golden file was written by the pure-Python supervisor before its maths was compiled:
every configuration (variants, linearisations, gates) replayed open loop on recorded
states of high-mu, low-mu and SUV sine-with-dwell runs. Modes and saturation flags must
match exactly; every number to 1e-9 of its own scale (relative, and absolute against the
field's largest magnitude in the run, so that zero crossings compare fairly).
"""
import numpy as np
import pytest
from supervisor_golden import CONFIGS, OUTPUT_FIELDS, PATH, RUNS, inputs, replay, supervisor_for

EXACT = ('step', 'mode', 'saturation')
TOLERANCE = 1e-9


@pytest.fixture(scope='module')
def golden():
    with np.load(PATH) as data:
        return {key: data[key] for key in data.files}


@pytest.mark.parametrize('scenario,car', RUNS)
@pytest.mark.parametrize('config,changes', CONFIGS, ids=[c for c, _ in CONFIGS])
def test_supervisor_matches_golden(golden, scenario, car, config, changes):
    got = replay(supervisor_for(car, changes), inputs(golden, scenario))
    for name in OUTPUT_FIELDS:
        want = golden[f'{scenario}/{config}/{name}']
        if name in EXACT:
            np.testing.assert_array_equal(got[name], want, err_msg=name)
            continue
        scale = max(float(np.max(np.abs(want))), 1.0)
        np.testing.assert_allclose(got[name], want, rtol=TOLERANCE, atol=TOLERANCE * scale,
                                   err_msg=name)


def test_golden_inputs_exercise_every_branch(golden):
    """Every configuration acts on the stored runs (otherwise its comparison is empty), and
    the MPC variants on every run."""
    for config, _ in CONFIGS:
        acting = [np.count_nonzero(golden[f'{scenario}/{config}/mz']) for scenario, _ in RUNS]
        assert min(acting) > 20 or (config == 'rule_based' and max(acting) > 20), (config, acting)
