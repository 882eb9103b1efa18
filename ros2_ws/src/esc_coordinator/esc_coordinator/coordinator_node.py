"""coordinator: YawMomentCommand + VehicleState + SensorData (step k) and TireParameters
(step k-1) -> BrakeCommand (step k).

Safe state: when the yaw-moment command or the vehicle state of a step whose sensor
sample arrived has not come within input_timeout_s, the command for that step is the
driver's master-cylinder pressure on every wheel (no ESC intervention), with a
diagnostic saying which input is missing; it recovers as soon as inputs return.
"""
import time

import numpy as np

from esc_common import topics
from esc_common.signals import BrakeTargets
from esc_coordinator.coordinator import Coordinator, CoordinatorConfig
from esc_interfaces.msg import BrakeCommand, SensorData, TireParameters, VehicleState, YawMomentCommand
from esc_ros.adapters import coordinator_messages
from esc_ros.conversions import command_from_msg, state_from_msg, tires_from_msg
from esc_ros.esc_node import ERROR, OK, WARN, EscNode
from esc_ros.ros_node import StopFlag, declare_config, run_node


class CoordinatorNode(EscNode):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('coordinator', 'esc_coordinator', 'coordinator.yaml', stop, 'sensors')
        self.config = declare_config(self, CoordinatorConfig, self.package, self.config_file)
        self.build_core()
        self.publisher(BrakeCommand, topics.BRAKE_COMMAND)
        self.subscribe(SensorData, topics.SENSORS, 'sensors')
        self.subscribe(VehicleState, topics.VEHICLE_STATE, 'state', state_from_msg)
        self.subscribe(YawMomentCommand, topics.YAW_MOMENT, 'command', command_from_msg)
        self.subscribe(TireParameters, topics.TIRE_PARAMETERS, 'tires', tires_from_msg)

    def build_core(self) -> None:
        self.core = Coordinator(self.vehicle, self.config)

    def poll(self) -> None:
        for step in self.inputs.pending():
            state = self.inputs.get('state', step)
            command = self.inputs.get('command', step)
            tires, note = self.tires_for(step)
            timed_out = self.inputs.age(step) >= self.input_timeout
            if state is not None and command is not None and tires is not None:
                self._process(step, state, command, tires, note)
            elif timed_out:
                missing = [n for n, x in (('vehicle state', state), ('yaw-moment command', command))
                           if x is None]
                self._safe(step, f'no {" and no ".join(missing)} for step {step}: '
                                 'driver pressure only')
            else:
                return

    def _finish_step(self, step: int, targets: BrakeTargets, level: int, message: str,
                     started: float) -> None:
        sensors = self.inputs.get('sensors', step)
        self.send(coordinator_messages(targets, sensors.header.stamp))
        self.timing.add(step, started, time.time(), self.watch.last)
        self.inputs.done(step)
        self.report(sensors.header.stamp, step, level, message, lambda: {
            'esc_active': targets.esc_active,
            'esc_pressure_bar': f'{np.max(targets.esc_pressure) / 1e5:.2f}',
            'allocation_saturated': targets.allocation_saturated})

    def _process(self, step: int, state, command, tires, note: str) -> None:
        started = time.time()
        with self.watch:
            targets = self.core.step(command, state, tires, state.master_cylinder_pressure,
                                     state.brake_pressure)
        if targets.safe_state:
            self._finish_step(step, targets, ERROR, f'safe state: {targets.reason}', started)
        else:
            self._finish_step(step, targets, WARN if note else OK, note or 'ok', started)

    def _safe(self, step: int, reason: str) -> None:
        sensors = self.inputs.get('sensors', step)
        started = time.time()
        with self.watch:
            self.core.reset()
            driver = sensors.master_cylinder_pressure
            driver = min(max(driver, 0.0), self.core.max_pressure) if np.isfinite(driver) else 0.0
            targets = BrakeTargets(step=step, pressure=np.full(4, driver),
                                   esc_pressure=np.zeros(4), driver_pressure=driver,
                                   safe_state=True, reason=reason)
        self._finish_step(step, targets, ERROR, reason, started)


def main(args=None) -> int:
    return run_node(CoordinatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
