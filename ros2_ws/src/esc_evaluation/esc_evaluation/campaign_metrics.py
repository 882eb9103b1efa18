"""The metrics and verdicts of one campaign row, from a run's series (offline or from a
bag: the same function). Pure Python.

Criteria, each with a margin (negative: missed) where it has a size:
- peak |beta| <= the spec's ``peak_abs_beta_deg``; no spin-out (|beta| > 15 deg);
- sine with dwell (FMVSS 126 S5.2): yaw rate at COS + 1.000 s <= 35 % and at COS +
  1.750 s <= 20 % of the peak; lateral displacement at BOS + 1.07 s >= 1.83 m from 5A.
  They are the regulation's only at its 80 km/h on a high-friction surface with
  amplitudes of 1.5A-6.5A; elsewhere
  the row says ``fmvss126-style``;
- normal driving (a family marked so): no corrective moment while |a_y| stays below half
  of what the road under the car allows (0.5 mu g, mu of the lowest wheel): 0.5 g on dry
  asphalt, 0.1 g on ice, where a car at 0.3 g is already past its limit.
"""
from typing import Any

import numpy as np

from esc_common import metrics
from esc_common.vehicle import GRAVITY
from esc_evaluation import fmvss126 as fm
from esc_evaluation.run_data import RunData, path_deviation

#: the regulation's entry speed (the scenario's 81 km/h, within the standard's +-2)
FMVSS_SPEED_KMH = (78.0, 82.0)
#: the regulation's surface: peak friction coefficient 0.9 (ASTM E1337 PFC)
FMVSS_MIN_MU = 0.9
#: the regulation's series: 1.5A up to 6.5A (or 270 deg, capped at 300 deg)
FMVSS_AMPLITUDES_A = (1.5, 6.5)
#: normal driving: |a_y| below this share of the road's friction
NORMAL_SHARE = 0.5


def fmvss_label(inputs: dict[str, Any]) -> str:
    """``fmvss126`` where the regulation applies to this run, else ``fmvss126-style``."""
    speed = inputs['factors'].get('speed_kmh', inputs['scenario_data']['initial_speed_kmh'])
    mu = inputs['factors'].get('mu', inputs['scenario_data']['road'].get('mu', 0.0))
    amplitude = inputs.get('amplitude_A', 0.0)
    applies = FMVSS_SPEED_KMH[0] <= speed <= FMVSS_SPEED_KMH[1] and mu >= FMVSS_MIN_MU \
        and FMVSS_AMPLITUDES_A[0] <= amplitude <= FMVSS_AMPLITUDES_A[1]
    return 'fmvss126' if applies else 'fmvss126-style'


def row_metrics(run: RunData, inputs: dict[str, Any], swd: fm.SwdResult | None) -> dict[str, Any]:
    t = run.truth
    out: dict[str, Any] = metrics.run_summary(run.time, t['beta'], t['vx'], t['vy'])
    out.update({'rms_yaw_rate_error': None, 'peak_abs_mz': 0.0, 'integral_abs_mz': 0.0,
                'max_delta_mz': 0.0, 'path_deviation_m': None, 'steps_active_in_normal_driving': 0})
    if run.command is not None:
        # the commands the plant applied: a bus bag also holds the one for the last
        # sample, after which the run ends
        applied = run.command['step'] < len(run.time) - 1
        command = {k: v[applied] for k, v in run.command.items()}
        run = RunData(run.time, t, run.sensors, command, run.brakes)
        n = len(command['step'])
        mz = command['mz']
        rms, _ = metrics.yaw_rate_error(t['yaw_rate'][command['step']], command['yaw_rate_desired'])
        peak, integral = metrics.moment_usage(mz, float(np.median(np.diff(run.time))))
        road = np.min(np.atleast_2d(t['mu'])[command['step']], axis=1)
        low_ay = np.abs(t['ay'][command['step']]) < NORMAL_SHARE * road * GRAVITY
        out.update({'rms_yaw_rate_error': rms, 'peak_abs_mz': peak, 'integral_abs_mz': integral,
                    'max_delta_mz': float(np.max(np.abs(np.diff(mz)))) if n > 1 else 0.0,
                    'path_deviation_m': path_deviation(run),
                    'steps_active_in_normal_driving': int(np.count_nonzero((mz != 0.0) & low_ay))})
    limit = inputs['criteria']['peak_abs_beta_deg']
    out['beta_margin_deg'] = limit - out['peak_abs_beta_deg']
    checks = [out['beta_margin_deg'] >= 0.0, not out['spin_out']]
    if inputs['normal_driving']:
        checks.append(out['steps_active_in_normal_driving'] == 0)
    if swd is not None:
        out.update({'fmvss': fmvss_label(inputs), 'yaw_ratio_1000': swd.yaw_ratio_1000,
                    'yaw_ratio_1750': swd.yaw_ratio_1750,
                    'lateral_displacement_m': swd.lateral_displacement,
                    'yaw_ratio_1000_margin': fm.YAW_RATIO_1000 - swd.yaw_ratio_1000,
                    'yaw_ratio_1750_margin': fm.YAW_RATIO_1750 - swd.yaw_ratio_1750,
                    'displacement_margin_m': (swd.lateral_displacement - fm.DISPLACEMENT_MIN
                                              if swd.responsiveness_required else None),
                    'fmvss_passed': swd.passed})
        if inputs['criteria']['fmvss']:
            checks.append(swd.passed)
    out['passed'] = bool(all(checks))
    return out
