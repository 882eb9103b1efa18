"""tire_identifier: VehicleState (step k) -> TireParameters (step k), for the estimator,
supervisor and coordinator of step k+1."""
import time

from esc_common import topics
from esc_estimators.tire_identifier import IdentifierConfig, TireIdentifier
from esc_interfaces.msg import TireParameters, VehicleState
from esc_ros.adapters import identifier_messages
from esc_ros.conversions import state_from_msg
from esc_ros.esc_node import OK, WARN, EscNode
from esc_ros.ros_node import StopFlag, declare_config, run_node


class TireIdentifierNode(EscNode):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('tire_identifier', 'esc_estimators', 'tire_identifier.yaml', stop, 'state')
        self.config = declare_config(self, IdentifierConfig, self.package, self.config_file)
        self.build_core()
        self.publisher(TireParameters, topics.TIRE_PARAMETERS)
        self.subscribe(VehicleState, topics.VEHICLE_STATE, 'state')

    def build_core(self) -> None:
        self.core = TireIdentifier(self.vehicle, self.config)

    def poll(self) -> None:
        for step in self.inputs.pending():
            self._process(step, self.inputs.get('state', step))

    def _process(self, step: int, msg: VehicleState) -> None:
        received = time.time()
        with self.watch:
            tires = self.core.update(state_from_msg(msg))
            messages = identifier_messages(tires, msg.header.stamp)
        self.send(messages)
        self.timing.add(step, received, time.time(), self.watch.last)
        self.inputs.done(step)
        level = OK if msg.status == VehicleState.STATUS_OK else WARN
        self.report(msg.header.stamp, step, level,
                    'ok' if level == OK else f'state not OK: {msg.status_reason}', lambda: {
                        'mu': f'{tires.mu:.3f}', 'c_front': f'{tires.c_front:.0f}',
                        'c_rear': f'{tires.c_rear:.0f}', 'confidence': f'{tires.confidence:.2f}'})


def main(args=None) -> int:
    return run_node(TireIdentifierNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
