"""estimator: SensorData (step k) + TireParameters (step k-1) -> VehicleState (step k).

Stamped with the sensor sample's stamp. If the tire parameters of step k-1 have not come
within input_timeout_s, the newest ones (or the calibration's priors) are used and the
diagnostics say so.

Sensor faults (esc_estimators/sensor_monitor.py) are in VehicleState (status DEGRADED with
the substituted channels, INVALID when passive; sensor_faults bit masks) and in the
diagnostics (WARN substituted, ERROR passive or latched). The fault memory (code, first and
last occurrence in sim seconds, count) is read with the service ``esc/fault_memory``
(std_srvs/Trigger, JSON in ``message``) and in every diagnostics message while it is not
empty; ``esc/fault_memory/clear`` clears it and the latches (workshop).
"""
import json
import time

from std_srvs.srv import Trigger

from esc_common import topics
from esc_common.signals import StateStatus
from esc_estimators.state_estimator import EstimatorConfig, VehicleStateEstimator
from esc_interfaces.msg import SensorData, TireParameters, VehicleState
from esc_ros.adapters import estimator_messages
from esc_ros.conversions import sensors_from_msg, tires_from_msg
from esc_ros.esc_node import ERROR, OK, WARN, EscNode
from esc_ros.ros_node import StopFlag, declare_config, run_node

FAULT_MEMORY_SERVICE = 'esc/fault_memory'


class EstimatorNode(EscNode):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('estimator', 'esc_estimators', 'estimator.yaml', stop, 'sensors')
        self.config = declare_config(self, EstimatorConfig, self.package, self.config_file)
        self.build_core()
        self.publisher(VehicleState, topics.VEHICLE_STATE)
        self.subscribe(SensorData, topics.SENSORS, 'sensors')
        self.subscribe(TireParameters, topics.TIRE_PARAMETERS, 'tires', tires_from_msg)
        self.create_service(Trigger, FAULT_MEMORY_SERVICE, self.on_fault_memory)
        self.create_service(Trigger, FAULT_MEMORY_SERVICE + '/clear', self.on_clear_faults)

    def build_core(self) -> None:
        self.core = VehicleStateEstimator(self.vehicle, self.config)

    def on_fault_memory(self, _request, response: Trigger.Response) -> Trigger.Response:
        response.success = True
        response.message = json.dumps(self.core.monitor.fault_memory())
        return response

    def on_clear_faults(self, _request, response: Trigger.Response) -> Trigger.Response:
        self.core.monitor.reset()
        response.success = True
        response.message = 'fault memory and latches cleared'
        self.get_logger().info(response.message)
        return response

    def poll(self) -> None:
        self.process_with_tires(self._process)

    def _process(self, step: int, tires, note: str) -> None:
        msg = self.inputs.get('sensors', step)
        received = time.time()
        with self.watch:
            state = self.core.update(sensors_from_msg(msg), tires)
            messages = estimator_messages(state, msg.header.stamp)
        self.send(messages)
        self.timing.add(step, received, time.time(), self.watch.last)
        self.inputs.done(step)
        if state.status == StateStatus.INVALID or state.sensor_faults_latched:
            level = ERROR
        else:
            level = OK if state.status == StateStatus.OK and not note else WARN
        message = state.status_reason or note or 'ok'
        self.report(msg.header.stamp, step, level, message, lambda: self._values(state))

    def _values(self, state) -> dict:
        memory = self.core.monitor.fault_memory()
        return {'vx': f'{state.vx:.3f}', 'status': int(state.status),
                'sensor_faults': state.sensor_faults,
                'sensor_faults_latched': state.sensor_faults_latched,
                **({'fault_memory': json.dumps(memory)} if memory else {})}


def main(args=None) -> int:
    return run_node(EstimatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
