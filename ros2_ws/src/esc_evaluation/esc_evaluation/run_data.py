"""The time series of one run, however it was made (read from a bag, or taken from an
offline closed loop in memory), and the metrics every evaluation computes from them.
Pure Python: no ROS."""
from dataclasses import dataclass

import numpy as np

from esc_common import metrics
from esc_pipeline.closed_loop import ClosedLoopRun


@dataclass
class RunData:
    """Time series of one recorded run (SI)."""

    time: np.ndarray
    truth: dict[str, np.ndarray]
    sensors: dict[str, np.ndarray]
    command: dict[str, np.ndarray] | None
    brakes: dict[str, np.ndarray] | None


def from_closed_loop(run: ClosedLoopRun) -> RunData:
    """The series of an offline closed loop as a bag of it would give them: truth and
    sensors per plant step, the ESC's commands per step it answered (none: no ESC)."""
    rec = run.recording
    if not run.outputs:
        return RunData(rec.truth['time'], rec.truth, rec.sensors, None, None)
    command = {'step': run.series(lambda o: o.command.step),
               'mz': run.series(lambda o: o.command.mz),
               'yaw_rate_desired': run.series(lambda o: o.command.yaw_rate_desired),
               'beta_desired': run.series(lambda o: o.command.beta_desired),
               'mode': run.series(lambda o: int(o.command.mode))}
    brakes = {'step': command['step'], 'pressure': run.series(lambda o: o.brakes.pressure),
              'esc_pressure': run.series(lambda o: o.brakes.esc_pressure)}
    return RunData(rec.truth['time'], rec.truth, rec.sensors, command, brakes)


def path_deviation(run: RunData) -> float:
    """m, largest distance between the car's path and the path of the reference car
    (heading integrated from r_d, course = heading + beta_d, at the car's own speed)."""
    if run.command is None:
        return float('nan')
    n = min(len(run.time), len(run.command['step']))
    t = run.time[:n]
    dt = np.diff(t, prepend=t[0])
    speed = np.hypot(run.truth['vx'][:n], run.truth['vy'][:n])
    heading = np.cumsum(run.command['yaw_rate_desired'][:n] * dt)
    course = heading + run.command['beta_desired'][:n]
    x = run.truth['x'][0] + np.cumsum(speed * np.cos(course) * dt)
    y = run.truth['y'][0] + np.cumsum(speed * np.sin(course) * dt)
    return float(np.max(np.hypot(run.truth['x'][:n] - x, run.truth['y'][:n] - y)))


def run_metrics(run: RunData) -> dict:
    """The shared metrics of one run, from its bag, and the path deviation."""
    t = run.truth
    if run.command is None:
        return metrics.run_summary(run.time, t['beta'], t['vx'], t['vy'])
    n = len(run.command['step'])
    out = metrics.run_summary(run.time, t['beta'], t['vx'], t['vy'], t['yaw_rate'][:n],
                              run.command['mz'], run.command['yaw_rate_desired'])
    out['path_deviation_m'] = path_deviation(run)
    return out
