"""Topic names and message types of the stack, in one place.

Names are relative (``esc/...``) so a node namespace or ``--ros-args -r`` remap moves
the whole stack; ``/clock`` and ``/diagnostics`` are global by ROS convention.
"""
from typing import Final

CLOCK: Final = '/clock'
DIAGNOSTICS: Final = '/diagnostics'
SENSORS: Final = 'esc/sensors'
PLANT_TRUTH: Final = 'esc/plant/truth'
#: the car's true pose in the 'map' frame, for a viewer's 3D panel (from PlantTruth)
PLANT_POSE: Final = 'esc/plant/pose'
VEHICLE_STATE: Final = 'esc/vehicle_state'
TIRE_PARAMETERS: Final = 'esc/tire_parameters'
YAW_MOMENT: Final = 'esc/yaw_moment_command'
SUPERVISOR_DEBUG: Final = 'esc/supervisor/debug'
BRAKE_COMMAND: Final = 'esc/brake_command'

#: topic -> ROS message type name, for every topic the recorder keeps
STACK_TOPICS: Final = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    SENSORS: 'esc_interfaces/msg/SensorData',
    PLANT_TRUTH: 'esc_interfaces/msg/PlantTruth',
    PLANT_POSE: 'geometry_msgs/msg/PoseStamped',
    VEHICLE_STATE: 'esc_interfaces/msg/VehicleState',
    TIRE_PARAMETERS: 'esc_interfaces/msg/TireParameters',
    YAW_MOMENT: 'esc_interfaces/msg/YawMomentCommand',
    SUPERVISOR_DEBUG: 'esc_interfaces/msg/SupervisorDebug',
    BRAKE_COMMAND: 'esc_interfaces/msg/BrakeCommand',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
}

#: readers each ESC output has in the whole stack (its consumers and the recorder): an ESC
#: node with wait_for_readers subscribes to its driving input only once each of its
#: publishers has matched this many, so no output of step 0 is lost to a reader
STACK_READERS: Final = {
    VEHICLE_STATE: 4,          # tire_identifier, supervisor, coordinator, recorder
    TIRE_PARAMETERS: 4,        # estimator, supervisor, coordinator, recorder
    YAW_MOMENT: 2,             # coordinator, recorder
    SUPERVISOR_DEBUG: 1,       # recorder
    BRAKE_COMMAND: 2,          # plant_sim, recorder
    DIAGNOSTICS: 1,            # recorder
}

#: wall s a publisher waits after its readers matched before the first output: "matched"
#: is the writer's side of discovery; the reader's side usually follows within
#: milliseconds, and a reader that is not matched yet drops what it is sent (a recorder
#: that missed a supervisor's first 5 outputs in one CI run; the recorder's
#: transient-local history covers it only while the writer still holds those samples)
MATCH_SETTLE_S: Final = 0.25
#: Depth of every stack topic (reliable, keep-last). In lockstep at most one message
#: per topic is in flight; in real time the recorder may lag a scheduling burst. 100
#: samples = 2 s at 50 Hz of slack before a slow reader could lose anything.
STACK_DEPTH: Final = 100


def absolute(topic: str, namespace: str = '/') -> str:
    """Resolved name of a stack topic in ``namespace`` (as it appears in bags)."""
    if topic.startswith('/'):
        return topic
    return f'{namespace.rstrip("/")}/{topic}'
