"""supervisor: VehicleState (step k) + TireParameters (step k-1) -> YawMomentCommand and
SupervisorDebug (step k).

The controller variant is the parameter ``variant`` (proposed, conventional, lag_only,
betad_only, rule_based, off); it may be changed at run time (``ros2 param set``), and the
service ``esc/set_enabled`` (std_srvs/SetBool) is the driver's ESC-off switch. Status for
a telltale: the command's mode (OFF / INACTIVE / UNDERSTEER / OVERSTEER) and the
diagnostics level (ERROR = malfunction: the inputs are invalid, no intervention).
"""
from dataclasses import replace
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from std_srvs.srv import SetBool

from esc_common import topics
from esc_common.signals import Saturation
from esc_interfaces.msg import SupervisorDebug, TireParameters, VehicleState, YawMomentCommand
from esc_interfaces.srv import ResetRun
from esc_ros.adapters import supervisor_messages
from esc_ros.conversions import state_from_msg, tires_from_msg
from esc_ros.esc_node import ERROR, OK, WARN, EscNode
from esc_ros.ros_node import StopFlag, declare_config, run_node
from esc_supervisor.supervisor import VARIANTS, Supervisor, SupervisorConfig

ENABLE_SERVICE = 'esc/set_enabled'


class SupervisorNode(EscNode):
    def __init__(self, stop: StopFlag) -> None:
        super().__init__('supervisor', 'esc_supervisor', 'supervisor.yaml', stop, 'state')
        self.config = declare_config(self, SupervisorConfig, self.package, self.config_file,
                                     mutable=('variant',))
        self.build_core()
        self.enabled_variant = self.config.variant if self.config.variant != 'off' else 'proposed'
        self.publisher(YawMomentCommand, topics.YAW_MOMENT)
        self.publisher(SupervisorDebug, topics.SUPERVISOR_DEBUG)
        self.subscribe(VehicleState, topics.VEHICLE_STATE, 'state',
                       lambda msg: (state_from_msg(msg), msg.header.stamp))
        self.subscribe(TireParameters, topics.TIRE_PARAMETERS, 'tires', tires_from_msg)
        self.create_service(SetBool, ENABLE_SERVICE, self.on_set_enabled)
        self.add_on_set_parameters_callback(self.on_parameters)

    def build_core(self) -> None:
        self.core = Supervisor(self.vehicle, self.config)

    def reset_problem(self, request: ResetRun.Request) -> str:
        if request.variant and request.variant not in VARIANTS:
            return f'variant {request.variant!r} not in {VARIANTS}'
        return ''

    def apply_reset(self, request: ResetRun.Request) -> None:
        """A reset keeps the variant in effect unless the run names one (then also the
        parameter ``variant`` says it)."""
        if request.variant:
            self.set_parameters([Parameter('variant', value=request.variant)])

    def on_parameters(self, params) -> SetParametersResult:
        for p in params:
            if p.name == 'variant':
                if p.value not in VARIANTS:
                    return SetParametersResult(successful=False,
                                               reason=f'variant {p.value!r} not in {VARIANTS}')
                self.core.reconfigure(variant=p.value)
                self.config = replace(self.config, variant=p.value)
                if p.value != 'off':
                    self.enabled_variant = p.value
                self.get_logger().info(f'variant set to {p.value}')
        return SetParametersResult(successful=True)

    def on_set_enabled(self, request: SetBool.Request, response: SetBool.Response):
        variant = self.enabled_variant if request.data else 'off'
        self.core.reconfigure(variant=variant)
        self.config = replace(self.config, variant=variant)
        response.success = True
        response.message = f'ESC {"on" if request.data else "off"} (variant {variant})'
        self.get_logger().info(response.message)
        return response

    def poll(self) -> None:
        self.process_with_tires(self._process)

    def _process(self, step: int, tires, note: str) -> None:
        state, stamp = self.inputs.get('state', step)
        received = time.time()
        with self.watch:
            command = self.core.step(state, tires)
        self.send(supervisor_messages(command, stamp, self.watch.last))
        self.timing.add(step, received, time.time(), self.watch.last)
        self.inputs.done(step)
        if command.saturation == Saturation.INVALID_INPUT:
            level, message = ERROR, f'malfunction, no intervention: {command.reason}'
        elif note:
            level, message = WARN, note
        else:
            level, message = OK, f'mode {command.mode.name.lower()}'
        self.report(stamp, step, level, message, lambda: {
            'variant': self.core.cfg.variant, 'mz': f'{command.mz:.1f}',
            'mode': command.mode.name, 'active': self.core.active})


def main(args=None) -> int:
    return run_node(SupervisorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
