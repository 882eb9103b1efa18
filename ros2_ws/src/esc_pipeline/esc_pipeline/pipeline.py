"""The ESC of the paper's Fig. 1 as one object, in the bus's timing contract.

    pipeline = EscPipeline.from_config('d_class_sedan', variant='proposed')
    out = pipeline.step(sensor_sample)        # sample k in
    out.brakes.pressure                       # four wheel pressures for step k out

Per step k: estimator(sample k, tire parameters of step k-1) -> state k;
supervisor(state k, tire parameters of step k-1) -> M_z; coordinator -> pressures;
then identifier(state k) -> tire parameters for step k+1 (off the critical path, as on
the bus where the supervisor uses the newest TireParameters message it has).

The sample's step counter passes the same StepGate as on the bus: a sample whose counter
does not continue the sequence (far ahead or behind, duplicate, late) gives no output, as
a node ignores it; a brake command in the safe state is "no command" for the plant, which
then applies the true master-cylinder pressure.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from esc_common.config import load_config
from esc_common.signals import (
    BrakeTargets,
    MasterRelative,
    SensorSample,
    StateEstimate,
    TireEstimate,
    YawMoment,
)
from esc_common.step_gate import StepGate
from esc_common.vehicle import VehicleParams, load_vehicle
from esc_coordinator.coordinator import Coordinator, CoordinatorConfig
from esc_estimators.state_estimator import EstimatorConfig, VehicleStateEstimator
from esc_estimators.tire_identifier import IdentifierConfig, TireIdentifier
from esc_supervisor.supervisor import Supervisor, SupervisorConfig


@dataclass
class PipelineOutput:
    state: StateEstimate
    tires: TireEstimate            # the estimate used at this step (from step k-1)
    command: YawMoment
    brakes: BrakeTargets


class EscPipeline:
    def __init__(self, vehicle: VehicleParams, estimator: EstimatorConfig,
                 identifier: IdentifierConfig, supervisor: SupervisorConfig,
                 coordinator: CoordinatorConfig) -> None:
        self.vehicle = vehicle
        self.estimator = VehicleStateEstimator(vehicle, estimator)
        self.identifier = TireIdentifier(vehicle, identifier)
        self.supervisor = Supervisor(vehicle, supervisor)
        self.coordinator = Coordinator(vehicle, coordinator)
        self.tires = self.identifier.last
        self.gate = StepGate()

    @classmethod
    def from_config(cls, vehicle: str | Path | VehicleParams = 'd_class_sedan',
                    variant: str | None = None,
                    overrides: dict[str, dict[str, Any]] | None = None) -> 'EscPipeline':
        """Pipeline with the packages' config files and the ESC's calibration ``vehicle``
        (car name, car folder, esc.yaml path or loaded); ``overrides`` per block, e.g.
        {'supervisor': {'weight_exponent': 9.0}}."""
        overrides = overrides or {}
        sup = dict(overrides.get('supervisor', {}))
        if variant is not None:
            sup['variant'] = variant
        v = vehicle if isinstance(vehicle, VehicleParams) else load_vehicle(vehicle)
        return cls(
            v,
            load_config(EstimatorConfig, 'esc_estimators', 'estimator.yaml', 'estimator',
                        overrides.get('estimator')),
            load_config(IdentifierConfig, 'esc_estimators', 'tire_identifier.yaml',
                        'tire_identifier', overrides.get('identifier')),
            load_config(SupervisorConfig, 'esc_supervisor', 'supervisor.yaml', 'supervisor', sup),
            load_config(CoordinatorConfig, 'esc_coordinator', 'coordinator.yaml', 'coordinator',
                        overrides.get('coordinator')))

    def step(self, sensors: SensorSample) -> PipelineOutput | None:
        """Outputs of step ``sensors.step``; None if its counter is not plausible."""
        if not self.gate.check(sensors.step).accepted:
            return None
        tires = self.tires
        state = self.estimator.update(sensors, tires)
        command = self.supervisor.step(state, tires)
        brakes = self.coordinator.step(command, state, tires, state.master_cylinder_pressure,
                                       state.brake_pressure)
        self.tires = self.identifier.update(state)
        return PipelineOutput(state, tires, command, brakes)

    def __call__(self, sensors: SensorSample) -> np.ndarray | MasterRelative | None:
        """Brake-controller interface of the offline runner (None: no command)."""
        out = self.step(sensors)
        return None if out is None else out.brakes.hydraulics_target()
