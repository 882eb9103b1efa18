"""One adapter per ESC core: the messages its node publishes for one output of the core,
on which topics, with which stamp. The nodes and the offline bag writer
(:func:`offline_messages`, esc_evaluation.runs) both use them, so an offline bag holds
the bus's messages by construction.

Every message of step k carries the stamp of sensor sample k (the chain's stamp).
Imports message classes only (no rclpy).
"""
from collections.abc import Callable, Sequence
from typing import Any, Protocol

from builtin_interfaces.msg import Time

from esc_common import topics
from esc_common.signals import BrakeTargets, StateEstimate, TireEstimate, YawMoment
from esc_ros.conversions import brakes_to_msg, command_to_msgs, state_to_msg, tires_to_msg

#: (topic, message) pairs in the order they are published
Messages = list[tuple[str, Any]]
#: ``messages(k, stamp)``: the messages of step k, stamped ``stamp``
StepMessages = Callable[[int, Time], Messages]
#: every topic the four ESC nodes publish on (diagnostics aside), in chain order
ESC_TOPICS = (topics.VEHICLE_STATE, topics.TIRE_PARAMETERS, topics.YAW_MOMENT,
              topics.SUPERVISOR_DEBUG, topics.BRAKE_COMMAND)


def estimator_messages(state: StateEstimate, stamp: Time) -> Messages:
    """VehicleState of step k."""
    return [(topics.VEHICLE_STATE, state_to_msg(state, stamp))]


def identifier_messages(tires: TireEstimate, stamp: Time) -> Messages:
    """TireParameters identified from VehicleState k: step k, the state's stamp; the
    estimator, supervisor and coordinator use them at step k+1."""
    return [(topics.TIRE_PARAMETERS, tires_to_msg(tires, stamp))]


def supervisor_messages(command: YawMoment, stamp: Time, solve_time: float) -> Messages:
    """YawMomentCommand and SupervisorDebug of step k (``solve_time``: s, 0 offline)."""
    cmd, dbg = command_to_msgs(command, stamp, solve_time)
    return [(topics.YAW_MOMENT, cmd), (topics.SUPERVISOR_DEBUG, dbg)]


def coordinator_messages(brakes: BrakeTargets, stamp: Time) -> Messages:
    """BrakeCommand of step k."""
    return [(topics.BRAKE_COMMAND, brakes_to_msg(brakes, stamp))]


class StepOutputs(Protocol):
    """What the assembled ESC gives for one step (esc_pipeline.PipelineOutput)."""

    state: StateEstimate
    tires: TireEstimate            # used at this step: identified at the one before
    command: YawMoment
    brakes: BrakeTargets


def offline_messages(outputs: Sequence[StepOutputs]) -> StepMessages:
    """``messages(k, stamp)``: what the four nodes publish at step k of an offline closed
    loop, in chain order (none for a step without outputs, e.g. a rejected counter).

    The identifier's message at step k is its answer to state k, which the pipeline hands
    to its next step: the tire estimate of the next output (none after the last)."""
    by_step = {int(o.state.step): o for o in outputs}
    identified = dict(zip(by_step, [o.tires for o in list(by_step.values())[1:]], strict=False))

    def messages(k: int, stamp: Time) -> Messages:
        out = by_step.get(k)
        if out is None:
            return []
        tires = identified.get(k)
        return [*estimator_messages(out.state, stamp),
                *(identifier_messages(tires, stamp) if tires is not None else []),
                *supervisor_messages(out.command, stamp, 0.0),
                *coordinator_messages(out.brakes, stamp)]
    return messages
