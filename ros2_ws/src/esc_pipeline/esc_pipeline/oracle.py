"""An oracle ESC: the supervisor and coordinator of the paper's Fig. 1 fed with the plant's
true state and true tire parameters instead of the estimator's and identifier's.

What a campaign pairs a failing run with: if even the oracle cannot keep the car within
the criteria, the run is out of the physical reach of a brake-based yaw controller with
this configuration; if the oracle can and the ESC does not, the ESC's estimation (or its
reaction to wrong estimates) is at fault. The oracle is a reference for analysis, never a
controller on the bus: a real car has no true state.
"""
from pathlib import Path

import numpy as np

from esc_common.signals import SensorSample, StateEstimate, StateStatus, TireEstimate, TruthSample
from esc_pipeline.closed_loop import ClosedLoopRun
from esc_pipeline.pipeline import EscPipeline, PipelineOutput
from esc_plant_sim.offline import make_plant, run
from esc_plant_sim.plant import Plant
from esc_plant_sim.sensors import SensorNoise


def true_state(truth: TruthSample, beta_before: float | None, dt: float) -> StateEstimate:
    """The VehicleState an ideal estimator would give at ``truth``'s step (beta_dot by a
    backward difference, 0 at the first step)."""
    beta_dot = 0.0 if beta_before is None else (truth.beta - beta_before) / dt
    return StateEstimate(
        step=truth.step, time=truth.time, status=StateStatus.OK, status_reason='oracle',
        vx=truth.vx, vy=truth.vy, beta=truth.beta, beta_dot=beta_dot, yaw_rate=truth.yaw_rate,
        yaw_acceleration=truth.yaw_acceleration, ax=truth.ax, ay=truth.ay,
        steer_angle=truth.steer_angle, fx=truth.fx.copy(),
        fy_front=float(truth.fy[0] + truth.fy[1]), fy_rear=float(truth.fy[2] + truth.fy[3]),
        fz=truth.fz.copy(), slip_ratio=truth.slip_ratio.copy(), slip_angle=truth.slip_angle.copy(),
        master_cylinder_pressure=truth.master_cylinder_pressure,
        brake_pressure=truth.brake_pressure.copy())


def true_tires(truth: TruthSample) -> TireEstimate:
    """The tire parameters of ``truth``'s step: the axles' cornering stiffness at the
    current loads and the road's friction under the four wheels (their mean)."""
    return TireEstimate(step=truth.step, c_front=float(truth.cornering_stiffness[0]),
                        c_rear=float(truth.cornering_stiffness[1]), mu=float(np.mean(truth.mu)),
                        confidence=1.0, excited=True, c_front_held=False, c_rear_held=False,
                        mu_held=False)


class _TruthTap:
    """The plant as ``offline.run`` drives it, keeping the truth of the newest sample."""

    def __init__(self, plant: Plant) -> None:
        self._plant = plant
        self.truth: TruthSample | None = None

    def sample(self):
        sensor, self.truth = self._plant.sample()
        return sensor, self.truth

    def __getattr__(self, name: str):
        return getattr(self._plant, name)


def run_oracle(scenario: str | Path, variant: str, esc_vehicle: str | Path,
               plant_vehicle: str | Path, overrides: dict | None = None,
               scenario_overrides: dict | None = None,
               noise: SensorNoise | None = None) -> ClosedLoopRun:
    """``scenario`` closed with the oracle ESC of ``variant`` (arguments as in
    ``closed_loop.run_closed_loop``; ``noise`` only affects what is recorded)."""
    plant = make_plant(scenario, plant_vehicle, overrides=scenario_overrides, noise=noise)
    pipeline = EscPipeline.from_config(esc_vehicle, variant, overrides)
    tap = _TruthTap(plant)
    outputs: list[PipelineOutput] = []
    dt = plant.period
    beta_before: list[float | None] = [None]

    def controller(sample: SensorSample):
        truth = tap.truth
        if truth is None or sample.step != truth.step:
            return None
        state = true_state(truth, beta_before[0], dt)
        beta_before[0] = truth.beta
        tires = true_tires(truth)
        command = pipeline.supervisor.step(state, tires)
        brakes = pipeline.coordinator.step(command, state, tires, state.master_cylinder_pressure,
                                           state.brake_pressure)
        outputs.append(PipelineOutput(state, tires, command, brakes))
        return brakes.hydraulics_target()
    recording = run(tap, controller)
    return ClosedLoopRun(recording, outputs)

