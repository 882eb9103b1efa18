"""Offline closed loop: the plant core and the ESC pipeline, no ROS graph.

    python -m esc_pipeline.closed_loop paper_high_mu_turn_brake --variant proposed
"""
import argparse
from dataclasses import dataclass, field
import json
from pathlib import Path
import sys

import numpy as np

from esc_common import metrics
from esc_common.vehicle import VehicleParams
from esc_pipeline.pipeline import EscPipeline, PipelineOutput
from esc_plant_sim.offline import Recording, make_plant, run
from esc_plant_sim.sensors import SensorNoise
from esc_supervisor.supervisor import VARIANTS


@dataclass
class ClosedLoopRun:
    recording: Recording
    outputs: list[PipelineOutput] = field(default_factory=list)

    def series(self, getter) -> np.ndarray:
        return np.array([getter(o) for o in self.outputs])


def run_closed_loop(scenario: str, variant: str | None = 'proposed', vehicle: str | None = None,
                    esc_vehicle: str | Path | VehicleParams | None = None,
                    overrides: dict | None = None, scenario_overrides: dict | None = None,
                    plant_vehicle: str | Path | None = None,
                    noise: SensorNoise | None = None) -> ClosedLoopRun:
    """Run ``scenario`` with the ESC ``variant`` (None: no ESC at all). ``vehicle`` (car
    name or folder; None: the scenario's) gives the plant its plant.yaml and the ESC its
    esc.yaml; for model-mismatch studies ``plant_vehicle`` gives the plant another car
    (name, folder or plant.yaml path), ``esc_vehicle`` the ESC another calibration;
    ``noise``: the plant's sensor noise (None: ideal sensors)."""
    plant = make_plant(scenario, plant_vehicle or vehicle, overrides=scenario_overrides,
                       noise=noise)
    if variant is None:
        return ClosedLoopRun(run(plant))
    calibration = esc_vehicle or vehicle or plant.scenario.vehicle
    pipeline = EscPipeline.from_config(calibration, variant, overrides)
    outputs: list[PipelineOutput] = []

    def controller(sample):
        out = pipeline.step(sample)
        if out is None:
            return None
        outputs.append(out)
        return out.brakes.hydraulics_target()
    rec = run(plant, controller)
    return ClosedLoopRun(rec, outputs)


def summarize(result: ClosedLoopRun) -> dict:
    t = result.recording.truth
    dt = float(t['time'][1] - t['time'][0])
    if not result.outputs:
        return metrics.run_summary(t['time'], t['beta'], t['vx'], t['vy'], dt=dt)
    n = len(result.outputs)
    out = metrics.run_summary(t['time'], t['beta'], t['vx'], t['vy'], t['yaw_rate'][:n],
                              result.series(lambda o: o.command.mz),
                              result.series(lambda o: o.command.yaw_rate_desired), dt)
    out['peak_esc_pressure_bar'] = float(result.series(lambda o: o.brakes.esc_pressure).max() / 1e5)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('scenario')
    parser.add_argument('--vehicle', help="car name or folder of the ESC and the plant "
                                          "(default: the scenario's car)")
    parser.add_argument('--plant-vehicle', help='car name, folder or plant.yaml path of the plant '
                                                'only (model mismatch; default: --vehicle)')
    parser.add_argument('--variant', default='proposed', choices=(*VARIANTS, 'none'),
                        help="ESC variant, or 'none'")
    args = parser.parse_args(argv)
    try:
        result = run_closed_loop(args.scenario, None if args.variant == 'none' else args.variant,
                                 args.vehicle, plant_vehicle=args.plant_vehicle)
    except ValueError as err:          # a bad scenario or config: the loader says which
        print(f'closed_loop: {err}', file=sys.stderr)
        return 2
    print(json.dumps(summarize(result), indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
